"""Frames of combat maps (units, health and shield bars, the agents' sight circles) and GIF writing."""
from __future__ import annotations

from pathlib import Path
from typing import Iterable

import numpy as np
from PIL import Image, ImageDraw

SCALE = 20
"""Pixels per map unit."""
ALLY, ENEMY, DEAD = (52, 120, 246), (230, 57, 70), (150, 150, 150)


def render_combat(env, env_id: int = 0) -> np.ndarray:
    """An RGB frame (H, W, 3) uint8 of one env of a `CombatVecEnv`: the playable area, every live unit
    as a disc (allies blue, enemies red, air units outlined), its health bar (green) and shield bar
    (cyan), and each live agent's sight circle of radius d."""
    scen, w, e = env.scenario, env.world, env_id
    x0, y0, x1, y1 = scen.playable
    width, height = int((x1 - x0) * SCALE), int((y1 - y0) * SCALE)
    img = Image.new("RGB", (width, height + 18), (24, 26, 32))
    draw = ImageDraw.Draw(img)

    def px(p):
        return (p[0] - x0) * SCALE, height - (p[1] - y0) * SCALE

    d = float(env.sight_range[e])
    t = env.table
    for u in range(w.n_units):
        if not w.alive[e, u] or u >= env.n_agents:
            continue
        cx, cy = px(w.pos[e, u])
        r = d * SCALE
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], outline=(60, 90, 150))
    for u in range(w.n_units):
        ty = w.type_id[e, u]
        cx, cy = px(w.pos[e, u])
        r = t.radius[ty] * SCALE
        if not w.alive[e, u]:
            draw.line([cx - r, cy - r, cx + r, cy + r], fill=DEAD, width=2)
            draw.line([cx - r, cy + r, cx + r, cy - r], fill=DEAD, width=2)
            continue
        colour = ALLY if u < env.n_agents else ENEMY
        if t.air[ty]:
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], outline=colour, width=3)
        else:
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=colour)
        bar = max(2 * r, 12)
        frac = w.hp[e, u] / t.hp[ty]
        draw.rectangle([cx - bar / 2, cy - r - 6, cx - bar / 2 + bar * frac, cy - r - 4], fill=(80, 220, 100))
        if t.shield[ty] > 0:
            sf = w.shield[e, u] / t.shield[ty]
            draw.rectangle([cx - bar / 2, cy - r - 9, cx - bar / 2 + bar * sf, cy - r - 7], fill=(80, 220, 230))
    label = f"{scen.name}  step {int(env._steps[e])}  d={d:g}"
    draw.text((4, height + 3), label, fill=(220, 220, 220))
    return np.asarray(img, dtype=np.uint8)


def write_gif(frames: Iterable[np.ndarray], path: str | Path, fps: int = 8) -> Path:
    """Write RGB frames as an animated GIF; returns the path."""
    images = [Image.fromarray(f) for f in frames]
    if not images:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    return path
