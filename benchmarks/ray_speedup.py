"""The benchmark on a Ray cluster of one node and of two, side by side in one run: ``aarb bench --quick --ray`` on a
head alone (one CPU), then with a second node (one CPU more) on this machine, and the single-machine ``aarb bench
--quick`` (its 2 worker processes) for reference; each a fresh benchmark directory, ``--repeats`` times (the
one-node and single-machine runs alternated, then the two-node runs).
Prints each run's wall time, the medians and the speed-up of two nodes over one, and checks that every run gave the
same results rows.

    python benchmarks/ray_speedup.py [--repeats N] [--benchmark FILE]

Starts and stops its own cluster (token authentication, dashboard off); needs `pip install -e '.[ray]'`.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import secrets
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BIN = Path(sys.executable).parent


def _ray(*args: str, env: dict) -> str:
    out = subprocess.run([str(BIN / "ray"), *args], capture_output=True, text=True, env=env)
    if out.returncode != 0:
        sys.exit(f"ray {' '.join(args)} failed:\n{out.stdout[-2000:]}{out.stderr[-2000:]}")
    return out.stdout + out.stderr


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _bench(args: list[str], out: Path, env: dict) -> tuple[float, list[dict]]:
    start = time.perf_counter()
    run = subprocess.run([str(BIN / "aarb"), "bench", *args, "--output-dir", str(out)], capture_output=True, text=True,
                         env=env)
    seconds = time.perf_counter() - start
    if run.returncode != 0:
        sys.exit(f"aarb bench {' '.join(args)} failed:\n{run.stdout[-3000:]}{run.stderr[-3000:]}")
    [bench_dir] = out.glob("bench-*")
    with open(bench_dir / "results.csv") as f:
        rows = [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(f)]
    shutil.rmtree(out)
    return seconds, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=1, help="runs of each kind, alternated (default 1)")
    parser.add_argument("--benchmark", default=None, help="a benchmark file (default: the shipped one, --quick)")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="aarb-ray-speedup-"))
    token = work / "token"
    token.write_text(secrets.token_hex(32))
    token.chmod(0o600)
    env = {**os.environ, "RAY_AUTH_TOKEN_PATH": str(token)}
    common = ["--num-cpus", "1", "--disable-usage-stats", "--object-store-memory", "200000000"]
    port = _free_port()
    bench_args = ([args.benchmark] if args.benchmark else []) + ["--quick"]
    times: dict[str, list[float]] = {"one node": [], "two nodes": [], "one machine, 2 workers": []}
    reference = None
    try:
        head_log = _ray("start", "--head", "--port", str(port), "--include-dashboard=false", *common, env=env)
        address = re.search(r"ray start --address='([^']+)'", head_log).group(1)
        runs = [("one node", True), ("one machine, 2 workers", False)] * args.repeats
        runs += [("two nodes", True)] * args.repeats
        for kind, on_ray in runs:
            if kind == "two nodes" and not times["two nodes"]:
                _ray("start", "--address", address, *common, env=env)  # the second node, from here on
                time.sleep(2)
            seconds, rows = _bench(bench_args + (["--ray", address] if on_ray else []), work / "out", env)
            reference = rows if reference is None else reference
            times[kind].append(seconds)
            print(f"{kind:>24}: {seconds:6.1f} s ({'same rows' if rows == reference else 'ROWS DIFFER'})", flush=True)
    finally:
        subprocess.run([str(BIN / "ray"), "stop", "--force"], capture_output=True, env=env)
        shutil.rmtree(work, ignore_errors=True)
    medians = {kind: statistics.median(t) for kind, t in times.items() if t}
    print()
    for kind, median in medians.items():
        print(f"{kind:>24}: median {median:6.1f} s over {len(times[kind])} run(s)")
    print(f"two nodes over one: {medians['one node'] / medians['two nodes']:.2f}x; "
          f"two nodes against one machine's 2 workers: {medians['one machine, 2 workers'] / medians['two nodes']:.2f}x")


if __name__ == "__main__":
    main()
