"""Files of the agents layer: atomic writes, run-directory names and checkpoint manifests.

A file is written under a temporary name in its folder (``.<name>.tmp-<pid>``), flushed to disk and renamed
onto its name (``os.replace``, atomic on POSIX): a reader, or a run restarted after ``kill -9``, finds the old
file or the new one, never half of one. A checkpoint (model with its optimiser state, VecNormalize statistics,
SAC's replay buffer; SB3's ``CheckpointCallback`` file names) is complete once the manifest
``checkpoints/latest.json`` names it: the manifest is written last, with each file's sha256. A command writing a
directory holds its lock file (``exclusive``); results a later run reuses are sealed (``write_sealed``).
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import os
import socket
import sys
import threading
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
    the temporary file is removed and ``path`` keeps its old content (an OSError is raised again naming ``path``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}{TMP_MARK}{os.getpid()}")
    try:
        write(tmp)
        with open(tmp, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as error:  # a full disk, say: named by the file meant, which keeps its old content
        tmp.unlink(missing_ok=True)
        raise OSError(error.errno, error.strerror or str(error), str(path)) from error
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

def check_output_dir(path: str | Path) -> Path:
    """``path`` as a directory to write into (created when missing); ValueError when it, or a folder above it, is a
    file."""
    path = Path(path)
    if not str(path):
        raise ValueError("output directory '': allowed: a directory path")
    for part in (path, *path.parents):
        if part.exists() and not part.is_dir():
            where = "" if part == path else f" (its parent {str(part)!r} is a file)"
            raise ValueError(f"output directory {str(path)!r} is not a directory{where}; allowed: a directory, "
                             "created when missing")
    return path


def new_run_dir(root: str | Path, name: str, tag: str = "") -> Path:
    """Create and return ``root/<name>-<YYYYmmdd-HHMMSS>[-<tag>]``, with ``-2``, ``-3``, ... appended when
    that name is taken (created exclusively: two processes never get the same directory)."""
    if not name or "/" in name:
        raise ValueError(f"run name {name!r}; allowed: a non-empty name without '/'")
    root = check_output_dir(root)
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


# --- one writer per directory ------------------------------------------------------------------------

LOCK = ".aarb.lock"
"""In a run, benchmark or evaluation directory while a command writes it: its owner's host, pid, start and command."""


class DirectoryInUse(ValueError):
    """A second command asked to write a directory that another command is writing."""


def _stat(pid: int) -> list[str] | None:
    """The fields of /proc/<pid>/stat after the command name (state first; Linux; None elsewhere or when gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def _start_ticks(pid: int) -> str | None:
    """The process's start time in clock ticks since boot (Linux /proc; None elsewhere or when gone)."""
    fields = _stat(pid)
    return fields[19] if fields and len(fields) > 19 else None


def process_record(pid: int | None = None) -> dict:
    """A process of this host (default: this one) as another can recognise it later: host, pid and start time (a
    reused pid is another process)."""
    pid = os.getpid() if pid is None else int(pid)
    return {"host": socket.gethostname(), "pid": pid, "start": _start_ticks(pid)}


def process_alive(record: dict) -> bool:
    """Whether the process of ``record`` (``process_record``, on this host) still runs."""
    pid = int(record.get("pid", -1))
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    fields = _stat(pid)  # read once: its state, then its start time
    if fields and fields[0] in ("Z", "X"):  # killed, not yet reaped by its parent (or by an init that never reaps)
        return False
    start = record.get("start")
    return start is None or (fields is not None and len(fields) > 19 and fields[19] == start)


def _age_s(path: Path) -> float:
    try:
        return time.time() - path.stat().st_mtime
    except OSError:
        return 0.0


LOCK_BEAT_S = 10.0
"""How often a lock's owner refreshes its file's modification time (its heartbeat), s."""
LOCK_STALE_S = 60.0
"""A lock of another host whose heartbeat is older than this is stale (its owner's node was lost), s. Assumes the
hosts' clocks agree to well within it (NTP)."""


@contextlib.contextmanager
def _heartbeat(lock: Path):
    """Refresh ``lock``'s modification time every ``LOCK_BEAT_S`` while the block runs (a daemon thread)."""
    stop = threading.Event()

    def beat():
        while not stop.wait(LOCK_BEAT_S):
            with contextlib.suppress(OSError):
                os.utime(lock)

    thread = threading.Thread(target=beat, name=f"heartbeat {lock}", daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


@contextlib.contextmanager
def exclusive(folder: str | Path, what: str = ""):
    """Hold ``folder``'s lock file (``LOCK``) while the block writes the folder. Another live owner: DirectoryInUse
    naming it. A lock left by a process that is gone (killed with SIGKILL, say) is stale: it is taken over. A lock
    of another host, whose process cannot be checked, is live while its owner's heartbeat beats (``LOCK_BEAT_S``)
    and stale once it has been silent for ``LOCK_STALE_S`` (that host, or its node of a cluster, was lost)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    lock = folder / LOCK
    mine = {**process_record(), "command": what or " ".join(sys.argv[:3]), "since": time.strftime("%Y-%m-%d %H:%M:%S")}
    for _ in range(50):
        try:
            descriptor = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                owner = json.loads(lock.read_text())
            except (OSError, ValueError):
                owner = {}
            if not owner and _age_s(lock) < 2.0:  # its owner is writing it this moment
                time.sleep(0.1)
                continue
            if owner.get("pid") == os.getpid() and owner.get("host") == mine["host"]:
                yield lock  # this process holds it already (a benchmark's evaluation in its own directory)
                return
            here = owner.get("host") == mine["host"]
            if owner and (process_alive(owner) if here else _age_s(lock) < LOCK_STALE_S):
                where = "" if here else f" on host {owner.get('host')}"
                raise DirectoryInUse(f"{folder} is being written by {owner.get('command', '?')!r} (pid "
                                     f"{owner.get('pid')}{where}, since {owner.get('since')}); wait for it to "
                                     "finish, or write into another directory") from None
            lock.unlink(missing_ok=True)  # stale: its owner is gone (or the file was left unreadable)
            continue
        try:
            with os.fdopen(descriptor, "w") as handle:
                json.dump(mine, handle)
        except OSError as error:  # a full disk
            lock.unlink(missing_ok=True)
            raise OSError(error.errno, error.strerror or str(error), str(lock)) from error
        break
    else:
        raise DirectoryInUse(f"{folder}: could not take its lock {lock}")
    try:
        with _heartbeat(lock):
            yield lock
    finally:
        lock.unlink(missing_ok=True)


# --- checksums --------------------------------------------------------------------------------------------

def sha256_file(path: str | Path) -> str:
    """The sha256 of a file's bytes (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


SEAL = ".sha256"
"""A sealed file's checksum sits beside it: ``<name>.sha256`` (the sha256 of its bytes, written after them)."""


def write_sealed(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, then its checksum beside it (``SEAL``): a file a later read can tell
    from a truncated or edited one."""
    path = Path(path)
    write_atomic_bytes(path, data)
    write_atomic_text(path.with_name(path.name + SEAL), hashlib.sha256(data).hexdigest() + "\n")


def read_sealed(path: str | Path) -> bytes | None:
    """The bytes of a file ``write_sealed`` wrote, or None when it is missing, its checksum is, or they disagree (a
    truncated, edited or half-replaced file: the caller computes it again)."""
    path = Path(path)
    try:
        data = path.read_bytes()
        expected = path.with_name(path.name + SEAL).read_text().strip()
    except OSError:
        return None
    return data if hashlib.sha256(data).hexdigest() == expected else None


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
    entry["sha256"] = {entry[key]: sha256_file(folder / entry[key]) for key in ("model", "vecnormalize",
                                                                               "replay_buffer") if key in entry}
    write_atomic_text(folder / MANIFEST, json.dumps(entry))
    for old in folder.glob(f"{PREFIX}_replay_buffer_*_steps.pkl"):
        if old.name != entry.get("replay_buffer"):
            old.unlink(missing_ok=True)
    return read_checkpoint(run_dir)


def read_checkpoint(run_dir: str | Path) -> Checkpoint:
    """The checkpoint ``checkpoints/latest.json`` names. FileNotFoundError without a manifest; ValueError
    when the manifest is unreadable, CorruptCheckpoint when it names a file that is missing or differs from the
    sha256 the manifest holds."""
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
        raise CorruptCheckpoint(f"{manifest}: names files that are missing: {missing}")
    sums = entry.get("sha256") or {}  # manifests of aarb-gym < 0.5 have none
    changed = [str(p) for p in paths.values() if p is not None and p.name in sums and sha256_file(p) != sums[p.name]]
    if changed:
        raise CorruptCheckpoint(f"{manifest}: files that do not match their checksums (truncated or edited): "
                                f"{changed}")
    return Checkpoint(steps, **paths)


class CorruptCheckpoint(ValueError):
    """A checkpoint whose manifest names files that are missing or differ from their checksums."""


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
