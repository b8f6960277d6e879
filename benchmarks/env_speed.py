"""Env speed, side by side in one process on one core: medians of repeats, ratios to anchors of the same run.

    python benchmarks/env_speed.py [--quick] [--only scalar|vector|randomised] [--repeats R] [--sizes 64,1024] \
[--json PATH]

Absolute times on a shared machine vary (~3x from day to day): read the ratios, which divide by an anchor
measured in the same run, its repeats interleaved with the measured env's.

1. Scalar envs (``gymnasium.make``, default wrappers): microseconds per step and the ratio to CartPole-v1, for
   CartPole-v1, Pendulum-v1 and AARB/Bump-v2 per fidelity (design, full, nonlinear), with the default info and
   with ``info_signals=False`` (the trainers' fast path). A fixed action (0: CartPole's push left, no torque,
   no bar torque); an ended episode is reset inside the timed loop, so its reset is part of the cost. The AARB
   repeats cover whole episodes.
2. Vector envs: env-steps per second and the ratio to Gymnasium's own ``CartPoleVectorEnv`` at the same N
   (``gymnasium.make_vec("CartPole-v1", num_envs=N, vectorization_mode="vector_entry_point")``), for the
   native AARB vector env (``info_signals=False``) per fidelity at N = 64, 256, 1024, 4096, the native design
   env with its info at N = 1024, and Gymnasium's ``SyncVectorEnv`` over AARBEnv (design, N = 16, with the
   native env at the same N). Each repeat resets the env (timed: microseconds per car) and then steps it a
   fixed number of times inside the episode; "per episode" is the rate over a whole episode with its reset,
   env-steps / (episode steps x step time + reset time). CartPole's episodes end every ~10 steps with a fixed
   action, so its autoresets are inside its stepping rate.

3. Randomised vector envs (``--only randomised``): ``AARB/Mixed-v2`` at N = 1024 with every vehicle and
   driver key randomised against the same env unrandomised, per fidelity and driver, in continuous runs
   with their autoresets: env-steps per second and their ratio.

Every thread pool is capped at one thread (BLAS, OpenMP, numba; set before numpy loads), so the numbers are
single-core. The machine's load average is printed at start and end: a busy machine shows there.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import bench_common  # noqa: F401  (first: one thread for every pool, before numpy and torch load)

# isort: split
import gymnasium as gym
import machine_limit
import numpy as np
from bench_common import finish, header, load_average, median, single_thread

ENV_ID = "AARB/Bump-v2"
FIDELITIES = ("design", "full", "nonlinear")
SIZES = (64, 256, 1024, 4096)
SYNC_SIZE = 16
INFO_SIZE = 1024


@dataclass
class Case:
    label: str
    make: Callable
    action: Callable  # env -> the fixed action
    steps: int
    anchor: bool = False
    env: object = None
    fixed_action: object = None
    samples: list = field(default_factory=list)
    resets: list = field(default_factory=list)
    crossed: bool = False


# ----------------------------------------------------------------------------------------------- helpers

def episode_steps(fidelity: str) -> int:
    """Steps of one AARB/Bump-v2 episode: the scenario's duration over the control step (public API)."""
    env = gym.make(ENV_ID, fidelity=fidelity, info_signals=False)
    _, info = env.reset(seed=0)
    steps = int(round(info["duration_s"] / env.unwrapped.dt))
    env.close()
    return steps


def startup() -> dict:
    """The first-use costs in this fresh process: import, and the first make + reset + step per fidelity."""
    start = time.perf_counter()
    import aarb_env  # noqa: F401  (registers the env IDs)
    result = {"import_aarb_env_s": time.perf_counter() - start, "first_make_reset_step_s": {},
              "first_make_vec_reset_step_s": {}}
    for fidelity in FIDELITIES:
        start = time.perf_counter()
        env = gym.make(ENV_ID, fidelity=fidelity)
        env.reset(seed=0)
        env.step(np.zeros(1, dtype=np.float32))
        result["first_make_reset_step_s"][fidelity] = time.perf_counter() - start
        env.close()
    for fidelity in FIDELITIES:
        start = time.perf_counter()
        envs = gym.make_vec(ENV_ID, num_envs=64, vectorization_mode="vector_entry_point", fidelity=fidelity,
                            info_signals=False)
        envs.reset(seed=0)
        envs.step(np.zeros((64, 1), dtype=np.float32))
        result["first_make_vec_reset_step_s"][fidelity] = time.perf_counter() - start
        envs.close()
    first = ", ".join(f"{f} {s:.2f} s" for f, s in result["first_make_reset_step_s"].items())
    first_vec = ", ".join(f"{f} {s:.2f} s" for f, s in result["first_make_vec_reset_step_s"].items())
    result["text"] = (f"startup: import aarb_env {result['import_aarb_env_s']:.2f} s; "
                      f"first gym.make + reset + step: {first}; "
                      f"then make_vec (N = 64) + reset + step: {first_vec}")
    return result


# ----------------------------------------------------------------------------------------------- scalar

def scalar_window(case: Case, seed: int) -> float:
    """Microseconds per step over ``case.steps`` steps from a fresh episode; ended episodes reset in the loop."""
    env, action = case.env, case.fixed_action
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(case.steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return (time.perf_counter() - start) / case.steps * 1e6


def run_scalar(repeats: int, quick: bool) -> list[dict]:
    steps = 300 if quick else 3000
    episodes = {"design": 1 if quick else 5, "full": 1 if quick else 5, "nonlinear": 0.25 if quick else 1}
    zero = lambda env: np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    cases = [Case("CartPole-v1", lambda: gym.make("CartPole-v1"), lambda env: 0, steps, anchor=True),
             Case("Pendulum-v1", lambda: gym.make("Pendulum-v1"), zero, steps)]
    for fidelity in FIDELITIES:
        length = max(1, int(episodes[fidelity] * episode_steps(fidelity)))
        for info_signals in (True, False):
            label = f"{ENV_ID} {fidelity}" + ("" if info_signals else ", info_signals=False")
            make = (lambda f=fidelity, i=info_signals: gym.make(ENV_ID, fidelity=f, info_signals=i))
            cases.append(Case(label, make, zero, length))
    for case in cases:  # warm-up: first calls, caches
        case.env = case.make()
        case.fixed_action = case.action(case.env)
        case.env.reset(seed=0)
        for _ in range(20):
            _, _, terminated, truncated, _ = case.env.step(case.fixed_action)
            if terminated or truncated:
                case.env.reset()
    for repeat in range(repeats):  # interleaved: a drift in the machine's speed touches every case alike
        for case in cases:
            case.samples.append(scalar_window(case, seed=1 + repeat))
    anchor = median(cases[0].samples)
    print()
    print(f"scalar envs (gymnasium.make), a fixed action, reset on episode end; medians of {repeats}; "
          f"x CartPole = time per step / CartPole-v1's (lower is faster)")
    print(f"{'env':44} {'us/step':>9} {'x CartPole':>11} {'steps/repeat':>13}")
    rows = []
    for case in cases:
        us = median(case.samples)
        print(f"{case.label:44} {us:9.1f} {us / anchor:11.2f} {case.steps:13d}")
        rows.append({"env": case.label, "us_per_step": us, "ratio_to_cartpole": us / anchor, "steps": case.steps,
                     "samples_us_per_step": case.samples})
        case.env.close()
    return rows


# ----------------------------------------------------------------------------------------------- vector

def vector_window(case: Case, seed: int) -> None:
    """Reset (timed), then ``case.steps`` steps inside the episode (timed)."""
    envs, actions = case.env, case.fixed_action
    start = time.perf_counter()
    envs.reset(seed=seed)
    reset_s = time.perf_counter() - start
    flags = []
    start = time.perf_counter()
    for _ in range(case.steps):
        _, _, terminated, truncated, _ = envs.step(actions)
        flags.append(terminated)
        flags.append(truncated)
    step_s = time.perf_counter() - start
    case.samples.append(step_s)
    case.resets.append(reset_s)
    if not case.anchor and np.any(flags):
        case.crossed = True


def vector_steps(kind: str, n: int, length: int, quick: bool) -> int:
    """Steps per repeat: enough work to time well, fewer on the slow plant, always inside one episode."""
    if kind == "cartpole":
        steps = min(5000, max(200, 300_000 // n))
    elif kind == "nonlinear":
        steps = min(100, max(10, 40_000 // n))
    elif kind == "sync":
        steps = 200
    else:
        steps = min(400, max(50, 400_000 // n))
    if quick:
        steps = max(5, steps // 5)
    return min(steps, length - 1)


def vector_cases(n: int, lengths: dict, quick: bool, sync: bool) -> list[Case]:
    zeros = lambda envs: np.zeros(envs.action_space.shape, dtype=envs.action_space.dtype)
    cases = [Case("CartPoleVectorEnv",
                  lambda: gym.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point"),
                  zeros, vector_steps("cartpole", n, 10**9, quick), anchor=True)]
    fidelities = ("design",) if sync else FIDELITIES
    for fidelity in fidelities:
        cases.append(Case(f"AARB native {fidelity}",
                          lambda f=fidelity: gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                                                          fidelity=f, info_signals=False),
                          zeros, vector_steps(fidelity, n, lengths[fidelity], quick)))
    if n == INFO_SIZE and not sync:
        cases.append(Case("AARB native design, info_signals=True",
                          lambda: gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                                               fidelity="design", info_signals=True),
                          zeros, vector_steps("design", n, lengths["design"], quick)))
    if sync:
        cases.append(Case("SyncVectorEnv(AARBEnv) design",
                          lambda: gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync", fidelity="design",
                                               info_signals=False),
                          zeros, vector_steps("sync", n, lengths["design"], quick)))
    return cases


def run_vector_group(n: int, cases: list[Case], repeats: int, length: int) -> list[dict]:
    for case in cases:  # warm-up: first calls, caches, the first reset's allocations
        case.env = case.make()
        case.fixed_action = case.action(case.env)
        case.env.reset(seed=0)
        for _ in range(3):
            case.env.step(case.fixed_action)
    for repeat in range(repeats):  # interleaved with the anchor
        for case in cases:
            vector_window(case, seed=1000 * (1 + repeat))
    rows = []
    anchor = cases[0]
    anchor_rate = median(n * anchor.steps / s for s in anchor.samples)
    for case in cases:
        rates = [n * case.steps / s for s in case.samples]
        if case.anchor:  # its episodes end every ~10 steps: the autoresets are inside the stepping rate
            episode_rates = rates
        else:
            episode_rates = [n * length / (length * s / case.steps + r) for s, r in zip(case.samples, case.resets)]
        rate, episode_rate = median(rates), median(episode_rates)
        reset_us = median(case.resets) / n * 1e6
        note = "  (an episode ended inside a repeat)" if case.crossed else ""
        print(f"{n:6d}  {case.label:38} {rate:12,.0f} {rate / anchor_rate:10.3f} {reset_us:12.1f} "
              f"{episode_rate:12,.0f} {episode_rate / anchor_rate:10.3f} {case.steps:6d}{note}")
        rows.append({"num_envs": n, "env": case.label, "env_steps_per_s": rate,
                     "ratio_to_cartpole_vector": rate / anchor_rate, "reset_us_per_car": reset_us,
                     "episode_env_steps_per_s": episode_rate,
                     "episode_ratio_to_cartpole_vector": episode_rate / anchor_rate, "steps": case.steps,
                     "samples_env_steps_per_s": rates, "samples_reset_s": case.resets,
                     "episode_ended_inside_a_repeat": case.crossed})
        case.env.close()
        case.env = None
    return rows


def run_vector(repeats: int, quick: bool, sizes: list[int]) -> list[dict]:
    lengths = {fidelity: episode_steps(fidelity) for fidelity in FIDELITIES}
    length = lengths["design"]
    print()
    print(f"vector envs, medians of {repeats}: steps/s = env-steps per second inside an episode; reset = us per "
          f"car of reset(); per episode = env-steps per second over {length} steps and the reset")
    print("x CartPole = env-steps/s / CartPoleVectorEnv's at the same N, measured interleaved (higher is faster)")
    print(f"{'N':>6}  {'env':38} {'steps/s':>12} {'x CartPole':>10} {'reset us/car':>12} {'per episode':>12} "
          f"{'x CartPole':>10} {'steps':>6}")
    rows = []
    for n in sizes:
        rows += run_vector_group(n, vector_cases(n, lengths, quick, sync=False), repeats, length)
    rows += run_vector_group(SYNC_SIZE, vector_cases(SYNC_SIZE, lengths, quick, sync=True), repeats, length)
    return rows


# ----------------------------------------------------------------------------------------------- randomised

RANDOMISED = {"mass_scale": [0.8, 1.2], "inertia_scale": [0.8, 1.2], "cog_height_scale": [0.9, 1.1],
              "speed_kmh": [60, 140], "bump_steer_scale": [0.7, 1.3], "bump_camber_scale": [0.7, 1.3],
              "cornering_stiffness_scale": [0.8, 1.2], "steering_friction_nm": [1.0, 3.0],
              "max_roll_torque_nm": [1600, 2400], "actuator_bandwidth_hz": [5, 20], "driver_delay_s": [0.1, 0.5]}
"""Every randomisable key at once: each car's vehicle and driver are new in every episode."""
RANDOMISED_SIZE = 1024


def run_randomised(repeats: int, quick: bool, n: int) -> list[dict]:
    """Training throughput with domain randomisation: ``AARB/Mixed-v2`` (info_signals=False), the native
    vector env of N cars with every key randomised against the same env unrandomised, per fidelity and
    driver. Each runs continuously from one reset (autoresets inside: a randomised car's new episode builds
    its vehicle's model and prices its passive normaliser), after a warm-up long enough for the episodes'
    ends to spread; the repeats are windows of the same run, interleaved between the two."""
    steps = {"design": 60 if quick else 300, "full": 60 if quick else 300, "nonlinear": 10 if quick else 40}
    warm = {"design": 300 if quick else 1500, "full": 300 if quick else 1500, "nonlinear": 20 if quick else 100}
    print()
    print(f"randomised vector envs, AARB/Mixed-v2, N = {n}, medians of {repeats} windows of a continuous run "
          "(autoresets inside); ratio = randomised / unrandomised env-steps per second (higher is better)")
    print(f"{'fidelity':10} {'driver':10} {'unrandomised':>13} {'randomised':>12} {'ratio':>7} {'resets/step':>12}")
    rows = []
    for fidelity in FIDELITIES:
        for driver in ("in_loop", "hands_off"):
            envs, samples, resets = {}, {"nominal": [], "randomised": []}, {"nominal": 0, "randomised": 0}
            for label, randomize in (("nominal", {}), ("randomised", RANDOMISED)):
                env = gym.make_vec("AARB/Mixed-v2", num_envs=n, vectorization_mode="vector_entry_point",
                                   fidelity=fidelity, driver=driver, info_signals=False, randomize=randomize)
                env.reset(seed=0)
                action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
                for _ in range(warm[fidelity]):
                    env.step(action)
                envs[label] = (env, action)
            for _ in range(repeats):
                for label, (env, action) in envs.items():
                    start = time.perf_counter()
                    for _ in range(steps[fidelity]):
                        _, _, terminated, truncated, _ = env.step(action)
                        resets[label] += int(np.sum(terminated | truncated))
                    samples[label].append(n * steps[fidelity] / (time.perf_counter() - start))
            nominal, randomised = median(samples["nominal"]), median(samples["randomised"])
            per_step = resets["randomised"] / (repeats * steps[fidelity])
            print(f"{fidelity:10} {driver:10} {nominal:13,.0f} {randomised:12,.0f} {randomised / nominal:7.3f} "
                  f"{per_step:12.2f}")
            rows.append({"num_envs": n, "fidelity": fidelity, "driver": driver, "env_steps_per_s": nominal,
                         "randomised_env_steps_per_s": randomised, "ratio": randomised / nominal,
                         "samples": samples, "resets_per_step": per_step})
            for env, _ in envs.values():
                env.close()
    return rows


# ----------------------------------------------------------------------------------------------- main

TARGETS = (
    ("scalar design / CartPole-v1 (default info)", "<= 1.5"),
    ("scalar design / CartPole-v1, info_signals=False", ""),
    ("info cost: scalar design, info on / off", "<= 1.2"),
    ("scalar nonlinear / CartPole-v1", "<= 2.5"),
    ("vector N = 1024 design / CartPoleVectorEnv", ">= 0.6"),
    ("vector N = 1024 nonlinear / CartPoleVectorEnv", ">= 0.1"),
    ("randomised / unrandomised, hands off (lowest)", ">= 0.9"),
)
"""The summary's measures (``summary``) and the targets they are held to."""


def summary(result: dict) -> dict:
    """The headline ratios of a run (None where its part was not run)."""
    scalar = {row["env"]: row["ratio_to_cartpole"] for row in result.get("scalar", [])}
    vector = {(row["num_envs"], row["env"]): row["ratio_to_cartpole_vector"] for row in result.get("vector", [])}
    hands_off = [row["ratio"] for row in result.get("randomised", []) if row["driver"] == "hands_off"]
    design, design_off = scalar.get(f"{ENV_ID} design"), scalar.get(f"{ENV_ID} design, info_signals=False")
    values = (design, design_off, design / design_off if design and design_off else None,
              scalar.get(f"{ENV_ID} nonlinear"), vector.get((INFO_SIZE, "AARB native design")),
              vector.get((INFO_SIZE, "AARB native nonlinear")), min(hands_off) if hands_off else None)
    return {label: value for (label, _), value in zip(TARGETS, values)}


def limit_fractions(result: dict, limits, works: dict) -> dict:
    """The fraction of the machine's limit (``machine_limit``) each fidelity's native vector env reaches at
    N = 1024: limit time per car-step / measured time per car-step."""
    fractions = {}
    for row in result.get("vector", []):
        fidelity = row["env"].removeprefix("AARB native ")
        if row["num_envs"] == INFO_SIZE and fidelity in works:
            fractions[fidelity] = works[fidelity].limit_ns(limits) / (1e9 / row["env_steps_per_s"])
    return fractions


def print_side_by_side(baseline: dict | None, now: dict, baseline_label: str) -> None:
    """The summary table: each measure's ratio in the baseline's run and this one, with its target."""
    print()
    print(f"summary (ratios of this sitting{'; baseline: ' + baseline_label if baseline else ''})")
    print(f"{'measure':48} {'baseline':>9} {'now':>9} {'target':>8}")
    rows = [(label, baseline["summary"].get(label) if baseline else None, now["summary"].get(label), target)
            for label, target in TARGETS]
    for fidelity, fraction in now.get("limit_fraction", {}).items():
        old = baseline.get("limit_fraction", {}).get(fidelity) if baseline else None
        rows.append((f"vector N = 1024 {fidelity}: fraction of the limit", old, fraction, ""))
    cell = lambda v: f"{v:9.3f}" if v is not None else f"{'-':>9}"
    for label, old, value, target in rows:
        print(f"{label:48} {cell(old)} {cell(value)} {target:>8}")


def run_baseline(path: str, argv: list[str]) -> dict:
    """This benchmark, run with the package of another checkout first on the path (its output shown as it
    goes); its numbers (the limit fractions use this run's counts of a car-step's work and machine limits)."""
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "baseline.json")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.abspath(path), os.environ.get("PYTHONPATH", "")]))
        print(f"--- baseline: {path} ---", flush=True)
        subprocess.run([sys.executable, __file__, *argv, "--json", out, "--no-limit"], env=env, check=True)
        print("--- end of baseline; now: this checkout ---", flush=True)
        with open(out) as handle:
            return json.load(handle)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="a smoke run: fewer steps and repeats, N = 64 and 1024")
    parser.add_argument("--only", choices=("scalar", "vector", "randomised"), help="run one part")
    parser.add_argument("--repeats", type=int, help="repeats per measurement (default 5, quick 2)")
    parser.add_argument("--sizes", help="comma-separated N of the vector envs (default 64,256,1024,4096)")
    parser.add_argument("--json", metavar="PATH", help="also write the numbers to PATH (atomically)")
    parser.add_argument("--baseline", metavar="CHECKOUT",
                        help="first run this benchmark on the package of another checkout (e.g. a git worktree of "
                             "the previous release) and print both runs' figures side by side")
    parser.add_argument("--no-limit", action="store_true", help=argparse.SUPPRESS)  # a baseline's run
    args = parser.parse_args()
    repeats = args.repeats or (2 if args.quick else 5)
    if repeats < 1:
        parser.error("--repeats must be >= 1")
    sizes = [int(s) for s in args.sizes.split(",")] if args.sizes else ([64, 1024] if args.quick else list(SIZES))
    started = time.perf_counter()
    baseline = None
    if args.baseline:
        if not os.path.isdir(os.path.join(args.baseline, "aarb_env")):
            parser.error(f"--baseline {args.baseline!r} is not a checkout of this project (no aarb_env folder)")
        argv = [a for a in sys.argv[1:] if a not in ("--baseline", args.baseline) and not a.startswith("--baseline=")]
        if args.json:
            argv = [a for a in argv if a not in ("--json", args.json) and not a.startswith("--json=")]
        baseline = run_baseline(args.baseline, argv)
    with single_thread():
        result = {"benchmark": "env_speed", "args": vars(args), "repeats": repeats}
        load = load_average()  # before anything runs
        result["startup"] = startup()
        result["machine"] = header("env_speed", load)
        print(result["startup"].pop("text"))
        if args.only in (None, "scalar"):
            result["scalar"] = run_scalar(repeats, args.quick)
        if args.only in (None, "vector"):
            result["vector"] = run_vector(repeats, args.quick, sizes)
        if args.only in (None, "randomised"):
            result["randomised"] = run_randomised(repeats, args.quick, RANDOMISED_SIZE)
        result["summary"] = summary(result)
        if not args.no_limit:
            limits = machine_limit.measure()
            print()
            print(limits.text())
            works = {f: machine_limit.work_per_car_step(f) for f in FIDELITIES}
            result["limits"] = vars(limits)
            result["work_per_car_step"] = {f: vars(w) for f, w in works.items()}
            result["limit_fraction"] = limit_fractions(result, limits, works)
            if baseline is not None:
                old_works = dict(works, nonlinear=machine_limit.work_per_car_step("nonlinear", "rk4"))
                baseline["limit_fraction"] = limit_fractions(baseline, limits, old_works)
            for fidelity, work in works.items():
                print(f"  {fidelity:10} {work.flops:8.0f} flop, {work.calls:4.0f} transcendental calls, "
                      f"{work.bytes:5.0f} bytes per car-step: limit {work.limit_ns(limits):7.1f} ns")
            print_side_by_side(baseline, result, args.baseline)
            result["baseline"] = baseline
    finish(result, started, args.json)


if __name__ == "__main__":
    main()
