"""Training throughput: env-steps per second of stable-baselines3's ``model.learn``, design model vs nonlinear plant.

    python benchmarks/train_speed.py [--quick] [--rollouts K] [--repeats R] [--no-sac] [--json PATH]

PPO with the shipped config ``ppo_mixed_in_loop`` (AARB/Mixed-v2, driver in the loop; 64 cars, n_steps 256,
batch 4096, 5 epochs), on the design model as shipped and on the nonlinear plant
(``env.kwargs.fidelity=nonlinear``, as ``aarb bench`` trains it). The VecEnv and the model are the trainer's
own (``agents.training.train.make_env`` / ``make_model``), with one torch thread and one BLAS thread as ``aarb train``
runs them; no evaluation callback. Each case warms up (one rollout: first resets, caches, torch's first
passes) untimed, then ``model.learn`` runs K rollouts, timed; the repeats are interleaved across the cases
(a drift in the machine's speed touches them alike) and the medians printed, with the ratio nonlinear / design.

Where the time goes, as fractions of the timed ``model.learn``: the env's step (the VecEnv's step_async +
step_wait, timed by a pass-through wrapper), the rest of the rollout (policy forward passes, the rollout
buffer, SB3's bookkeeping) and the update (``model.train``: PPO's epochs of gradient steps). SAC
(``sac_mixed_in_loop``: 8 cars, 16 gradient steps per 16 steps of each car) is measured the same way,
unless ``--no-sac``.

Every thread pool is capped at one thread; the load average is printed at start and end (absolute numbers
on a shared machine vary ~3x from day to day: read the ratios).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field

import bench_common  # noqa: F401  (first: one thread for every pool, before numpy and torch load)

# isort: split
import torch
from bench_common import finish, header, load_average, median, single_thread
from stable_baselines3.common.vec_env import VecEnvWrapper

from agents.config.experiment import load
from agents.config.shipped import resolve
from agents.training.train import make_env, make_model

NONLINEAR = ["env.kwargs.fidelity=nonlinear"]


class StepTimer(VecEnvWrapper):
    """Pass-through: accumulates the seconds spent in the wrapped VecEnv's step_async and step_wait."""

    def __init__(self, venv):
        super().__init__(venv)
        self.seconds = 0.0

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions) -> None:
        start = time.perf_counter()
        self.venv.step_async(actions)
        self.seconds += time.perf_counter() - start

    def step_wait(self):
        start = time.perf_counter()
        result = self.venv.step_wait()
        self.seconds += time.perf_counter() - start
        return result


@dataclass
class Case:
    algorithm: str
    plant: str
    config_name: str
    overrides: list
    warmup_steps: int = 0
    steps: int = 0
    config: object = None
    model: object = None
    timer: StepTimer = None
    phases: dict = field(default_factory=dict)
    samples: list = field(default_factory=list)

    def build(self) -> None:
        config = load(resolve(self.config_name), self.overrides)
        self.config = config
        self.timer = StepTimer(make_env(config))
        self.model = make_model(config, self.timer)
        for name in ("collect_rollouts", "train"):  # the two phases of SB3's learn loop
            setattr(self.model, name, self._timed(name, getattr(self.model, name)))

    def _timed(self, name, method):
        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                self.phases[name] = self.phases.get(name, 0.0) + time.perf_counter() - start
        return timed

    def rollout_steps(self) -> int:
        params = self.config.algo.params
        per_car = params.get("n_steps", 2048) if self.algorithm == "ppo" else params.get("train_freq", 1)
        return self.config.num_envs * per_car

    def warm_up(self) -> None:
        self.model.learn(total_timesteps=self.warmup_steps)

    def measure(self) -> None:
        self.timer.seconds = 0.0
        self.phases.clear()
        before = self.model.num_timesteps
        start = time.perf_counter()
        self.model.learn(total_timesteps=self.steps, reset_num_timesteps=False)
        wall = time.perf_counter() - start
        env = self.timer.seconds
        rollout = self.phases.get("collect_rollouts", 0.0)
        update = self.phases.get("train", 0.0)
        self.samples.append({"env_steps": self.model.num_timesteps - before, "wall_s": wall,
                             "env_steps_per_s": (self.model.num_timesteps - before) / wall,
                             "env_fraction": env / wall, "rollout_rest_fraction": (rollout - env) / wall,
                             "update_fraction": update / wall, "other_fraction": (wall - rollout - update) / wall})

    def summary(self) -> dict:
        keys = ("env_steps_per_s", "env_fraction", "rollout_rest_fraction", "update_fraction", "other_fraction")
        return {key: median(sample[key] for sample in self.samples) for key in keys}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="a smoke run: one rollout per repeat, 2 repeats")
    parser.add_argument("--rollouts", type=int, help="PPO rollouts (64 x 256 env-steps each) per repeat (default 4)")
    parser.add_argument("--repeats", type=int, help="repeats per case (default 3, quick 2)")
    parser.add_argument("--no-sac", action="store_true", help="PPO only")
    parser.add_argument("--json", metavar="PATH", help="also write the numbers to PATH (atomically)")
    args = parser.parse_args()
    repeats = args.repeats or (2 if args.quick else 3)
    rollouts = args.rollouts or (1 if args.quick else 4)
    if repeats < 1 or rollouts < 1:
        parser.error("--repeats and --rollouts must be >= 1")
    load_start = load_average()
    started = time.perf_counter()
    torch.set_num_threads(1)  # as agents.training.train.train
    with single_thread():  # as agents.training.train.train (threadpool_limits(1) around model.learn)
        cases = [Case("ppo", "design", "ppo_mixed_in_loop", []),
                 Case("ppo", "nonlinear", "ppo_mixed_in_loop", NONLINEAR)]
        if not args.no_sac:
            cases += [Case("sac", "design", "sac_mixed_in_loop", []),
                      Case("sac", "nonlinear", "sac_mixed_in_loop", NONLINEAR)]
        for case in cases:
            case.build()
            rollout = case.rollout_steps()
            if case.algorithm == "ppo":
                case.warmup_steps, case.steps = rollout, rollouts * rollout
            else:  # SAC: ~1 k env-steps/s, gradient-bound
                case.warmup_steps, case.steps = 8 * rollout, (8 if args.quick else 32) * rollout
        result = {"benchmark": "train_speed", "args": vars(args), "repeats": repeats,
                  "machine": header("train_speed", load_start)}
        print(f"torch threads: {torch.get_num_threads()}")
        for case in cases:
            case.warm_up()
        for _ in range(repeats):
            for case in cases:
                case.measure()
        print()
        print(f"model.learn, timed after an untimed warm-up; medians of {repeats}, interleaved; fractions of the "
              f"timed learn's wall time")
        print(f"{'algorithm, config':34} {'plant':10} {'env-steps':>9} {'env-steps/s':>12} {'x design':>9} "
              f"{'env step':>9} {'policy+buffer':>14} {'update':>7} {'other':>6}")
        rows = []
        for case in cases:
            summary = case.summary()
            design = next(c for c in cases if c.algorithm == case.algorithm and c.plant == "design").summary()
            ratio = summary["env_steps_per_s"] / design["env_steps_per_s"]
            label = f"{case.algorithm.upper()}, {case.config_name}"
            print(f"{label:34} {case.plant:10} {case.samples[0]['env_steps']:9d} {summary['env_steps_per_s']:12,.0f} "
                  f"{ratio:9.2f} {summary['env_fraction']:9.0%} {summary['rollout_rest_fraction']:14.0%} "
                  f"{summary['update_fraction']:7.0%} {summary['other_fraction']:6.0%}")
            rows.append({"algorithm": case.algorithm, "config": case.config_name, "overrides": case.overrides,
                         "plant": case.plant, "num_envs": case.config.num_envs, "warmup_steps": case.warmup_steps,
                         "ratio_to_design": ratio, **summary, "samples": case.samples})
        result["cases"] = rows
    finish(result, started, args.json)


if __name__ == "__main__":
    main()
