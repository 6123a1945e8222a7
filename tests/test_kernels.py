"""numba's kernel cache: a cold cache is detected (so commands say they are compiling), a warm one is
silent."""
import importlib
import io
import logging
import os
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
    assert err.count("compiling the simulator's numba kernels (first run only: about 10 s of one core") == 1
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
