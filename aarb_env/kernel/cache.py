"""The compiled kernels' disk cache, kept in step with their sources.

numba keys a function's cache on its own source file only (its documented limitation): ``linear.py``'s loops
inline ``nonlinear.py``'s functions, so after an edit of ``nonlinear.py`` alone the cached loops
would keep the old code. ``drop_stale`` (called before the kernels are compiled) compares a SHA-256 of all
kernel sources with the one recorded in ``__pycache__/kernels.sha256`` and, when they differ, deletes the
kernels' cache files there, so the next call compiles from the current sources.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

SOURCES = ("linear.py", "nonlinear.py")
"""The files of the compiled kernels (in ``aarb_env``)."""


def sources_hash(folder: Path) -> str:
    digest = hashlib.sha256()
    for name in SOURCES:
        digest.update((folder / name).read_bytes())
    return digest.hexdigest()


def drop_stale(folder: Path | None = None) -> bool:
    """Delete the kernels' numba cache files in ``folder/__pycache__`` when the sources changed since they were
    written; True if it deleted any. Silent where the folder is not writable (an installed package: its files
    change only together, and numba's per-file stamps then see it)."""
    folder = Path(__file__).parent if folder is None else Path(folder)
    cache = folder / "__pycache__"
    stamp = cache / "kernels.sha256"
    current = sources_hash(folder)
    try:
        if stamp.is_file() and stamp.read_text() == current:
            return False
        stale = [p for name in SOURCES for p in cache.glob(f"{Path(name).stem}.*.nb[ic]")]
        for path in stale:
            path.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        tmp = stamp.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(current)
        tmp.replace(stamp)
        return bool(stale)
    except OSError:
        return False
