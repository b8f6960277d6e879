"""Independent tasks in worker processes: spawned (no fork of a process that may hold torch or BLAS threads),
results in task order, so the numbers never depend on the number of workers."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor


def spawn_map(fn, tasks: list, workers: int = 1) -> list:
    """``[fn(task) for task in tasks]``, in ``workers`` spawned processes when there are several tasks."""
    workers = max(1, min(int(workers), len(tasks)))
    if workers == 1:
        return [fn(task) for task in tasks]
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        return list(pool.map(fn, tasks))
