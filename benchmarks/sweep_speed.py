"""Sweep throughput: the wall time of one ``aarb sweep`` study run by one worker and by two, side by side.

    python benchmarks/sweep_speed.py [--trials N] [--steps S] [--workers 1 2 ...] [--json PATH]

Each case is a fresh study on its own embedded journal (``agents.scale_out.studies``) over the same trials: the shipped
``ppo_mixed_in_loop`` config at S steps per trial, one seed, no pruning, and a learning rate drawn from
[2.9e-4, 3.1e-4] (so that every trial costs the same and the cases differ only in their workers). Every
worker is a separate ``aarb sweep`` process started as a user would, with one BLAS thread; the first creates
the study, the others join it. The speed-up is the one-worker time over the k-worker time (k workers on a
2-core machine: at most 2).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bench_common  # noqa: F401  (first: one thread for every pool, before numpy and torch load)

# isort: split
from bench_common import load_average

REPO = Path(__file__).resolve().parents[1]
SPACE = """\
params:
  algo.learning_rate: {type: float, low: 2.9e-4, high: 3.1e-4}
seeds: 1
sampler: {name: random, seed: 0}
pruner: {name: none}
enqueue_config: false
"""


def run_case(folder: Path, workers: int, trials: int, steps: int) -> float:
    """Wall time [s] of ``trials`` trials run by ``workers`` worker processes on one fresh study."""
    folder.mkdir(parents=True)
    (folder / "space.yaml").write_text(SPACE)
    (folder / "config.yaml").write_text(f"base: ppo_mixed_in_loop\ntotal_timesteps: {steps}\n"
                                        f"eval: {{every_steps: {steps}, scenarios: [bump]}}\n"
                                        f"output_dir: {folder / 'runs'}\n")
    env = {**os.environ, "PYTHONPATH": str(REPO), "OPENBLAS_NUM_THREADS": "1"}
    base = [sys.executable, "-m", "agents.cli", "sweep", str(folder / "config.yaml"), "--space",
            str(folder / "space.yaml"), "--storage", f"journal:{folder / 'study.journal'}"]
    start = time.perf_counter()
    processes = []
    for k in range(workers):
        log = open(folder / f"worker{k}.log", "w")
        processes.append(subprocess.Popen(base + (["--trials", str(trials)] if k == 0 else []), cwd=folder, env=env,
                                          stdout=log, stderr=subprocess.STDOUT))
        if k == 0:
            time.sleep(2.0)  # the first worker creates the study; the others join it
    codes = [p.wait() for p in processes]
    elapsed = time.perf_counter() - start
    if any(codes):
        raise SystemExit(f"a worker failed ({codes}); see {folder}/worker*.log")
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=4)
    parser.add_argument("--steps", type=int, default=300_000)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--json", help="write the numbers here")
    args = parser.parse_args()
    print(f"load average at start: {load_average()}")
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in args.workers:
            times[workers] = run_case(Path(tmp) / f"w{workers}", workers, args.trials, args.steps)
            print(f"{workers} worker(s): {args.trials} trials of {args.steps:,} steps in {times[workers]:.0f} s")
    one = times.get(1)
    for workers, seconds in times.items():
        if one and workers != 1:
            print(f"speed-up of {workers} workers over 1: {one / seconds:.2f}x")
    print(f"load average at end: {load_average()}")
    if args.json:
        Path(args.json).write_text(json.dumps({"trials": args.trials, "steps": args.steps, "wall_time_s": times}))


if __name__ == "__main__":
    main()
