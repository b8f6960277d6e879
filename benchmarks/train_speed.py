"""Training throughput: env-steps/s of stable-baselines3 PPO (and SAC) on the batched fleet VecEnv.

    python benchmarks/train_speed.py [--steps N]

The whole training loop (rollouts + updates), without evaluation, on this machine's CPU; one row per
(algorithm, number of cars, batch size). Compare with SB3 PPO on Pendulum with 8 Python envs (~6.7 k/s).
"""

from __future__ import annotations

import argparse
import time

import torch
from stable_baselines3 import PPO, SAC

from agents.vec_env import FleetVecEnv


def rate(algo: str, num_envs: int, steps: int, **params) -> float:
    venv = FleetVecEnv("AARB/Mixed-v0", {"driver": "hands_off"}, num_envs, seed=0)
    cls = PPO if algo == "ppo" else SAC
    model = cls("MlpPolicy", venv, device="cpu", seed=0, verbose=0, policy_kwargs={"net_arch": [64, 64]}, **params)
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return model.num_timesteps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=200_000)
    args = parser.parse_args()
    print(f"torch threads: {torch.get_num_threads()}")
    print(f"{'algorithm':10} {'cars':>5} {'n_steps':>8} {'batch':>6} {'epochs':>6} {'env-steps/s':>12}")
    for num_envs, n_steps, batch, epochs in ((16, 256, 1024, 5), (64, 256, 4096, 5), (256, 64, 4096, 5), (256, 64, 16384, 3)):
        r = rate("ppo", num_envs, args.steps, n_steps=n_steps, batch_size=batch, n_epochs=epochs, gamma=0.995)
        print(f"{'ppo':10} {num_envs:5d} {n_steps:8d} {batch:6d} {epochs:6d} {r:12,.0f}")
    r = rate("sac", 16, max(5000, args.steps // 20), batch_size=512, learning_starts=1000, gamma=0.995)
    print(f"{'sac':10} {16:5d} {'-':>8} {512:6d} {'-':>6} {r:12,.0f}")


if __name__ == "__main__":
    main()
