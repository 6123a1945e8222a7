"""Replay frames: what a person needs to follow a battle is in the pixels."""
from __future__ import annotations

import sys

import numpy as np
import pytest

import smaclite_dsr
from smaclite_dsr.envs import render
from smaclite_dsr.envs.policies import FocusFire
from smaclite_dsr.scenario.unit_stats import load_unit_table


def _count(frame, colour, rows):
    return int((frame[rows] == colour).all(axis=-1).sum())


def _episode(name, sight, seed):
    """Frames and per-step records of a focus-fire episode: (frames, enemy damage, ally hp gain, ally deaths)."""
    env = smaclite_dsr.make_vec_env(name, 1, sight_range=sight, seed=seed, autoreset=False)
    env.reset()
    policy, w, A = FocusFire(), env.world, env.n_agents
    frames, damage, healed, deaths = [env.render(0)], [], [], []
    while True:
        hs, hp, alive = (w.hp[0, A:] + w.shield[0, A:]).copy(), w.hp[0, :A].copy(), w.alive[0, :A].copy()
        _, terminated, _ = env.step(policy(env))
        frames.append(env.render(0))
        damage.append(float((hs - (w.hp[0, A:] + w.shield[0, A:])).sum()))
        healed.append(bool((w.alive[0, :A] & (w.hp[0, :A] > hp + 1e-9)).any()))
        deaths.append(bool((alive & ~w.alive[0, :A]).any()))
        if terminated[0]:
            return env, frames, damage, healed, deaths


def test_attack_lines_drawn_on_the_steps_with_attacks():
    env, frames, damage, _, deaths = _episode("5m_vs_6m", 9, 2)
    rows = render.FrameGeometry.of(env).map_rows()
    assert _count(frames[0], render.ATTACK_LINE, rows) == 0  # nobody has fired at the start
    fights = [t for t, (dmg, died) in enumerate(zip(damage, deaths)) if dmg > 0 and not died]
    assert len(fights) >= 5
    for t in fights:
        assert _count(frames[t + 1], render.ATTACK_LINE, rows) > 10, f"no attack line after step {t + 1}"
    assert any(_count(f, render.ENEMY_ATTACK_LINE, rows) > 10 for f in frames)  # the scripted side fires back
    assert len(frames) == len(damage) + 1


def test_heal_lines_drawn_when_a_medivac_heals():
    env, frames, _, healed, _ = _episode("MMM2", 6, 1)
    rows = render.FrameGeometry.of(env).map_rows()
    assert _count(frames[0], render.HEAL_LINE, rows) == 0
    heals = [t for t, h in enumerate(healed) if h]
    assert heals
    for t in heals:
        assert _count(frames[t + 1], render.HEAL_LINE, rows) > 5, f"no heal line after step {t + 1}"


@pytest.mark.parametrize("d", [3, 9, 21])
def test_sight_circles_lie_inside_the_frame(d):
    env = smaclite_dsr.make_vec_env("8m_vs_9m", 1, sight_range=d, seed=0, autoreset=False)
    env.reset()
    geo = render.FrameGeometry.of(env)
    frame = env.render(0)
    assert frame.shape == (geo.height, geo.width, 3) and geo.width % 16 == 0 and geo.height % 16 == 0
    x0, y0, x1, y1 = env.scenario.playable
    for corner in [(x0 - d, y0 - d), (x1 + d, y1 + d)]:  # a circle around any unit fits in these
        x, y = geo.px(corner)
        assert 0 <= x <= geo.width and geo.map_rows().start <= y <= geo.map_rows().stop
    # the leftmost point of agent 0's circle is drawn, in the sight colour, inside the frame
    cx, cy = geo.px(env.world.pos[0, 0])
    left = int(round(cx - d * geo.scale))
    patch = frame[int(cy) - 2:int(cy) + 3, max(left - 2, 0):left + 3]
    assert (patch == render.SIGHT).all(axis=-1).any()


def test_header_and_legend_change_with_the_battle():
    env, frames, *_ = _episode("3m", 6, 0)
    head = slice(0, render.HEADER_H)
    assert not np.array_equal(frames[0][head], frames[-1][head])  # step, alive counts and return move
    legend = slice(frames[0].shape[0] - render.LEGEND_H, None)
    np.testing.assert_array_equal(frames[0][legend], frames[-1][legend])
    assert _count(frames[0], render.ATTACK_LINE, legend) > 0 and _count(frames[0], render.HEAL_LINE, legend) > 0


def test_every_shipped_unit_type_has_its_own_letter():
    letters = [render.type_letter(name) for name in load_unit_table()]
    assert len(set(letters)) == len(letters)
    assert render.type_letter("ghost") == "G"


def test_mp4_replay_has_one_frame_per_frame(tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    env, frames, *_ = _episode("3m", 9, 0)
    path = render.write_replay(frames, tmp_path / "replay.mp4", fps=8)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert tuple(meta["size"]) == (frames[0].shape[1], frames[0].shape[0])
    assert sum(1 for _ in reader) == len(frames)


def test_mp4_without_imageio_ffmpeg_says_what_to_install(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as if it were not installed
    with pytest.raises(RuntimeError, match=r"needs imageio-ffmpeg: pip install -e '\.\[video\]'"):
        render.check_replay_path(tmp_path / "x.mp4")
    with pytest.raises(ValueError, match=r"a replay is a \.gif or an \.mp4 file, got suffix '\.avi'"):
        render.check_replay_path(tmp_path / "x.avi")


def test_replay_arguments_name_every_scripted_policy():
    from smaclite_dsr.cli.replay_args import POLICY_NAMES
    from smaclite_dsr.envs.policies import POLICIES

    assert POLICY_NAMES == tuple(sorted(POLICIES))


def test_gif_keeps_the_named_colours(tmp_path):
    env, frames, damage, *_ = _episode("3m", 9, 0)
    path = render.write_replay(frames, tmp_path / "replay.gif")
    from PIL import Image

    with Image.open(path) as gif:
        assert gif.n_frames == len(frames)
        t = next(i for i, dmg in enumerate(damage) if dmg > 0) + 1  # a frame with an attack line
        gif.seek(t)
        back = np.asarray(gif.convert("RGB"))
    for colour in (render.ATTACK_LINE, render.ALLY, render.ENEMY, render.SIGHT, render.HEALTH):
        drawn = (frames[t] == colour).all(axis=-1)
        assert drawn.any() and (back[drawn] == colour).all(), colour  # every pixel of it kept exactly
