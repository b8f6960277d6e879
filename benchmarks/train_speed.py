"""Training throughput: env-steps/s of stable-baselines3 PPO and SAC on the batched fleet VecEnv.

    python benchmarks/train_speed.py [--steps N] [--repeats R]

The whole training loop (rollouts + updates, without the evaluation callback) of the shipped configs
``configs/ppo_mixed_in_loop.yaml`` and ``configs/sac_mixed_in_loop.yaml`` (with a few car / batch
variations for PPO), one torch thread as ``aarb train`` uses; each with the BLAS thread pools at their
default and limited to one thread as ``aarb train`` does (small matrices: a second thread only contends).
Medians over the repeats, side by side in one run. Compare with SB3 PPO on Pendulum with 8 Python envs
(~6.7 k env-steps/s on this machine).
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch
from threadpoolctl import threadpool_limits

from agents.config import load
from agents.train import make_env, make_model


def rate(config_file: str, overrides: list[str], steps: int, blas_threads: int | None) -> float:
    config = load(config_file, overrides)
    model = make_model(config, make_env(config))
    with threadpool_limits(limits=blas_threads):
        model.learn(total_timesteps=min(steps, 20_000))  # warm-up: the first episodes' reference costs
        start = time.perf_counter()
        before = model.num_timesteps
        model.learn(total_timesteps=steps, reset_num_timesteps=False)
        return (model.num_timesteps - before) / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(1)
    cases = [("configs/ppo_mixed_in_loop.yaml", "ppo, 64 cars, n_steps 256, batch 4096 (shipped)", [], args.steps),
             ("configs/ppo_mixed_in_loop.yaml", "ppo, 16 cars, n_steps 256, batch 1024",
              ["num_envs=16", "algo.batch_size=1024"], args.steps),
             ("configs/ppo_mixed_in_loop.yaml", "ppo, 256 cars, n_steps 64, batch 4096",
              ["num_envs=256", "algo.n_steps=64"], args.steps),
             ("configs/sac_mixed_in_loop.yaml", "sac (shipped)", ["algo.learning_starts=1000"], max(5000, args.steps // 20))]
    print(f"{'configuration':52} {'BLAS default':>13} {'BLAS 1 thread':>14} {'ratio':>6}")
    for config_file, label, overrides, steps in cases:
        results = {}
        for threads in (None, 1):
            results[threads] = statistics.median(rate(config_file, overrides, steps, threads) for _ in range(args.repeats))
        print(f"{label:52} {results[None]:13,.0f} {results[1]:14,.0f} {results[1] / results[None]:6.2f}")


if __name__ == "__main__":
    main()
