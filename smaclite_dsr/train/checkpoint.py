"""Checkpoints of a run, under `<run>/checkpoints/`:

- `model_<t_env>.pt` every `save_interval`: the networks and the sight controller (what `eval` needs);
- `resume.pt`, replaced atomically each time: everything a run needs to continue exactly (learner
  with optimiser and target networks, controller, RNG states, counters, running summaries, and the
  replay buffer when `save_buffer`).
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import torch

MODEL_RE = re.compile(r"model_(\d+)\.pt$")


def checkpoint_dir(run_dir: str | Path) -> Path:
    return Path(run_dir) / "checkpoints"


def rng_state(rng: np.random.Generator) -> dict[str, Any]:
    return {
        "numpy": rng.bit_generator.state,
        "torch": torch.get_rng_state(),
        "cuda": torch.cuda.get_rng_state_all() if torch.cuda.is_available() else None,
    }


def set_rng_state(rng: np.random.Generator, state: dict[str, Any]) -> None:
    rng.bit_generator.state = state["numpy"]
    torch.set_rng_state(state["torch"])
    if state.get("cuda") is not None and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def _atomic_save(obj: Any, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def _tensors(arrays: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
    return {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in arrays.items()}


def save(run_dir: str | Path, t_env: int, model: dict[str, Any], resume: dict[str, Any],
         buffer: dict[str, Any] | None) -> Path:
    """Write model_<t_env>.pt, then resume.pt (buffer arrays as tensors). Returns the model file."""
    folder = checkpoint_dir(run_dir)
    folder.mkdir(parents=True, exist_ok=True)
    model_path = folder / f"model_{t_env}.pt"
    _atomic_save({"t_env": t_env, **model}, model_path)
    payload = {"t_env": t_env, **resume}
    if buffer is not None:
        payload["buffer"] = {**buffer, "arrays": _tensors(buffer["arrays"])}
    _atomic_save(payload, folder / "resume.pt")
    return model_path


def load_resume(run_dir: str | Path, device: str | torch.device = "cpu") -> dict[str, Any]:
    path = checkpoint_dir(run_dir) / "resume.pt"
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir}: no checkpoint to resume from ({path} does not exist)")
    state = torch.load(path, map_location=device, weights_only=False)
    if "buffer" in state:
        state["buffer"]["arrays"] = {k: v.cpu().numpy() for k, v in state["buffer"]["arrays"].items()}
    return state


def latest_model(run_dir: str | Path) -> Path:
    folder = checkpoint_dir(run_dir)
    found = sorted(((int(m.group(1)), p) for p in folder.glob("model_*.pt") if (m := MODEL_RE.search(p.name))))
    if not found:
        raise FileNotFoundError(f"{run_dir}: no model checkpoint (no {folder}/model_<step>.pt)")
    return found[-1][1]


def load_model(path: str | Path, device: str | torch.device = "cpu") -> dict[str, Any]:
    return torch.load(path, map_location=device, weights_only=False)
