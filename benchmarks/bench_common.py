"""What the speed benchmarks share: one thread for every pool, the machine's load, medians, an atomic JSON file.

Import this module before numpy (and torch, numba): the thread-count variables are read when those libraries
load, so they are set here, on import. ``single_thread()`` then also caps the pools already loaded
(threadpoolctl), so every number is a single-core number, comparable across runs and machines.
"""

from __future__ import annotations

import os

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
                    "VECLIB_MAXIMUM_THREADS", "NUMBA_NUM_THREADS")
for _name in THREAD_VARIABLES:
    os.environ[_name] = "1"

import json
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from threadpoolctl import threadpool_info, threadpool_limits


def single_thread():
    """A context manager capping every loaded BLAS / OpenMP pool at one thread (threadpoolctl)."""
    return threadpool_limits(limits=1)


def thread_report() -> str:
    """One line: the variables set and each loaded pool's thread count (call inside ``single_thread()``)."""
    counts: dict[str, int] = {}
    for pool in threadpool_info():
        key = f"{pool.get('internal_api', '?')} {pool.get('num_threads', '?')} thread"
        counts[key] = counts.get(key, 0) + 1
    pools = ", ".join(key + (f" (x{count})" if count > 1 else "") for key, count in counts.items())
    numba = sys.modules.get("numba")
    numba_part = f"; numba {numba.__version__} loaded, {numba.config.NUMBA_NUM_THREADS} thread" if numba else ""
    return (f"threads: one ({'/'.join(v.split('_')[0] for v in THREAD_VARIABLES)} thread variables = 1 before numpy "
            f"loads; pools: {pools or 'none loaded'}{numba_part})")


def load_average() -> tuple[float, float, float] | None:
    """The 1, 5 and 15 minute load averages (None where the OS has none)."""
    try:
        return os.getloadavg()
    except OSError:
        return None


def format_load(load) -> str:
    return "n/a" if load is None else " ".join(f"{x:.2f}" for x in load) + " (1, 5, 15 min)"


def machine() -> dict:
    """What a reader needs to compare two runs: when, where, which versions."""
    import numpy  # imported here: after the thread variables above

    info = {"time": time.strftime("%Y-%m-%d %H:%M:%S"), "host": platform.node(), "system": platform.system(),
            "machine": platform.machine(), "cpus": os.cpu_count(), "python": platform.python_version(),
            "numpy": numpy.__version__}
    for package in ("gymnasium", "stable_baselines3", "torch", "numba"):
        module = sys.modules.get(package)
        if module is not None:
            info[package] = module.__version__
    return info


def header(title: str, load=None) -> dict:
    """Print the run's header (machine, threads, load at start: ``load``, read now if None) and return it for
    the JSON file."""
    info = machine()
    load = load_average() if load is None else load
    versions = ", ".join(f"{k} {info[k]}" for k in ("python", "numpy", "gymnasium", "stable_baselines3", "torch",
                                                   "numba") if k in info)
    print(f"{title}: {info['time']}, {info['system']} {info['machine']}, {info['cpus']} CPUs; {versions}")
    print(thread_report())
    print(f"load average at start: {format_load(load)}")
    info["threads"] = thread_report()
    info["load_average_start"] = load
    return info


def footer(info: dict) -> None:
    load = load_average()
    info["load_average_end"] = load
    print(f"load average at end:   {format_load(load)}")


def finish(result: dict, started: float, json_path) -> None:
    """The run's closing lines: the load at its end, its wall time, and the JSON file if asked."""
    print()
    footer(result["machine"])
    result["wall_time_s"] = time.perf_counter() - started
    print(f"wall time {result['wall_time_s']:.0f} s")
    if json_path:
        write_json(json_path, result)
        print(f"wrote {json_path}")


def median(values) -> float:
    return float(statistics.median(values))


def write_json(path: str | Path, data) -> None:
    """Write ``data`` as JSON atomically: a temporary file in the same folder, fsynced, then renamed over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle = tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=f".{path.name}.", suffix=".tmp", delete=False)
    try:
        with handle:
            json.dump(data, handle, indent=2)
            handle.write("\n")
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(handle.name, path)
    except BaseException:
        Path(handle.name).unlink(missing_ok=True)
        raise
