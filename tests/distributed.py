"""Helpers of the sweep and distributed-benchmark tests: tiny configs, worker processes, the PostgreSQL URL and the
Ray cluster's address."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]

# The tiny trainings evaluate at their first step and at their last only (eval.every_steps = the budget): these
# tests check how workers share a study or a benchmark, and no evaluation in between takes part in that. The
# checkpoints every 512 steps stay: the kill tests wait for the first one to kill a worker mid-trial.
TINY_CONFIG = """\
base: ppo_mixed_in_loop
total_timesteps: {steps}
num_envs: 8
algo: {{n_steps: 64, batch_size: 256, n_epochs: 2}}
eval: {{every_steps: {steps}, scenarios: [bump], validation_episodes: 4, baselines: [passive], figure_scenario: bump}}
checkpoint_every_steps: 512
"""

TINY_SPACE = """\
params:
  algo.learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, log: true}
  policy.net_arch: {type: categorical, choices: [[16], [32, 32]]}
seeds: 1
sampler: {name: random, seed: 0}
pruner: {name: none}
"""

TINY_BENCHMARK = """\
seeds: 2
validation: {{episodes: 4}}
suite: {{scenarios: [bump, bank], heldout: 0, setups: [setup1], drivers: [hands_off], fidelities: [design], seeds: 2,
         policies: [passive, lqr]}}
agents:
  - {{label: ppo, config: {config}, total_timesteps: {steps}, setups: [setup1],
     set: {{num_envs: 8, algo.n_steps: 64, algo.batch_size: 256, algo.n_epochs: 2, eval.every_steps: {steps},
           eval.scenarios: [bump], eval.baselines: [passive], eval.figure_scenario: bump,
           checkpoint_every_steps: 512}}}}
workers: 2
"""


def write_sweep_files(folder: Path, steps: int = 1024) -> tuple[Path, Path]:
    config, space = folder / "tiny.yaml", folder / "space.yaml"
    config.write_text(TINY_CONFIG.format(steps=steps) + f"output_dir: {folder / 'runs'}\n")
    space.write_text(TINY_SPACE)
    return config, space


def write_benchmark(folder: Path, steps: int = 1024) -> Path:
    """A benchmark of two tiny PPO trainings (``steps`` each, a checkpoint every 512) and two cells."""
    path = folder / "tiny_bench.yaml"
    path.write_text(TINY_BENCHMARK.format(config=REPO_ROOT / "configs" / "ppo_mixed_hands_off.yaml", steps=steps))
    return path


def results_rows(bench_dir: Path) -> list[dict]:
    """A benchmark's results.csv rows without their timing column (the one thing that differs between runs)."""
    import csv

    with open(bench_dir / "results.csv") as f:
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(f)]


def aarb(*args: str, cwd: Path) -> subprocess.Popen:
    """An ``aarb`` command in its own process (one BLAS thread), output to a log file in ``cwd``."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "PYTHONPATH": str(REPO_ROOT)}
    log_path = cwd / f"worker-{time.monotonic_ns()}.log"
    with open(log_path, "w") as log:
        process = subprocess.Popen([sys.executable, "-m", "agents.cli", *args], cwd=cwd, env=env, stdout=log,
                                   stderr=subprocess.STDOUT)
    process.log_path = log_path
    return process


def output(process: subprocess.Popen, timeout: float = 600) -> str:
    """The process's output once it has ended."""
    process.wait(timeout=timeout)
    return Path(process.log_path).read_text()


def finish(process: subprocess.Popen, timeout: float = 600) -> str:
    """The output of a process that must succeed."""
    text = output(process, timeout)
    assert process.returncode == 0, text[-3000:]
    return text


def postgres_url() -> str:
    """The test server's URL (.ci/run starts one); without one the test is skipped with the reason, and fails
    when AARB_REQUIRE_POSTGRES is set (CI must run these tests)."""
    url = os.environ.get("AARB_TEST_POSTGRES")
    if url:
        return url
    if os.environ.get("AARB_REQUIRE_POSTGRES"):
        pytest.fail("AARB_REQUIRE_POSTGRES is set but AARB_TEST_POSTGRES names no server")
    pytest.skip("no PostgreSQL server: set AARB_TEST_POSTGRES=postgresql://USER@HOST:PORT/DB (.ci/run starts one)")


def ray_address() -> str:
    """The test cluster's address (.ci/run starts a head and a second node); without one the test is skipped with
    the reason, and fails when AARB_REQUIRE_RAY is set (CI must run these tests)."""
    address = os.environ.get("AARB_TEST_RAY")
    if address:
        return address
    if os.environ.get("AARB_REQUIRE_RAY"):
        pytest.fail("AARB_REQUIRE_RAY is set but AARB_TEST_RAY names no cluster")
    pytest.skip("no Ray cluster: set AARB_TEST_RAY=HOST:PORT of a cluster with two nodes (.ci/run starts one: "
                "source .ci/ray.sh && ray_start)")
