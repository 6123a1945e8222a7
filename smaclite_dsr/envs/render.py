"""Replay frames of combat maps that a person can follow, and GIF or MP4 files of them.

A frame shows, from the env's state after a step: a header (map, step and limit, units alive on each
side, the return so far, the sight range d), the playable area with a margin of d around it so that
every live agent's sight circle is drawn whole, every unit as a disc in its side's colour with a letter
for its type (air units as rings, the dead as grey crosses), health and shield bars, a line from every
unit that fired during the step to its target (yellow from agents, orange from enemies) and from every
healer that healed to its patient (green), and a legend. The frame is read from the simulator's
arrays only, so `env.render()` needs no history: a unit fired during the last step when its weapon
cooldown was restarted within the step's `LOOPS_PER_STEP` loops (units whose cooldown is shorter
than a step show a line only while the cooldown runs; a unit killed during the step shows none).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from smaclite_dsr.output_paths import check_replay_path
from smaclite_dsr.sim.clock import LOOPS_PER_STEP

MAX_SCALE, MIN_SCALE = 20, 6
"""Pixels per map unit: as many as fit the target width, within these bounds."""
TARGET_WIDTH = 760
MIN_WIDTH = 640
"""Frames are at least this wide, so the header and legend always fit."""
HEADER_H, LEGEND_H = 40, 44
MIN_UNIT_PX = 7
"""Smallest disc radius in pixels, so the type letter stays legible."""
BLOCK = 16
"""Frame sides are multiples of 16, the macro-block size video encoders want."""

BACKGROUND, OUTSIDE, PLAYABLE, BORDER = (24, 26, 32), (30, 32, 40), (44, 48, 58), (90, 96, 110)
TEXT, MUTED = (230, 230, 230), (170, 174, 184)
ALLY, ENEMY, DEAD = (52, 120, 246), (230, 57, 70), (150, 150, 150)
SIGHT = (70, 110, 190)
ATTACK_LINE = (255, 214, 10)
ENEMY_ATTACK_LINE = (255, 128, 40)
HEAL_LINE = (40, 255, 170)
HEALTH, SHIELD = (80, 220, 100), (80, 220, 230)
TYPE_LETTERS = {"marine": "M", "marauder": "R", "medivac": "V", "stalker": "S", "zealot": "Z", "colossus": "C"}
"""One letter per unit type; other types get their name's first letter."""


def _font(size: int) -> ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def type_letter(name: str) -> str:
    return TYPE_LETTERS.get(name, name[:1].upper())


@dataclass(frozen=True)
class FrameGeometry:
    """Where the map lies in a frame: a margin of d map units around the playable area, `scale` pixels
    per map unit, the map centred horizontally between the header and the legend."""

    playable: tuple[float, float, float, float]
    margin: float
    scale: float
    width: int
    height: int

    @classmethod
    def of(cls, env, env_id: int = 0) -> "FrameGeometry":
        x0, y0, x1, y1 = env.scenario.playable
        margin = float(env.sight_range[env_id])
        scale = float(np.clip(TARGET_WIDTH / (x1 - x0 + 2 * margin), MIN_SCALE, MAX_SCALE))
        width = max(int(np.ceil((x1 - x0 + 2 * margin) * scale)), MIN_WIDTH)
        height = int(np.ceil((y1 - y0 + 2 * margin) * scale)) + HEADER_H + LEGEND_H
        return cls(tuple(env.scenario.playable), margin, scale, -(-width // BLOCK) * BLOCK,
                   -(-height // BLOCK) * BLOCK)

    def px(self, p) -> tuple[float, float]:
        """Pixel (x, y) of map point p."""
        x0, _, x1, y1 = self.playable
        ox = (self.width - (x1 - x0 + 2 * self.margin) * self.scale) / 2
        return ox + (p[0] - x0 + self.margin) * self.scale, HEADER_H + (y1 + self.margin - p[1]) * self.scale

    def map_rows(self) -> slice:
        """The frame rows between the header and the legend."""
        return slice(HEADER_H, self.height - LEGEND_H)


def fired_this_step(env, env_id: int = 0) -> np.ndarray:
    """(n_units,) bool: live units whose weapon fired during the last step."""
    w, t = env.world, env.table
    full = t.cooldown_loops[w.type_id[env_id]]
    cd = w.cooldown[env_id]
    return w.alive[env_id] & (full > 0) & (cd > 0) & (cd >= full - LOOPS_PER_STEP) & ~t.healer[w.type_id[env_id]]


def render_combat(env, env_id: int = 0) -> np.ndarray:
    """An RGB frame (H, W, 3) uint8 of env `env_id` of a `CombatVecEnv` (see the module docstring)."""
    scen, w, t, e = env.scenario, env.world, env.table, env_id
    x0, y0, x1, y1 = scen.playable
    geo = FrameGeometry.of(env, e)
    margin, scale, width, height, px = geo.margin, geo.scale, geo.width, geo.height, geo.px
    img = Image.new("RGB", (width, height), BACKGROUND)
    draw = ImageDraw.Draw(img)
    top_left, bottom_right = px((x0 - margin, y1 + margin)), px((x1 + margin, y0 - margin))
    draw.rectangle([*top_left, *bottom_right], fill=OUTSIDE)
    draw.rectangle([*px((x0, y1)), *px((x1, y0))], fill=PLAYABLE, outline=BORDER)

    A = env.n_agents
    d = float(env.sight_range[e])
    for u in np.flatnonzero(w.alive[e, :A]):
        cx, cy = px(w.pos[e, u])
        draw.ellipse([cx - d * scale, cy - d * scale, cx + d * scale, cy + d * scale], outline=SIGHT)
    for u in np.flatnonzero(fired_this_step(env, e)):
        tgt = w.target[e, u]
        if tgt >= 0:
            colour = ATTACK_LINE if u < A else ENEMY_ATTACK_LINE
            draw.line([px(w.pos[e, u]), px(w.pos[e, tgt])], fill=colour, width=2)
    for u in np.flatnonzero(w.alive[e] & w.heal_active[e]):
        tgt = w.target[e, u]
        if tgt >= 0:
            draw.line([px(w.pos[e, u]), px(w.pos[e, tgt])], fill=HEAL_LINE, width=2)

    letter_font = _font(11)
    present = env._present[e]
    for u in range(w.n_units):
        if not present[u]:
            continue
        ty = w.type_id[e, u]
        cx, cy = px(w.pos[e, u])
        r = max(t.radius[ty] * scale, MIN_UNIT_PX)
        if not w.alive[e, u]:
            draw.line([cx - r, cy - r, cx + r, cy + r], fill=DEAD, width=2)
            draw.line([cx - r, cy + r, cx + r, cy - r], fill=DEAD, width=2)
            continue
        colour = ALLY if u < A else ENEMY
        if t.air[ty]:
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], outline=colour, width=3)
            draw.text((cx, cy), type_letter(t.names[ty]), fill=colour, font=letter_font, anchor="mm")
        else:
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=colour)
            draw.text((cx, cy), type_letter(t.names[ty]), fill=(255, 255, 255), font=letter_font, anchor="mm")
        bar = max(2 * r, 12)
        draw.rectangle([cx - bar / 2, cy - r - 6, cx - bar / 2 + bar * w.hp[e, u] / t.hp[ty], cy - r - 4], fill=HEALTH)
        if t.shield[ty] > 0:
            sf = w.shield[e, u] / t.shield[ty]
            draw.rectangle([cx - bar / 2, cy - r - 9, cx - bar / 2 + bar * sf, cy - r - 7], fill=SHIELD)

    _header(draw, env, e, width)
    _legend(draw, [t.names[ty] for ty in np.unique(w.type_id[e][present])], height)
    return np.asarray(img, dtype=np.uint8)


def _header(draw: ImageDraw.ImageDraw, env, e: int, width: int) -> None:
    w, A = env.world, env.n_agents
    present = env._present[e]
    allies = f"{int(w.alive[e, :A].sum())}/{int(present[:A].sum())}"
    enemies = f"{int(w.alive[e, A:].sum())}/{int(present[A:].sum())}"
    big, small = _font(15), _font(13)
    draw.text((8, 4), f"{env.scenario.name}   step {int(env._steps[e])}/{env.episode_limit}", fill=TEXT, font=big)
    draw.text((width - 8, 4), f"d = {float(env.sight_range[e]):g}", fill=TEXT, font=big, anchor="ra")
    draw.text((8, 22), "agents alive ", fill=MUTED, font=small)
    x = 8 + draw.textlength("agents alive ", font=small)
    draw.text((x, 22), allies, fill=ALLY, font=small)
    x += draw.textlength(allies + "    ", font=small)
    draw.text((x, 22), "enemies alive ", fill=MUTED, font=small)
    x += draw.textlength("enemies alive ", font=small)
    draw.text((x, 22), enemies, fill=ENEMY, font=small)
    x += draw.textlength(enemies + "    ", font=small)
    draw.text((x, 22), f"return so far {float(env._ep_return[e]):.2f}", fill=MUTED, font=small)


def _legend(draw: ImageDraw.ImageDraw, type_names: list[str], height: int) -> None:
    font = _font(12)
    y = height - LEGEND_H + 6
    x = 8.0

    def item(symbol, label: str) -> None:
        nonlocal x
        symbol(x, y + 7)
        draw.text((x + 20, y), label, fill=MUTED, font=font)
        x += 20 + draw.textlength(label, font=font) + 16

    item(lambda a, b: draw.ellipse([a, b - 6, a + 12, b + 6], fill=ALLY), "agent")
    item(lambda a, b: draw.ellipse([a, b - 6, a + 12, b + 6], fill=ENEMY), "enemy")
    item(lambda a, b: draw.ellipse([a, b - 6, a + 12, b + 6], outline=MUTED, width=2), "air")
    item(lambda a, b: (draw.line([a, b - 5, a + 10, b + 5], fill=DEAD, width=2),
                       draw.line([a, b + 5, a + 10, b - 5], fill=DEAD, width=2)), "dead")
    item(lambda a, b: draw.line([a, b, a + 14, b], fill=ATTACK_LINE, width=2), "agent attack")
    item(lambda a, b: draw.line([a, b, a + 14, b], fill=ENEMY_ATTACK_LINE, width=2), "enemy attack")
    item(lambda a, b: draw.line([a, b, a + 14, b], fill=HEAL_LINE, width=2), "heal")
    item(lambda a, b: draw.arc([a, b - 7, a + 14, b + 7], 0, 360, fill=SIGHT), "sight d")
    letters = "   ".join(f"{type_letter(n)} {n}" for n in type_names)
    draw.text((8, y + 18), f"health / shield bars above units    {letters}", fill=MUTED, font=font)


def _gif_palette() -> Image.Image:
    """The frames' colours, with ramps between the pairs that anti-aliased text and circles blend, as one
    fixed GIF palette: mapping frames onto it is ten times faster than quantising each frame anew, and
    keeps every named colour exact."""
    named = [BACKGROUND, OUTSIDE, PLAYABLE, BORDER, TEXT, MUTED, ALLY, ENEMY, DEAD, SIGHT, ATTACK_LINE,
             ENEMY_ATTACK_LINE, HEAL_LINE, HEALTH, SHIELD, (255, 255, 255)]
    pairs = [(BACKGROUND, TEXT), (BACKGROUND, MUTED), (BACKGROUND, ALLY), (BACKGROUND, ENEMY), (ALLY, (255, 255, 255)),
             (ENEMY, (255, 255, 255)), (PLAYABLE, ALLY), (PLAYABLE, ENEMY), (PLAYABLE, SIGHT), (OUTSIDE, SIGHT),
             (BACKGROUND, DEAD), (PLAYABLE, DEAD)]
    ramps = [tuple(int(round(a + (b - a) * k / 7)) for a, b in zip(lo, hi)) for lo, hi in pairs for k in range(1, 7)]
    colours = list(dict.fromkeys(named + ramps))
    palette = Image.new("P", (1, 1))
    palette.putpalette([c for rgb in colours for c in rgb])
    return palette


def write_gif(frames: Iterable[np.ndarray], path: str | Path, fps: int = 8) -> Path:
    """Write RGB frames as an animated GIF on the renderer's fixed palette; returns the path."""
    palette = _gif_palette()
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    if not images:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    return path


def write_mp4(frames: Iterable[np.ndarray], path: str | Path, fps: int = 8) -> Path:
    """Write RGB frames as an H.264 MP4 through imageio-ffmpeg (the optional `video` extra)."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise RuntimeError(f"writing {path} needs imageio-ffmpeg: pip install -e '.[video]' (the checkout's extra) "
                           "(or write a .gif)") from None
    frames = list(frames)
    if not frames:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    h, w = frames[0].shape[:2]
    writer = imageio_ffmpeg.write_frames(str(path), (w, h), fps=fps, macro_block_size=1)  # H.264, yuv420p
    writer.send(None)
    for f in frames:
        writer.send(np.ascontiguousarray(f))
    writer.close()
    return path


def write_replay(frames: Iterable[np.ndarray], path: str | Path, fps: int = 8) -> Path:
    """Write frames as a GIF or an MP4, by the path's suffix."""
    check_replay_path(path)
    if Path(path).suffix.lower() == ".gif":
        return write_gif(frames, path, fps)
    return write_mp4(frames, path, fps)
