"""numba's kernel cache: a cold cache is detected (so commands say they are compiling), a warm one is
silent."""
import io
import os
import subprocess
import sys

from smaclite_dsr.envs import kernels


def test_warm_cache_is_detected_and_silent():
    kernels.warm_up()  # compiles or loads every kernel
    assert kernels.kernels_cached()
    out = io.StringIO()
    kernels.compile_with_notice(out)
    assert out.getvalue() == ""


def test_cold_cache_is_detected(tmp_path):
    code = "from smaclite_dsr.envs.kernels import kernels_cached; print(kernels_cached())"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.stdout.strip() == "False", out.stderr[-2000:]
