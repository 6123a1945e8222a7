"""A regular (not editable) install works: the wheel built from the checkout holds every module and every
shipped YAML file, and once installed into a fresh venv `smaclite-train` runs from outside the checkout."""
from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SOURCES = ("smaclite_dsr", "scenarios", "trainers", "pyproject.toml", "README.md")
"""What building the wheel reads (copied, so no build/ folder is left in the checkout)."""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    src = tmp_path_factory.mktemp("src")
    for name in SOURCES:
        path = ROOT / name
        if path.is_dir():
            shutil.copytree(path, src / name, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(path, src / name)
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "--no-build-isolation",
                    "--no-index", "-q", "-w", str(out)], check=True, capture_output=True, timeout=300)
    (built,) = out.glob("smaclite_dsr-*.whl")
    return built


def test_the_wheel_holds_every_module_and_every_yaml_file(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "smaclite_dsr").rglob("*.py")
               if "__pycache__" not in p.parts}
    layers = ("sim", "scenario", "envs", "sight", "nets", "learners", "train", "experiments", "cli")
    assert {f"smaclite_dsr/{layer}/__init__.py" for layer in layers} <= modules
    assert sorted(modules - names) == []
    for folder in ("scenarios", "trainers"):
        files = {f"smaclite_dsr/data/{folder}/{p.name}" for p in (ROOT / folder).glob("*.yaml")}
        assert files and sorted(files - names) == []
    (entry_points,) = [n for n in names if n.endswith(".dist-info/entry_points.txt")]
    assert "smaclite-train = smaclite_dsr.cli:main" in zipfile.ZipFile(wheel).read(entry_points).decode()


def test_the_installed_wheel_runs_from_outside_the_checkout(wheel, tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--no-index",
                    "-q", str(wheel)], check=True, capture_output=True, timeout=300)
    # the dependencies come from this interpreter's site-packages (a path entry: their .pth files, the
    # editable install's among them, are not run), never from the checkout
    target = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                 check=True, capture_output=True, text=True).stdout.strip())
    outer = {*site.getsitepackages(), sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (target / "outer.pth").write_text("\n".join(sorted(outer)) + "\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    work = tmp_path / "elsewhere"
    work.mkdir()

    def run(*args):
        out = subprocess.run([str(venv / "bin" / args[0]), *args[1:]], cwd=work, env=env, capture_output=True,
                             text=True, timeout=300)
        assert out.returncode == 0, out.stderr[-3000:]
        return out.stdout

    where = run("python", "-c", "import smaclite_dsr; print(smaclite_dsr.__file__)")
    assert Path(where.strip()).is_relative_to(venv)
    listing = run("smaclite-train", "scenarios")
    rows = {line.split()[0]: line.split() for line in listing.splitlines()[1:]}
    assert rows["8m_vs_9m"][:7] == ["8m_vs_9m", "combat", "8", "15", "85", "680", "120"]
    assert set(rows) == {p.stem for p in (ROOT / "scenarios").glob("*.yaml")} - {"units"}
    out = run("smaclite-train", "lbf-8x8-2p-2f-coop", "qmix", "--t-max", "200", "--out", "runs", "--no-progress",
              "--set", "batch_size=4", "--set", "test_episodes=4", "--set", "test_interval=200",
              "--set", "log_interval=100", "--set", "save_interval=200")
    assert "step 200: test return" in out
    run_dir = work / "runs" / "lbf-8x8-2p-2f-coop" / "qmix" / "sight8" / "seed0"
    assert (run_dir / "config.yaml").is_file() and (run_dir / "checkpoints" / "model_200.pt").is_file()


def _extras_commands() -> list[str]:
    """The install page's commands that install an extra from the checkout or from the wheel."""
    import re

    text = (ROOT / "docs" / "index.md").read_text()
    block = re.search(r"```bash\n(pip install torch==2.13.0 -e \"\.\[ray\]\".*?)```", text, re.S)
    assert block, "docs/index.md has no block of extras' install commands"
    return [line.split("  #")[0].strip() for line in block.group(1).splitlines() if line.strip()]


def test_the_docs_extras_commands_resolve_as_printed(wheel, tmp_path):
    """`pip install -e ".[ray]"` and the wheel's `...whl[ray]`, as the install page prints them: the extra
    exists in the wheel's metadata, the printed wheel's name is the one `pip wheel` builds, and pip
    takes each command (here without installing: --dry-run, no index, no dependencies, no build isolation)."""
    checkout, from_wheel = _extras_commands()
    metadata = next(n for n in zipfile.ZipFile(wheel).namelist() if n.endswith(".dist-info/METADATA"))
    assert "Provides-Extra: ray" in zipfile.ZipFile(wheel).read(metadata).decode().splitlines()
    build, install = from_wheel.split(" && ")
    assert build == "pip wheel . --no-deps -w dist"
    printed = install.split('"')[1]
    assert printed == f"./dist/{wheel.name}[ray]"
    (tmp_path / "dist").mkdir()
    shutil.copy(wheel, tmp_path / "dist" / wheel.name)
    for command, cwd in ((checkout, ROOT), (install, tmp_path)):
        args = [a.strip('"') for a in command.split()]
        assert args[:2] == ["pip", "install"]
        out = subprocess.run([sys.executable, "-m", "pip", "install", "--dry-run", "--no-deps", "--no-index",
                              "--no-build-isolation",
                              *[a for a in args[2:] if not a.startswith("torch==")]], cwd=cwd,
                             capture_output=True, text=True, timeout=300)
        assert out.returncode == 0 and "does not provide the extra" not in out.stderr, out.stderr[-2000:]
