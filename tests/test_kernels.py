"""numba's kernel cache: a cold cache is detected (so commands say they are compiling), a warm one is
silent."""
import importlib
import io
import logging
import os
import re
import shutil
import subprocess
import sys

from smaclite_dsr.envs.combat import kernel_cache


def test_warm_cache_is_detected_and_silent():
    kernel_cache.warm_up()  # compiles or loads every kernel
    assert kernel_cache.kernels_cached()
    out = io.StringIO()
    kernel_cache.compile_with_notice(out)
    assert out.getvalue() == ""


def test_cold_cache_is_detected(tmp_path):
    code = "from smaclite_dsr.envs.combat.kernel_cache import kernels_cached; print(kernels_cached())"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.stdout.strip() == "False", out.stderr[-2000:]


def test_first_combat_reset_of_a_cold_cache_says_once_that_it_compiles(monkeypatch, capsys):
    # a cold cache (as test_cold_cache_is_detected finds one): the first battle's reset says so on stderr
    # and compiles everything at once (here loading the warm cache); later resets say nothing
    import smaclite_dsr

    monkeypatch.setattr(kernel_cache, "_checked", False)
    monkeypatch.setattr(kernel_cache, "kernels_cached", lambda: False)
    smaclite_dsr.make_env("3m", seed=0).reset()
    smaclite_dsr.make_env("5m_vs_6m", seed=0).reset()
    err = capsys.readouterr().err
    assert err.count("compiling the simulator's numba kernels (first run only: 10-20 s of one core on an idle "
                     "machine, a minute or more on a busy one") == 1
    stages = re.findall(r"^  (\d)/4 (.+): (\d+) s$", err, re.M)  # each stage as it ends, with the time so far
    assert [int(k) for k, _, _ in stages] == [1, 2, 3, 4] and stages[0][1] == "3m reset and observations"
    assert [int(t) for _, _, t in stages] == sorted(int(t) for _, _, t in stages)
    assert err.count("kernels compiled in") == 1


def test_numba_logs_nothing_below_warning_under_a_debug_root_logger():
    # EPyMARL sets the root logger to DEBUG; numba then logs every compiler pass (56 lines for this one
    # function without the package's setting)
    code = """
import io, logging
log = io.StringIO()
logging.basicConfig(level=logging.DEBUG, stream=log, format="%(name)s %(message)s")
import smaclite_dsr, numba
@numba.njit
def add_one(x):
    return x + 1
add_one(1)
lines = [line for line in log.getvalue().splitlines() if line.startswith("numba")]
print(len(lines), logging.getLogger("numba.core.ssa").getEffectiveLevel())
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["0", str(logging.WARNING)], out.stderr[-2000:]


def test_a_level_the_caller_gave_numbas_logger_is_kept(monkeypatch):
    import smaclite_dsr

    monkeypatch.setattr(logging.getLogger("numba"), "level", logging.INFO)
    importlib.reload(smaclite_dsr)
    assert logging.getLogger("numba").level == logging.INFO


_ENEMY_POSITIONS = """
from smaclite_dsr.envs.combat.kernel_cache import kernels_cached
print(kernels_cached())
from smaclite_dsr.envs.factory import make_vec_env
env = make_vec_env("3m", 1, seed=0)
env.reset()
for _ in range(10):
    env.step(env.get_avail_actions().argmax(-1))
print(env.world.state.pos[0, 3:6].round(4).tolist())
"""


def test_an_edit_of_an_inlined_helper_recompiles_its_callers(tmp_path):
    # numba alone checks a cache against the function's own file: `tick` (game_loop.py) kept the old
    # `choose_orders` (enemy_ai.py) after an edit. A copy of the package, warmed, then its scripted
    # enemies told to stand still: the next process must recompile and the enemies must not move.
    package = os.path.dirname(os.path.dirname(os.path.dirname(kernel_cache.__file__)))
    shutil.copytree(package,
                    tmp_path / "smaclite_dsr", ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(tmp_path)

    def run():
        out = subprocess.run([sys.executable, "-c", _ENEMY_POSITIONS], capture_output=True, text=True, env=env,
                             timeout=300, cwd=tmp_path)
        assert out.returncode == 0, out.stderr[-2000:]
        cached, positions = out.stdout.strip().splitlines()
        return cached == "True", positions

    cold, moving = run()
    warm, again = run()
    assert (cold, warm, again) == (False, True, moving)
    source = tmp_path / "smaclite_dsr" / "sim" / "enemy_ai.py"
    text = source.read_text()
    anchor = "    search_range = s.search_range\n"
    assert anchor in text
    source.write_text(text.replace(anchor, anchor + "    for e in range(alive.shape[0]):\n"
                                   "        for u in range(alive.shape[1]):\n"
                                   "            if team[e, u] == scripted_team:\n"
                                   "                order[e, u] = STOP\n"
                                   "    return\n", 1))
    stale, standing = run()
    assert not stale and standing != moving
