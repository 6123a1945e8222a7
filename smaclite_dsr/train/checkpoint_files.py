"""The names of a run's checkpoint files (`checkpoints/model_<step>.pt`, `resume_<step>.pt`) and which of
them a run holds, read from the folder alone: light (no torch), so the command line and a sweep's plan
can ask "has this run a checkpoint, at which step?" before torch loads (`train.checkpoint` reads them)."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from smaclite_dsr.scenario import scenario_label

MODEL_RE = re.compile(r"model_(\d+)\.pt$")
RESUME_RE = re.compile(r"resume_(\d+)\.pt$")
RESUME_KEPT = 2
"""Resume files kept: the newest, and one to fall back to if it is damaged."""


def checkpoint_dir(run_dir: str | Path) -> Path:
    return Path(run_dir) / "checkpoints"


def numbered(folder: Path, pattern: re.Pattern) -> list[tuple[int, Path]]:
    """(t_env, path) of the files matching `pattern`, oldest first."""
    return sorted((int(m.group(1)), p) for p in folder.glob("*.pt") if (m := pattern.fullmatch(p.name)))


def has_resume(run_dir: str | Path) -> bool:
    """Whether the run has a resume file to continue from (intact or not: loading tells)."""
    return newest_resume(run_dir) is not None


def newest_resume(run_dir: str | Path) -> Path | None:
    """The newest resume file (intact or not), None when there is none."""
    found = numbered(checkpoint_dir(run_dir), RESUME_RE)
    return found[-1][1] if found else None


def models(run_dir: str | Path) -> list[Path]:
    """The run's saved model files, oldest first; FileNotFoundError when it has none."""
    folder = checkpoint_dir(run_dir)
    found = numbered(folder, MODEL_RE)
    if not found:
        raise FileNotFoundError(f"{run_dir}: no model checkpoint (no {folder}/model_<step>.pt)")
    return [path for _, path in found]


def latest_model(run_dir: str | Path) -> Path:
    return models(run_dir)[-1]


def resume_step(run_dir: str | Path) -> int | None:
    """The step of the run's newest resume file (intact or not), None when it has none."""
    found = numbered(checkpoint_dir(run_dir), RESUME_RE)
    return found[-1][0] if found else None


def run_identity(cfg: Any) -> dict[str, str]:
    """What a checkpoint says of the run that wrote it (saved in every model and resume file), read from a
    run's config alone, so the command line can compare two runs' before torch loads."""
    return {"scenario": scenario_label(cfg.scenario), "trainer": cfg.trainer, "learner": cfg.learner}
