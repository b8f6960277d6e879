"""Files of the agents layer: atomic writes, run-directory names and checkpoint manifests.

A file is written under a temporary name in its folder (``.<name>.tmp-<pid>``), flushed to disk and renamed
onto its name (``os.replace``, atomic on POSIX): a reader, or a run restarted after ``kill -9``, finds the old
file or the new one, never half of one. A checkpoint (model with its optimiser state, VecNormalize statistics,
SAC's replay buffer; SB3's ``CheckpointCallback`` file names) is complete once the manifest
``checkpoints/latest.json`` names it: the manifest is written last.
"""

from __future__ import annotations

import itertools
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

TMP_MARK = ".tmp-"
CHECKPOINTS = "checkpoints"
MANIFEST = "latest.json"
PREFIX = "model"
"""SB3's ``CheckpointCallback(name_prefix=...)``: files ``model_<steps>_steps.zip``,
``model_vecnormalize_<steps>_steps.pkl`` and ``model_replay_buffer_<steps>_steps.pkl``."""


# --- atomic writes ----------------------------------------------------------------------------------------

def write_atomic(path: str | Path, write) -> None:
    """Call ``write(tmp_path)``, flush the file to disk and rename it onto ``path``; on any error (or Ctrl-C)
    the temporary file is removed and ``path`` keeps its old content."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}{TMP_MARK}{os.getpid()}")
    try:
        write(tmp)
        with open(tmp, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_atomic_bytes(path: str | Path, data: bytes) -> None:
    write_atomic(path, lambda tmp: tmp.write_bytes(data))


def write_atomic_text(path: str | Path, text: str) -> None:
    write_atomic(path, lambda tmp: tmp.write_text(text))


def save_model(model, path: str | Path) -> None:
    """``model.save`` (a stable-baselines3 .zip) to ``path``, atomically."""
    def write(tmp: Path) -> None:
        with open(tmp, "wb") as handle:
            model.save(handle)
    write_atomic(path, write)


def discard_partial_writes(folder: str | Path) -> list[Path]:
    """Delete the temporary files a killed process left in ``folder`` (only one process writes a run
    directory); returns them."""
    folder = Path(folder)
    partial = sorted(p for p in folder.glob(f".*{TMP_MARK}*") if not p.is_dir()) if folder.is_dir() else []
    for p in partial:
        p.unlink(missing_ok=True)
    return partial


# --- run directories --------------------------------------------------------------------------------------

def new_run_dir(root: str | Path, name: str, tag: str = "") -> Path:
    """Create and return ``root/<name>-<YYYYmmdd-HHMMSS>[-<tag>]``, with ``-2``, ``-3``, ... appended when
    that name is taken (created exclusively: two processes never get the same directory)."""
    if not name or "/" in name:
        raise ValueError(f"run name {name!r}; allowed: a non-empty name without '/'")
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    stem = f"{name}-{time.strftime('%Y%m%d-%H%M%S')}" + (f"-{tag}" if tag else "")
    for k in itertools.count(1):
        candidate = root / (stem if k == 1 else f"{stem}-{k}")
        try:
            candidate.mkdir()
            return candidate
        except FileExistsError:
            continue
    raise AssertionError("unreachable")


# --- checkpoints ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Checkpoint:
    """A complete checkpoint, as its manifest names it (paths absolute)."""

    steps: int
    model: Path
    vecnormalize: Path | None = None
    replay_buffer: Path | None = None


def checkpoint_file(folder: Path, kind: str, steps: int, extension: str) -> Path:
    """SB3's ``CheckpointCallback._checkpoint_path``: ``<folder>/model_<kind><steps>_steps.<extension>``."""
    return Path(folder) / f"{PREFIX}_{kind}{int(steps)}_steps.{extension}"


def save_checkpoint(model, run_dir: str | Path) -> Checkpoint:
    """Model (with optimiser state), VecNormalize statistics and replay buffer (when the model has them),
    each atomically, then the manifest naming them. Older checkpoints' replay buffers (large, needed only to
    resume) are deleted once the new manifest is in place; their models stay."""
    folder = Path(run_dir) / CHECKPOINTS
    steps = int(model.num_timesteps)
    model_path = checkpoint_file(folder, "", steps, "zip")
    save_model(model, model_path)
    entry: dict = {"steps": steps, "model": model_path.name}
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        stats = checkpoint_file(folder, "vecnormalize_", steps, "pkl")
        write_atomic(stats, lambda tmp: normalizer.save(str(tmp)))
        entry["vecnormalize"] = stats.name
    if getattr(model, "replay_buffer", None) is not None:
        buffer = checkpoint_file(folder, "replay_buffer_", steps, "pkl")

        def write_buffer(tmp: Path) -> None:
            with open(tmp, "wb") as handle:
                model.save_replay_buffer(handle)
        write_atomic(buffer, write_buffer)
        entry["replay_buffer"] = buffer.name
    write_atomic_text(folder / MANIFEST, json.dumps(entry))
    for old in folder.glob(f"{PREFIX}_replay_buffer_*_steps.pkl"):
        if old.name != entry.get("replay_buffer"):
            old.unlink(missing_ok=True)
    return read_checkpoint(run_dir)


def read_checkpoint(run_dir: str | Path) -> Checkpoint:
    """The checkpoint ``checkpoints/latest.json`` names. FileNotFoundError without a manifest; ValueError
    when the manifest is unreadable or names a file that is missing."""
    manifest = Path(run_dir) / CHECKPOINTS / MANIFEST
    if not manifest.is_file():
        raise FileNotFoundError(f"{run_dir}: no checkpoint (missing {manifest})")
    try:
        entry = json.loads(manifest.read_text())
        steps, files = int(entry["steps"]), {key: entry.get(key) for key in ("model", "vecnormalize", "replay_buffer")}
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"{manifest}: not a checkpoint manifest ({type(error).__name__}: {error})") from None
    if not isinstance(files["model"], str):
        raise ValueError(f"{manifest}: names no model file")
    paths = {key: None if name is None else manifest.parent / name for key, name in files.items()}
    missing = [str(p) for p in paths.values() if p is not None and not p.is_file()]
    if missing:
        raise ValueError(f"{manifest}: names files that are missing: {missing}")
    return Checkpoint(steps, **paths)


SELECTION = "selection.json"
"""In a run's ``best/``: the split the best model was chosen on (its hash), the step and the validation IQM."""


def read_selection(run_dir: str | Path) -> dict | None:
    """``best/selection.json`` of a run (None when there is none or it is unreadable)."""
    try:
        return json.loads((Path(run_dir) / "best" / SELECTION).read_text())
    except (OSError, ValueError):
        return None


HISTORY = "validation.json"
"""In a run directory: the validation split's hash and every evaluation's step, IQM and per-episode scores."""
