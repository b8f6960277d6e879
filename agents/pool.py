"""Independent tasks in worker processes, the one process pool of aarb-gym: spawned (no fork of a process that may
hold torch or BLAS threads), results in task order, so the numbers never depend on the number of workers. A worker
dies with the process that started it (Linux: ``PR_SET_PDEATHSIG``): a command killed with SIGKILL leaves no worker
behind to go on writing the directory it held (they did: orphans idle or still training, holding a run's lock).

Inside ``running_on(cluster)`` every ``spawn_map`` sends its tasks to that cluster instead (``aarb bench --ray``:
``agents.scale_out.ray_cluster.RayCluster``), with the same results in the same order."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import multiprocessing
import os
import signal
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed

PR_SET_PDEATHSIG = 1
"""prctl(2): the signal a process gets when the thread that created it ends."""


def die_with_parent(parent: int | None = None) -> None:
    """Ask the kernel to SIGKILL this process when its parent ends (Linux; elsewhere nothing). ``parent``: the pid
    of the parent that started it. When that one is gone already (killed while this process was starting up, before
    it got here: the kernel then sends nothing), end now."""
    if not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if parent is not None and os.getppid() != parent:
        os._exit(1)


_cluster = None
"""The cluster ``spawn_map`` sends its tasks to (``running_on``), None: this machine's processes."""


@contextlib.contextmanager
def running_on(cluster):
    """Within the block, every ``spawn_map`` runs its tasks as ``cluster.map(fn, tasks, on_done)`` (a list of
    results in task order, ``on_done(i, result)`` called as each finishes)."""
    global _cluster
    outer, _cluster = _cluster, cluster
    try:
        yield cluster
    finally:
        _cluster = outer


def on_cluster() -> bool:
    """Whether ``spawn_map`` runs its tasks on a cluster now (``running_on``)."""
    return _cluster is not None


def spawn_map(fn, tasks: list, workers: int = 1, on_done=None, isolated: bool = False) -> list:
    """``[fn(task) for task in tasks]``, in ``workers`` spawned processes when there are several tasks (or always,
    with ``isolated``: never in the calling process, as a training, which sets torch's threads, must run).
    ``on_done(i, result)`` is
    called in the calling process as each task finishes, in the order they finish. On a cluster (``running_on``)
    every task goes to it, ``workers`` aside: its CPUs decide how many run at once."""
    if _cluster is not None:
        return _cluster.map(fn, list(tasks), on_done)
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
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                             initializer=die_with_parent, initargs=(os.getpid(),)) as pool:
        futures = {pool.submit(fn, task): i for i, task in enumerate(tasks)}
        for future in as_completed(futures):
            i = futures[future]
            results[i] = future.result()
            if on_done is not None:
                on_done(i, results[i])
    return results
