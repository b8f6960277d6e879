"""Soak: long batched runs of every fidelity x driver mode on randomised fleets at the ends of every randomisation
range, under hostile actions, checked at every step.

    python benchmarks/soak.py [--quick] [--steps S] [--num-envs N] [--fidelities F,..] [--drivers D,..] \
[--integrator rk4] [--json PATH]

Per fidelity (design, full, nonlinear) x driver mode (``aarb_env.physics.driver.DRIVER_MODES``), ``AARB/Mixed-v2``
(each episode one of the scenario kinds with random parameters, rewards normalised by the passive car's cost) in
the native vector env, ``info_signals=False``:

- a **corner fleet** of N cars (default 1024): every key of ``aarb_env.episode.randomization.KEYS`` randomised over
  its whole physical range, and each car's episode drawn at a random corner of that hypercube (every key at its
  lowest or highest value, each with probability 1/2, independently per key, car and episode);
- the **nominal fleet**: N/16 cars of the unrandomised preset.

Both fleets drive each action kind in turn, the same number of steps:

- ``random``: uniform in the action box [-1, 1];
- ``bang_bang``: +-1, each car switching sign at random intervals (geometric, mean 0.25 s);
- ``chattering``: +-1, the sign flipping every step;
- ``beyond_box``: uniform in [-10, 10]; the env clips actions to [-1, 1] (a NaN or infinite action raises
  ``ValueError`` and steps nothing: checked once per fidelity x driver).

Checked at every step, for every car: the observation and the reward are finite; a car whose state diverged
(non-finite or beyond ``DIVERGENCE_BOUND``: the simulator's ``diverged`` flag) is terminated in that very step;
a car whose episode goes on has a finite state within that bound and no observation at its clip bound
(``OBSERVATION_BOUND``, which only a diverged state reaches). A failure prints the car, its fleet, the step, the
scenario and the car's vehicle, and the run exits with status 1. Counted: env steps (those of the autoreset steps
among them), episodes, terminations, divergences, truncations.

Resident memory (VmRSS) is sampled after the warm-up and after each action kind; it must grow by less than 5 %
from the warm-up's end to the cell's end. The warm-up drives the corner fleet on uniform draws of the same ranges
(and the nominal fleet), every action kind in turn, until as many new car models have been built as the model cache
keeps (``aarb_env.physics.car_model.MODELS_KEPT``): the bounded caches are then full or nearly, and what grows later
is not a cache filling. (With bang-bang actions alone in the warm-up, design hands off grew by 7.6 % over the first
two action kinds and then stayed flat to 0.0004 %: the hands-off lanes and the episodes of the other kinds filling.)
The fill of the car-model and hands-off lane caches is printed at both ends. ``--quick`` (2e4 steps per cell on
64 + 4 cars, a short warm-up; under a minute) is a smoke run: its memory figures are printed, not judged.

``--integrator rk4`` drives the nonlinear fidelity by RK4 at 1 ms, which diverges once a hands-off steering wheel
spins fast with a low rack friction (``docs/physics/limitations.md``): the divergences the default integrator does
not make, to see them caught. Every thread pool is capped at one thread (``bench_common``).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field

import bench_common  # noqa: F401  (first: one thread for every pool, before numpy loads)

# isort: split
import gymnasium as gym
import numpy as np
from bench_common import finish, header, single_thread, write_json

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.episode.config import OBSERVATION_BOUND
from aarb_env.episode.randomization import KEYS, Distribution
from aarb_env.physics.car_model import MODELS_KEPT, car_model
from aarb_env.physics.driver import DRIVER_MODES
from aarb_env.physics.simulator import DIVERGENCE_BOUND
from aarb_env.physics.steppers import INTEGRATORS

ENV_ID = "AARB/Mixed-v2"
FIDELITIES = ("design", "full", "nonlinear")
ACTIONS = ("random", "bang_bang", "chattering", "beyond_box")
FULL_STEPS = 10_000_000
"""Env steps per fidelity x driver mode after the warm-up (both fleets, every action kind)."""
QUICK_STEPS = 20_000
"""Env steps per fidelity x driver mode when quick (1.2e5 in all)."""
QUICK_NUM_ENVS = 64
"""The corner fleet's cars when quick."""
QUICK_WARM_UP = 20
"""Warm-up steps when quick."""
NOMINAL_SHARE = 16
"""The nominal fleet has N / NOMINAL_SHARE cars."""
BANG_BANG_MEAN_S = 0.25
"""Mean interval between a bang-bang car's switches [s]."""
BEYOND = 10.0
"""The beyond-the-box actions' bound (the box is [-1, 1])."""
WARM_UP_TURN = 200
"""Control steps each action kind drives the fleets in the warm-up, in turn (at least one turn each)."""
MEMORY_GROWTH_LIMIT = 0.05
"""Largest allowed RSS growth from the warm-up's end to the cell's end [-]."""
FAILURES_SHOWN = 10
"""Failures printed per cell (all are counted)."""
RANGES = {key: [low, high] for key, (low, high, _) in KEYS.items()}
"""Every randomisable key over its whole physical range."""


class Corner(Distribution):
    """A two-point distribution: the lowest or the highest value of the range, each with probability 1/2."""

    def draw(self, rng: np.random.Generator) -> float:
        low, high = self.support
        return float(low if rng.random() < 0.5 else high)


def cache_sizes() -> dict:
    """The bounded caches' fill: car models (``car_model``, at most MODELS_KEPT) and hands-off lanes (the
    simulator's, at most UNIT_LANES_KEPT, with their arrays' size [MB]): RSS grows as they fill, by design."""
    from aarb_env.physics.simulator import unit_lanes_kept

    lanes, size = unit_lanes_kept()
    return {"models": car_model.cache_info().currsize, "lanes": lanes, "lanes_mb": round(size / 2**20, 1)}


def rss_mb() -> float:
    """This process's resident set size [MB] (VmRSS of /proc/self/status)."""
    with open("/proc/self/status") as handle:
        for line in handle:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


class Actions:
    """Each step's actions (N, 1) of one kind for a fleet of N cars."""

    def __init__(self, kind: str, num_cars: int, dt_s: float, rng: np.random.Generator):
        self.kind, self.n, self.rng = kind, num_cars, rng
        self.switch_probability = dt_s / BANG_BANG_MEAN_S
        self.sign = rng.choice((-1.0, 1.0), size=(num_cars, 1))

    def __call__(self) -> np.ndarray:
        if self.kind == "random":
            return self.rng.uniform(-1.0, 1.0, (self.n, 1)).astype(np.float32)
        if self.kind == "beyond_box":
            return self.rng.uniform(-BEYOND, BEYOND, (self.n, 1)).astype(np.float32)
        if self.kind == "bang_bang":
            flip = self.rng.random((self.n, 1)) < self.switch_probability
            self.sign = np.where(flip, -self.sign, self.sign)
        else:  # chattering
            self.sign = -self.sign
        return self.sign.astype(np.float32)


@dataclass
class Counts:
    """What a fleet did over some steps."""

    steps: int = 0
    autoreset_steps: int = 0
    episodes: int = 0
    terminations: int = 0
    divergences: int = 0
    truncations: int = 0
    failures: int = 0
    seconds: float = 0.0

    def add(self, other: Counts) -> None:
        for name in vars(self):
            setattr(self, name, getattr(self, name) + getattr(other, name))


@dataclass
class Fleet:
    """One vector env of the soak and its bookkeeping."""

    label: str
    env: object
    seed: int
    done: np.ndarray = None
    failures: list = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.env.num_envs

    def reset(self) -> None:
        self.env.reset(seed=self.seed)
        self.done = np.zeros(self.n, dtype=bool)

    def describe(self, car: int) -> str:
        """The car's episode: scenario and vehicle (its randomised fields)."""
        fleet = self.env.unwrapped.fleet
        params, scenario = fleet.vehicle(car), fleet.scenarios[car]
        delay = fleet.sim.model(car).driver.reaction_delay_s
        return (f"scenario {scenario.name}, speed {params.speed_mps * 3.6:g} km/h, mass {params.mass_kg:g} kg, "
                f"CoG {params.cog_height_m:g} m, cornering stiffness {params.cornering_stiffness_front_n_per_rad:g}/"
                f"{params.cornering_stiffness_rear_n_per_rad:g} N/rad, bump steer "
                f"{params.kinematics.bump_steer_rad_per_m}, bump camber {params.kinematics.bump_camber_rad_per_m}, "
                f"friction {params.steering.friction_torque_nm:g} N m, EPS gain {params.steering.assist_gain:g}, "
                f"actuator {params.actuator.max_roll_torque_nm:g} N m / {params.actuator.bandwidth_hz:g} Hz / "
                f"{params.actuator.max_roll_torque_rate_nm_per_s:g} N m/s, driver delay {delay:g} s")

    def step(self, actions: np.ndarray, step: int, counts: Counts) -> None:
        """One checked step of the fleet."""
        start = time.perf_counter()
        obs, reward, terminated, truncated, _ = self.env.step(actions)
        counts.seconds += time.perf_counter() - start
        sim = self.env.unwrapped.fleet.sim
        restarted = self.done
        diverged = sim.diverged.copy()
        ended = terminated | truncated
        live = ~(ended | restarted)
        with np.errstate(invalid="ignore"):
            state_ok = np.abs(sim.state).max(axis=1) < DIVERGENCE_BOUND  # NaN compares False
        problems = {
            "non-finite observation": ~np.isfinite(obs).all(axis=1),
            "non-finite reward": ~np.isfinite(reward),
            "diverged but not terminated": diverged & ~terminated,
            "state diverged, episode goes on": live & ~state_ok,
            "observation at its clip bound, episode goes on": live & (np.abs(obs) >= OBSERVATION_BOUND).any(axis=1),
        }
        for what, cars in problems.items():
            for car in np.flatnonzero(cars):
                counts.failures += 1
                if len(self.failures) < FAILURES_SHOWN:
                    message = f"FAIL {what}: {self.label} car {car} (seed {self.seed + car}), step {step}: " \
                              f"{self.describe(car)}"
                    self.failures.append(message)
                    print(message, flush=True)
        counts.steps += self.n
        counts.autoreset_steps += int(restarted.sum())
        counts.episodes += int(ended.sum())
        counts.terminations += int(terminated.sum())
        counts.divergences += int((diverged & terminated).sum())
        counts.truncations += int(truncated.sum())
        self.done = ended


def make_fleets(fidelity: str, driver: str, num_envs: int, seed: int,
                integrator: str = "exponential") -> tuple[Fleet, Fleet]:
    """The corner fleet (randomised over every range, drawing uniformly until ``to_corners``) and the nominal one
    (``integrator``: the nonlinear fidelity's)."""
    kwargs = dict(num_envs=num_envs, vectorization_mode="vector_entry_point", fidelity=fidelity, driver=driver,
                  info_signals=False)
    if fidelity == "nonlinear":
        kwargs["integrator"] = integrator
    ranges = {key: list(values) for key, values in RANGES.items()}
    corners = Fleet("corner fleet", gym.make_vec(ENV_ID, randomize=ranges, **kwargs), seed)
    kwargs["num_envs"] = max(1, num_envs // NOMINAL_SHARE)
    nominal = Fleet("nominal fleet", gym.make_vec(ENV_ID, **kwargs), seed + 10 * num_envs)
    return corners, nominal


def to_corners(fleet: Fleet) -> None:
    """Draw the fleet's episodes from here on at the corners of its ranges."""
    source = fleet.env.unwrapped.fleet.episodes
    source.distributions = {key: Corner(key, d.distrib, d.args) for key, d in source.distributions.items()}


def check_bad_actions(fleet: Fleet) -> bool:
    """A NaN or infinite action raises ValueError and leaves the fleet's state as it was."""
    env = fleet.env.unwrapped
    ok = True
    for bad in (np.nan, np.inf, -np.inf):
        before = env.fleet.sim.state.copy()
        actions = np.zeros((fleet.n, 1), dtype=np.float32)
        actions[fleet.n // 2] = bad
        try:
            env.step(actions)
            raised = False
        except ValueError:
            raised = True
        same = np.array_equal(before, env.fleet.sim.state, equal_nan=True)
        if not (raised and same):
            print(f"FAIL action {bad}: raised {raised}, state unchanged {same}", flush=True)
            ok = False
    return ok


def run_cell(fidelity: str, driver: str, steps: int, num_envs: int, quick: bool, seed: int,
             integrator: str = "exponential") -> dict:
    """One fidelity x driver mode: warm-up, then every action kind on both fleets; its counts and memory."""
    started = time.perf_counter()
    misses = car_model.cache_info().misses
    corners, nominal = make_fleets(fidelity, driver, num_envs, seed, integrator)
    fleets = (corners, nominal)
    for fleet in fleets:
        fleet.reset()
    dt = corners.env.unwrapped.fleet.dt
    rng = np.random.default_rng(seed)
    bad_actions_ok = check_bad_actions(corners)
    corners.reset()
    # warm-up: uniform draws, every action kind in turn (WARM_UP_TURN steps each: each kind ends episodes in its own
    # way, and the bounded caches fill with each), until as many car models have been built since the cell began as
    # the model cache keeps and every kind has had its turn (a fixed few steps when quick)
    warm = Counts()
    kinds = [[Actions(kind, fleet.n, dt, rng) for fleet in fleets] for kind in ACTIONS]
    warm_steps = 0
    while True:
        actions = kinds[(warm_steps // WARM_UP_TURN) % len(kinds)]
        for fleet, act in zip(fleets, actions):
            fleet.step(act(), warm_steps, warm)
        warm_steps += 1
        built = car_model.cache_info().misses - misses
        if (quick and warm_steps >= QUICK_WARM_UP) or (not quick and built >= MODELS_KEPT
                                                        and warm_steps >= WARM_UP_TURN * len(kinds)):
            break
    to_corners(corners)
    rss_start, caches_start = rss_mb(), cache_sizes()
    per_kind = max(1, -(-steps // (len(ACTIONS) * (corners.n + nominal.n))))  # ceil: at least `steps` in all
    rows, samples, total = [], [rss_start], Counts()
    step = warm_steps
    for kind in ACTIONS:
        counts = {fleet.label: Counts() for fleet in fleets}
        actions = [Actions(kind, fleet.n, dt, rng) for fleet in fleets]
        for _ in range(per_kind):
            for fleet, act in zip(fleets, actions):
                fleet.step(act(), step, counts[fleet.label])
            step += 1
        samples.append(rss_mb())
        for label, c in counts.items():
            total.add(c)
            rows.append({"fidelity": fidelity, "driver": driver, "actions": kind, "fleet": label, **vars(c),
                         "env_steps_per_s": c.steps / c.seconds if c.seconds else 0.0, "rss_mb": samples[-1]})
    rss_end = samples[-1]
    growth = (rss_end - rss_start) / rss_start
    memory_ok = quick or growth < MEMORY_GROWTH_LIMIT
    for fleet in fleets:
        fleet.env.close()
    return {"fidelity": fidelity, "driver": driver, "num_envs": {"corner": corners.n, "nominal": nominal.n},
            "warm_up": {**vars(warm), "steps_per_car": warm_steps, "models_built": built}, "rows": rows,
            "total": vars(total), "env_steps_per_s": total.steps / total.seconds,
            "rss_mb": {"start": rss_start, "end": rss_end, "samples": samples, "growth": growth},
            "caches": {"start": caches_start, "end": cache_sizes()},
            "memory_ok": memory_ok, "bad_actions_ok": bad_actions_ok,
            "failures": corners.failures + nominal.failures, "wall_time_s": time.perf_counter() - started}


def print_cell(cell: dict, quick: bool) -> None:
    rss = cell["rss_mb"]
    for row in cell["rows"]:
        print(f"{row['fidelity']:10} {row['driver']:10} {row['actions']:11} {row['fleet'].split()[0]:8} "
              f"{row['steps']:11,d} {row['episodes']:9,d} {row['terminations']:9,d} {row['divergences']:6,d} "
              f"{row['truncations']:9,d} {row['failures']:6,d} {row['env_steps_per_s']:10,.0f} {row['rss_mb']:8.0f}")
    total = cell["total"]
    verdict = "not judged (--quick)" if quick else ("ok" if cell["memory_ok"] else "FAIL")
    print(f"{'':10} {'':10} {'all':11} {'both':8} {total['steps']:11,d} {total['episodes']:9,d} "
          f"{total['terminations']:9,d} {total['divergences']:6,d} {total['truncations']:9,d} {total['failures']:6,d} "
          f"{cell['env_steps_per_s']:10,.0f}   RSS {rss['start']:.0f} -> {rss['end']:.0f} MB "
          f"({100 * rss['growth']:+.2f} %, {verdict}); warm-up {cell['warm_up']['steps']:,d} env steps, "
          f"{cell['warm_up']['models_built']} models built; {cell['wall_time_s']:.0f} s; caches (models, lanes, "
          f"lanes MB) {tuple(cell['caches']['start'].values())} -> {tuple(cell['caches']['end'].values())}",
          flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help=f"a smoke run: {QUICK_STEPS:,} steps per cell, a short "
                                                             "warm-up, memory not judged")
    parser.add_argument("--steps", type=int, help=f"env steps per fidelity x driver after the warm-up (default "
                                                  f"{FULL_STEPS:,}, quick {QUICK_STEPS:,})")
    parser.add_argument("--num-envs", type=int, help=f"cars of the corner fleet (default 1024, quick {QUICK_NUM_ENVS})")
    parser.add_argument("--fidelities", default=",".join(FIDELITIES), help="comma-separated (default all)")
    parser.add_argument("--drivers", default=",".join(DRIVER_MODES), help="comma-separated (default all)")
    parser.add_argument("--integrator", default="exponential", choices=INTEGRATORS,
                        help="the nonlinear fidelity's integrator (default exponential; rk4 diverges at high steering "
                             "rates with a low rack friction, which the soak then sees caught)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="PATH", help="also write the figures to PATH (atomically)")
    args = parser.parse_args()
    steps = args.steps or (QUICK_STEPS if args.quick else FULL_STEPS)
    num_envs = args.num_envs or (QUICK_NUM_ENVS if args.quick else 1024)
    fidelities, drivers = args.fidelities.split(","), args.drivers.split(",")
    if steps < 1 or num_envs < 1 or not set(fidelities) <= set(FIDELITIES) or not set(drivers) <= set(DRIVER_MODES):
        parser.error(f"--steps and --num-envs must be >= 1, --fidelities among {FIDELITIES}, --drivers among "
                     f"{DRIVER_MODES}")
    started = time.perf_counter()
    with single_thread():
        result = {"benchmark": "soak", "args": vars(args), "steps_per_cell": steps, "machine": header("soak")}
        print(f"{ENV_ID}, corner fleet N = {num_envs} (every key of randomization.KEYS at a random end of its "
              f"range per car and episode) and nominal fleet N = {max(1, num_envs // NOMINAL_SHARE)}; "
              f">= {steps:,} env steps per fidelity x driver after the warm-up")
        print(f"{'fidelity':10} {'driver':10} {'actions':11} {'fleet':8} {'env steps':>11} {'episodes':>9} "
              f"{'terminated':>9} {'diverg':>6} {'truncated':>9} {'fail':>6} {'steps/s':>10} {'RSS MB':>8}")
        cells = []
        for fidelity in fidelities:
            for driver in drivers:
                cell = run_cell(fidelity, driver, steps, num_envs, args.quick, args.seed, args.integrator)
                print_cell(cell, args.quick)
                cells.append(cell)
                if args.json:  # each cell as it ends: a long run's figures survive its interruption
                    write_json(args.json, {**result, "cells": cells})
        result["cells"] = cells
        failures = sum(c["total"]["failures"] for c in cells)
        memory = [f"{c['fidelity']} {c['driver']}" for c in cells if not c["memory_ok"]]
        actions = [f"{c['fidelity']} {c['driver']}" for c in cells if not c["bad_actions_ok"]]
        result["ok"] = not (failures or memory or actions)
        print()
        print(f"{sum(c['total']['steps'] for c in cells):,} env steps checked after warm-up, "
              f"{sum(c['warm_up']['steps'] for c in cells):,} in warm-ups; failures: {failures}; RSS growth >= "
              f"{100 * MEMORY_GROWTH_LIMIT:g} %: {memory or 'none'}; NaN/inf actions not refused: {actions or 'none'}")
        print("soak: " + ("ok" if result["ok"] else "FAILED"))
    finish(result, started, args.json)
    raise SystemExit(0 if result["ok"] else 1)


if __name__ == "__main__":
    main()
