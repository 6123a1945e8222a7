"""Checkpoints of a run, under `<run>/checkpoints/`:

- `model_<t_env>.pt` every `save_interval`: the networks and the sight controller (what `eval` needs);
  the newest `keep_checkpoints` of them are kept (0 keeps all);
- `resume_<t_env>.pt`: everything a run needs to continue exactly (learner with optimiser and target
  networks, controller, RNG states, counters, running summaries, and the replay buffer when
  `save_buffer`); the two newest are kept, the older one being the fallback.

Every file is written atomically with a `<file>.sha256` beside it (both written to temporary files,
flushed to disk, then renamed: `files.write_atomic`), so a full or read-only disk leaves the
checkpoints as they were and no temporary file behind. Loading verifies the checksum, that torch can
read the file, and that every weight and buffer value is finite; a file that fails is rejected with a
`CheckpointError` naming it, and resuming falls back to the newest intact resume file with a message
on stderr.
"""
from __future__ import annotations

import hashlib
import io
import re
import sys
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import torch

from smaclite_dsr.train import files
from smaclite_dsr.train.checkpoint_files import (  # noqa: F401
    MODEL_RE,
    RESUME_KEPT,
    RESUME_RE,
    checkpoint_dir,
    has_resume,
    latest_model,
    models,
    newest_resume,
    numbered,
    run_identity,
)


class CheckpointError(ValueError):
    """A checkpoint file is missing its checksum, damaged, unreadable or holds non-finite values."""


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


# ----- writing ---------------------------------------------------------------------------------------
def _checksum_path(path: Path) -> Path:
    return path.with_name(path.name + ".sha256")


def _save(obj: Any, path: Path) -> None:
    """The file and its checksum, both written in full before either is renamed into place: a failed
    write (a full disk) leaves the files of that name as they were; a crash between the two renames
    leaves a checksum that does not match, so the file reads as damaged and is skipped."""
    buf = io.BytesIO()
    torch.save(obj, buf)
    data = buf.getvalue()
    checksum = f"{hashlib.sha256(data).hexdigest()}  {path.name}\n".encode()
    files.write_atomic([(path, data), (_checksum_path(path), checksum)])


def _tensors(arrays: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
    return {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in arrays.items()}


def _prune(folder: Path, pattern: re.Pattern, keep: int) -> None:
    if keep <= 0:
        return
    for _, path in numbered(folder, pattern)[:-keep]:
        files.remove(_checksum_path(path))
        files.remove(path)


def save(run_dir: str | Path, t_env: int, model: dict[str, Any], resume: dict[str, Any],
         buffer: dict[str, Any] | None, keep_checkpoints: int = 0) -> Path:
    """Write model_<t_env>.pt, then resume_<t_env>.pt (buffer arrays as tensors), then prune old files.
    Returns the model file."""
    folder = files.make_dirs(checkpoint_dir(run_dir))
    model_path = folder / f"model_{t_env}.pt"
    _save({"t_env": t_env, **model}, model_path)
    payload = {"t_env": t_env, **resume}
    if buffer is not None:
        payload["buffer"] = {**buffer, "arrays": _tensors(buffer["arrays"])}
    _save(payload, folder / f"resume_{t_env}.pt")
    _prune(folder, MODEL_RE, keep_checkpoints)
    _prune(folder, RESUME_RE, RESUME_KEPT)
    return model_path


# ----- reading ---------------------------------------------------------------------------------------
def _non_finite(obj: Any, where: str = "") -> Iterator[str]:
    """Where (dotted keys) `obj` holds a NaN or an infinity: tensors, arrays and floats, nested."""
    if isinstance(obj, torch.Tensor):
        if obj.is_floating_point() and not bool(torch.isfinite(obj).all()):
            yield f"{where} ({int((~torch.isfinite(obj)).sum())} of {obj.numel()} values)"
    elif isinstance(obj, np.ndarray):
        if obj.dtype.kind == "f" and not np.isfinite(obj).all():
            yield f"{where} ({int((~np.isfinite(obj)).sum())} of {obj.size} values)"
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _non_finite(v, f"{where}.{k}" if where else str(k))
    elif isinstance(obj, (list, tuple)) and len(obj) and isinstance(obj[0], (torch.Tensor, np.ndarray, dict)):
        for i, v in enumerate(obj):
            yield from _non_finite(v, f"{where}[{i}]")


_FINITE_PARTS = ("learner", "buffer")
"""The parts of a checkpoint that must be finite (weights, optimiser moments, stored episodes); the
controller's statistics may hold infinities by design (an untried range's UCB)."""


def verify(path: str | Path, device: str | torch.device = "cpu") -> dict[str, Any]:
    """Load one checkpoint file after checking its checksum; reject non-finite weights and buffers."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint file")
    sums = _checksum_path(path)
    if not sums.is_file():
        raise CheckpointError(f"{path}: no checksum file {sums.name} (the write did not finish)")
    words = sums.read_text().split()
    expected = words[0] if words else ""
    data = path.read_bytes()
    actual = hashlib.sha256(data).hexdigest()
    if actual != expected:
        raise CheckpointError(f"{path}: damaged (its sha256 {actual[:12]}... does not match {sums.name}'s "
                              f"{expected[:12] or 'empty'}...)")
    try:  # the bytes just verified, not the file again
        state = torch.load(io.BytesIO(data), map_location=device, weights_only=False)
    except Exception as exc:  # noqa: BLE001 - any failure to unpickle means the file is unusable
        raise CheckpointError(f"{path}: unreadable ({type(exc).__name__}: {exc})") from None
    if not isinstance(state, dict) or "t_env" not in state:
        raise CheckpointError(f"{path}: not a checkpoint of this package (no t_env)")
    bad = [w for part in _FINITE_PARTS if part in state for w in _non_finite(state[part], part)]
    if bad:
        raise CheckpointError(f"{path}: non-finite values in {', '.join(bad[:5])}"
                              + (f" and {len(bad) - 5} more" if len(bad) > 5 else ""))
    return state


def load_resume(run_dir: str | Path, device: str | torch.device = "cpu", stream=None) -> dict[str, Any]:
    """The newest intact resume file's state; a damaged newer one is skipped with a message."""
    folder = checkpoint_dir(run_dir)
    found = numbered(folder, RESUME_RE)
    if not found:
        raise FileNotFoundError(f"{run_dir}: no checkpoint to resume from (no {folder}/resume_<step>.pt)")
    problems = []
    for t_env, path in reversed(found):
        try:
            state = verify(path, device)
        except CheckpointError as exc:
            problems.append(str(exc))
            continue
        if problems:
            print(f"checkpoint: skipped {len(problems)} damaged file(s): {'; '.join(problems)}; "
                  f"resuming from {path.name} (step {t_env:,})", file=stream or sys.stderr, flush=True)
        if "buffer" in state:
            state["buffer"]["arrays"] = {k: v.cpu().numpy() for k, v in state["buffer"]["arrays"].items()}
        return state
    raise CheckpointError(f"{run_dir}: no intact checkpoint to resume from: {'; '.join(problems)}")


def load_model(path: str | Path, device: str | torch.device = "cpu") -> dict[str, Any]:
    return verify(path, device)


def _networks(learner_state: dict[str, Any]) -> dict[str, dict[str, torch.Tensor]]:
    """The networks of a learner's state (entries that are a module's state dict: names -> tensors)."""
    return {k: v for k, v in learner_state.items() if isinstance(v, dict) and v
            and all(isinstance(t, torch.Tensor) for t in v.values())}


def check_belongs(state: dict[str, Any], path: str | Path, cfg: Any, learner_state: dict[str, Any],
                  networks: tuple[str, ...] | None = None) -> None:
    """Refuse a checkpoint of another run before its weights are copied, in the run's terms: the run it
    names (scenario, trainer, learner) when it names one, else the first weight whose shape differs from the
    network this run's config makes (`learner_state`: that learner's fresh state; `networks`: only these)."""
    ours = run_identity(cfg)
    theirs = state.get("run")
    if isinstance(theirs, dict):
        diff = [f"{k} {theirs.get(k)!r}" for k in ours if theirs.get(k) != ours[k]]
        if diff:
            raise CheckpointError(f"{path}: a checkpoint of another run ({', '.join(diff)}); this run's config.yaml "
                                  f"says scenario {ours['scenario']!r}, trainer {ours['trainer']!r} "
                                  f"({ours['learner']}): give a model or resume file of this run")
    mine, saved = _networks(learner_state), state.get("learner")
    if not isinstance(saved, dict):
        raise CheckpointError(f"{path}: holds no learner state")
    for net, weights in mine.items():
        if networks is not None and net not in networks:
            continue
        there = saved.get(net)
        if not isinstance(there, dict):
            raise CheckpointError(f"{path}: has no {net} network, which this run's {ours['trainer']} "
                                  f"({ours['learner']}) has: the file is of another trainer")
        for key, tensor in weights.items():
            other = there.get(key)
            shape = tuple(other.shape) if isinstance(other, torch.Tensor) else None
            if shape != tuple(tensor.shape):
                found = "absent" if shape is None else f"of shape {list(shape)}"
                raise CheckpointError(f"{path}: its {net} weight {key} is {found}, but this run's config "
                                      f"({ours['scenario']}, {ours['trainer']}) makes it {list(tensor.shape)}: the "
                                      "file is of another run, or the run folder's config.yaml is")


def newest_intact_model(run_dir: str | Path, before: int | None = None) -> tuple[int, Path] | None:
    """(t_env, path) of the newest model file that verifies, among those older than step `before`
    (all when None); None when there is none."""
    for t_env, path in reversed(numbered(checkpoint_dir(run_dir), MODEL_RE)):
        if before is not None and t_env >= before:
            continue
        try:
            verify(path)
        except CheckpointError:
            continue
        return t_env, path
    return None
