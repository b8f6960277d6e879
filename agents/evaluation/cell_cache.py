"""Finished cells of an evaluation kept on disk (``<out_dir>/cells/<cell>.pkl``, written atomically), so that
an interrupted ``aarb eval`` or ``aarb bench`` given the same output directory resumes where it stopped. An
entry is used only when its key - what the cell's numbers depend on - is the same and its bytes match the checksum
beside it (``agents.io.write_sealed``); a truncated, edited or unreadable one is evaluated again.
"""

from __future__ import annotations

import hashlib
import json
import pickle
from pathlib import Path

import aarb_env
from agents.io import read_sealed, write_sealed
from agents.protocol.results import ROW_KEYS


def _models(run) -> list:
    """The files the run's model loads (model and statistics), with their modification times."""
    from agents.training.policy import model_files

    try:
        files = model_files(run.path, run.vecnormalize)
    except (FileNotFoundError, ValueError):
        return []  # no model: the cell reports it
    return [(str(f), f.stat().st_mtime_ns) for f in files]


def cell_key(suite, cell, specs) -> str:
    """What a cell's numbers depend on: the row format, the suite (seeds, env options, held-out split), the
    cell, its vehicle's parameters (their sha256: a vehicle file edited under the same name is another vehicle), the
    policies (a tuned baseline's options, the modification times of an agent's model files) and the
    package's version (a new physics is a new version: cells of an older one are computed again)."""
    policies = [(s.label, s.baseline, s.plugin, s.settings, s.options, [(r.seed, _models(r)) for r in s.runs])
                for s in specs]
    text = json.dumps({"columns": ROW_KEYS, "suite": suite.to_dict(), "cell": cell.label,
                       "vehicle": suite.vehicle_digests()[cell.vehicle], "policies": policies,
                       "version": aarb_env.__version__}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def cell_file(cache_dir: str | Path, cell) -> Path:
    """Where a cell of an evaluation is kept in its cache folder."""
    return Path(cache_dir) / f"{cell.slug}.pkl"


def load(cache_dir: str | Path, cell, key: str):
    """(rows, series) of the cell saved with this key, or None."""
    data = read_sealed(cell_file(cache_dir, cell))
    if data is None:
        return None
    try:
        entry = pickle.loads(data)
        if entry["key"] == key:
            return entry["rows"], entry["series"]
    except (pickle.UnpicklingError, EOFError, KeyError, TypeError, AttributeError, ValueError):
        pass  # a file of another format: evaluate again
    return None


def store(cache_dir: str | Path, cell, key: str, rows: list[dict], series: dict) -> None:
    write_sealed(cell_file(cache_dir, cell), pickle.dumps({"key": key, "rows": rows, "series": series}))
