"""``aarb bench --status BENCH_DIR``: a benchmark's progress read from its directory alone (on one machine or a
cluster: its files are the only record) - who is writing it, each training done, under way (its last checkpoint's
step) or not begun, the tuning, the cells evaluated, the report."""

from __future__ import annotations

import json
import socket
from pathlib import Path

from agents.bench.benchmark import resolved_benchmark
from agents.evaluation import cell_cache
from agents.io import CHECKPOINTS, LOCK, MANIFEST, process_alive, read_sealed


def _writer(bench_dir: Path) -> str:
    lock = bench_dir / LOCK
    try:
        owner = json.loads(lock.read_text())
    except (OSError, ValueError):
        return "not running"
    where = f"pid {owner.get('pid')} on {owner.get('host')}, since {owner.get('since')}"
    if owner.get("host") == socket.gethostname() and not process_alive(owner):
        return f"not running (its last command, {where}, was stopped: continue it with --resume {bench_dir})"
    return f"running: {owner.get('command', '?')!r} ({where})"


def _training_state(run_dir: Path, budget: int) -> tuple[str, str]:
    """('done' | 'under way' | 'not begun', detail) of one training."""
    summary = run_dir / "summary.json"
    if summary.is_file():
        return "done", f"{json.loads(summary.read_text())['steps']:,} steps"
    try:
        steps = int(json.loads((run_dir / CHECKPOINTS / MANIFEST).read_text())["steps"])
    except (OSError, ValueError, KeyError, TypeError):
        steps = None
    if steps is not None:
        return "under way", f"checkpoint at {steps:,} of {budget:,} steps"
    return ("under way", "begun, no checkpoint yet") if run_dir.is_dir() else ("not begun", "")


def bench_status(bench_dir: str | Path) -> str:
    """The progress of the benchmark in ``bench_dir`` as lines of text."""
    bench_dir = Path(bench_dir)
    bench, quick = resolved_benchmark(bench_dir)
    lines = [f"benchmark {bench_dir} ({bench.source}{', quick' if quick else ''}): {_writer(bench_dir)}"]
    states = {}
    for t in bench.trainings:
        budget = int(t.config.get("total_timesteps", 0))
        states[t.name] = _training_state(bench_dir / "train" / t.name, budget)
    done = [n for n, (s, _) in states.items() if s == "done"]
    lines.append(f"trainings: {len(done)} of {len(states)} done")
    lines += [f"  {name}: {state}{f' ({detail})' if detail else ''}" for name, (state, detail) in states.items()
              if state != "done"]
    if bench.tune:
        tuned = read_sealed(bench_dir / "tuning.json") is not None
        lines.append(f"tuning ({', '.join(bench.tune)}): {'done' if tuned else 'not done'}")
    cells = bench.suite.cells()
    evaluated = sum(read_sealed(cell_cache.cell_file(bench_dir / "cells", c)) is not None for c in cells)
    lines.append(f"cells: {evaluated} of {len(cells)} evaluated")
    report = bench_dir / "report.md"
    lines.append(f"report: {report}" if report.is_file() else "report: not written yet")
    return "\n".join(lines)


__all__ = ["bench_status"]
