"""Independent tasks in worker processes, the one process pool of aarb-gym: spawned (no fork of a process that may
hold torch or BLAS threads), results in task order, so the numbers never depend on the number of workers."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed


def spawn_map(fn, tasks: list, workers: int = 1, on_done=None, isolated: bool = False) -> list:
    """``[fn(task) for task in tasks]``, in ``workers`` spawned processes when there are several tasks (or always,
    with ``isolated``: never in the calling process, as a training, which sets torch's threads, must run).
    ``on_done(i, result)`` is
    called in the calling process as each task finishes, in the order they finish."""
    results: list = [None] * len(tasks)
    workers = max(1, min(int(workers), len(tasks)))
    if workers == 1 and not isolated:
        for i, task in enumerate(tasks):
            results[i] = fn(task)
            if on_done is not None:
                on_done(i, results[i])
        return results
    if not tasks:
        return results
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(fn, task): i for i, task in enumerate(tasks)}
        for future in as_completed(futures):
            i = futures[future]
            results[i] = future.result()
            if on_done is not None:
                on_done(i, results[i])
    return results
