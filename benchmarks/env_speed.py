"""Env speed, side by side in one process: medians of several repeats.

    python benchmarks/env_speed.py [--quick]

1. microseconds per step of gymnasium.make("AARB/Bump-v0") (default wrappers) per fidelity, against
   gymnasium.make("CartPole-v1"), and the ratio;
2. env-steps per second of the native vector env at N = 1024 against gymnasium.vector.SyncVectorEnv
   over the same env, on one core.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import aarb_env  # noqa: F401  (registers the IDs)


def us_per_step(env, steps: int) -> float:
    env.reset(seed=0)
    action = env.action_space.sample()
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return (time.perf_counter() - start) / steps * 1e6


def vector_steps_per_s(envs, steps: int) -> float:
    envs.reset(seed=0)
    actions = np.zeros((envs.num_envs, 1), dtype=np.float32)
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(actions)
    return envs.num_envs * steps / (time.perf_counter() - start)


def median(fn, repeats: int) -> float:
    return statistics.median(fn() for _ in range(repeats))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer steps and repeats (a smoke run)")
    parser.add_argument("--num-envs", type=int, default=1024)
    args = parser.parse_args()
    repeats, steps = (2, 300) if args.quick else (5, 3000)

    cartpole = median(lambda: us_per_step(gym.make("CartPole-v1"), steps), repeats)
    print(f"{'env':34} {'us/step':>9} {'ratio to CartPole':>18}")
    print(f"{'CartPole-v1':34} {cartpole:9.1f} {1.0:18.2f}")
    for fidelity in ("design", "full", "nonlinear"):
        n = steps if fidelity != "nonlinear" else max(100, steps // 10)
        us = median(lambda: us_per_step(gym.make("AARB/Bump-v0", fidelity=fidelity), n), repeats)
        print(f"{'AARB/Bump-v0 ' + fidelity:34} {us:9.1f} {us / cartpole:18.2f}")

    n_envs = args.num_envs
    native = gym.make_vec("AARB/Bump-v0", num_envs=n_envs, vectorization_mode="vector_entry_point")
    native_rate = median(lambda: vector_steps_per_s(native, 50 if args.quick else 500), repeats)
    lean = gym.make_vec("AARB/Bump-v0", num_envs=n_envs, vectorization_mode="vector_entry_point", info_signals=False)
    lean_rate = median(lambda: vector_steps_per_s(lean, 50 if args.quick else 500), repeats)
    sync = gym.vector.SyncVectorEnv([lambda: gym.make("AARB/Bump-v0") for _ in range(n_envs)])
    sync_rate = median(lambda: vector_steps_per_s(sync, 3 if args.quick else 10), repeats)
    print()
    print(f"{'vector env (design), N = ' + str(n_envs):34} {'env-steps/s':>12} {'ratio':>8}")
    print(f"{'native AARBVectorEnv':34} {native_rate:12,.0f} {native_rate / sync_rate:8.1f}")
    print(f"{'native, info_signals=False':34} {lean_rate:12,.0f} {lean_rate / sync_rate:8.1f}")
    print(f"{'SyncVectorEnv':34} {sync_rate:12,.0f} {1.0:8.1f}")


if __name__ == "__main__":
    main()
