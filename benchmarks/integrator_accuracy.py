"""The nonlinear fidelity's integrators against RK4 at 0.1 ms: cost and state errors on every scenario, and
stability at high steering rates.

    python benchmarks/integrator_accuracy.py [--scenarios bump,bank] [--json PATH]

1. Accuracy. Each scenario (``mixed`` draws among the others and is left out) with the driver in the loop and
   hands off, under two actions: passive (0) and a 1 Hz sine at half the bar's torque (the actuator's lag and
   rate limit at work), on ``AARB/Bump-v2`` at ``fidelity="nonlinear"`` with the numpy reference
   (``backend="numpy"``), seed 0. The reference is ``integrator="rk4", physics_step_s=1e-4``; against it, the
   default ``exponential`` integrator and RK4 at the default 1 ms step. Per case: the episode cost's relative
   error [%] and the largest state error over the episode, each signal's error over its range in the
   reference (yaw rate, roll, steering-wheel angle and rate, rack friction torque, lateral deviation, v_y).
2. Stability. A car hands off on the straight road (``bank`` before its bank) starting with its steering wheel
   turning at omega_0 (2 to 50 rad/s), at the randomisation's rack friction extremes (1 and 3 N m): whether each
   integrator keeps the state finite over 1 s, and the friction torque after 0.05 s against the reference's.

Slow (the reference takes 100 RK4 substeps per control step in numpy): about 20 minutes on one core (1235 s on
the development machine, load about 2).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import bench_common  # noqa: F401  (first: one thread for every pool, before numpy loads)

# isort: split
import gymnasium as gym
import numpy as np
from bench_common import finish, header, load_average, single_thread

from aarb_env.physics.scenarios import SCENARIOS, make_scenario
from aarb_env.physics.simulator import Simulator
from aarb_env.physics.vehicle import preset

SIGNALS = ("yaw_rate", "roll", "steering_wheel_angle", "steering_wheel_rate", "steering_friction_torque",
           "lateral_deviation", "v_y")
REFERENCE = {"integrator": "rk4", "physics_step_s": 1e-4}
CANDIDATES = {"exponential 1 ms": {"integrator": "exponential"}, "rk4 1 ms": {"integrator": "rk4"}}
ACTIONS = {"passive": lambda t: 0.0, "sine": lambda t: 0.5 * np.sin(2 * np.pi * t)}


def episode(scenario: str, driver: str, action, options: dict) -> tuple[float, np.ndarray]:
    """(episode cost, signals (steps, len(SIGNALS))) of one seeded episode."""
    env = gym.make("AARB/Bump-v2", scenario=scenario, driver=driver, fidelity="nonlinear", backend="numpy",
                   **options)
    env.reset(seed=0)
    dt, cost, rows, k = env.unwrapped.dt, 0.0, [], 0
    while True:
        _, _, terminated, truncated, info = env.step(np.array([action(k * dt)], dtype=np.float32))
        cost += float(info["cost"])
        rows.append([float(info["signals"][name]) for name in SIGNALS])
        k += 1
        if terminated or truncated:
            env.close()
            return cost, np.array(rows)


def accuracy(scenarios: list[str]) -> list[dict]:
    print("\naccuracy: episode cost error [%] and largest state error (over each signal's range) against "
          "RK4 at 0.1 ms; nonlinear fidelity, numpy reference, seed 0")
    print(f"{'scenario':13} {'driver':9} {'action':7} {'cost (ref)':>11} " + " ".join(
        f"{name + ' cost %':>20} {'state':>8}" for name in CANDIDATES))
    rows = []
    for scenario in scenarios:
        for driver in ("in_loop", "hands_off"):
            for label, action in ACTIONS.items():
                reference, ref_signals = episode(scenario, driver, action, REFERENCE)
                scale = np.maximum(np.ptp(ref_signals, axis=0), 1e-12)
                row = {"scenario": scenario, "driver": driver, "action": label, "reference_cost": reference}
                text = f"{scenario:13} {driver:9} {label:7} {reference:11.5g} "
                for name, options in CANDIDATES.items():
                    cost, signals = episode(scenario, driver, action, options)
                    n = min(len(signals), len(ref_signals))
                    state = float((np.abs(signals[:n] - ref_signals[:n]) / scale).max())
                    error = 100 * (cost - reference) / abs(reference)
                    row[name] = {"cost": cost, "cost_error_pct": error, "state_error": state,
                                 "steps": len(signals), "reference_steps": len(ref_signals)}
                    text += f"{error:+20.3f} {state:8.1e}"
                print(text, flush=True)
                rows.append(row)
    worst = {name: max(abs(r[name]["cost_error_pct"]) for r in rows) for name in CANDIDATES}
    print("largest |cost error|: " + ", ".join(f"{name} {value:.3f} %" for name, value in worst.items()))
    return rows


def spin(integrator: str, physics_step_s: float, friction_nm: float, rate: float) -> tuple[bool, float]:
    """(finite after 1 s, friction torque after 0.05 s [N m]) of a hands-off car whose wheel starts at ``rate``."""
    base = preset("large_suv", "setup1")
    params = replace(base, steering=replace(base.steering, friction_torque_nm=friction_nm))
    sim = Simulator(params, "nonlinear", "hands_off", 0.01, int(round(0.01 / physics_step_s)),
                    integrator=integrator)
    sim.reset([make_scenario("bank")])
    sim.state[0, sim.state_names.index("steering_wheel_rate")] = rate
    friction = np.nan
    with np.errstate(all="ignore"):
        for k in range(100):
            sim.step(np.zeros(1))
            if k == 4:
                friction = float(sim.signal("steering_friction_torque")[0])
    return bool(np.all(np.isfinite(sim.state)) and not sim.diverged[0]), friction


def stability() -> list[dict]:
    print("\nstability: hands off, the wheel starting at omega_0; finite over 1 s, and the friction torque after "
          "0.05 s [N m] (reference: RK4 at 0.1 ms)")
    print(f"{'T_c N m':>7} {'omega_0':>8} {'reference':>10} {'exponential 1 ms':>17} {'rk4 1 ms':>12}")
    rows = []
    for friction_nm in (1.0, 3.0):
        for rate in (2.0, 5.0, 10.0, 20.0, 50.0):
            reference = spin("rk4", 1e-4, friction_nm, rate)
            results = {name: spin(o["integrator"], 1e-3, friction_nm, rate) for name, o in CANDIDATES.items()}
            cell = lambda r: f"{r[1]:+.3f}" if r[0] else "diverged"
            print(f"{friction_nm:7.1f} {rate:8.1f} {cell(reference):>10} {cell(results['exponential 1 ms']):>17} "
                  f"{cell(results['rk4 1 ms']):>12}", flush=True)
            rows.append({"friction_torque_nm": friction_nm, "rate_rad_per_s": rate,
                         "reference": {"finite": reference[0], "friction_nm": reference[1]},
                         **{name: {"finite": r[0], "friction_nm": r[1]} for name, r in results.items()}})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenarios", help="comma-separated scenarios (default: every one but mixed)")
    parser.add_argument("--json", metavar="PATH", help="also write the numbers to PATH (atomically)")
    args = parser.parse_args()
    scenarios = args.scenarios.split(",") if args.scenarios else [s for s in SCENARIOS if s != "mixed"]
    unknown = [s for s in scenarios if s not in SCENARIOS]
    if unknown:
        parser.error(f"unknown scenarios {unknown}; allowed: {list(SCENARIOS)}")
    started = time.perf_counter()
    with single_thread():
        load = load_average()
        result = {"benchmark": "integrator_accuracy", "args": vars(args),
                  "machine": header("integrator_accuracy", load)}
        result["accuracy"] = accuracy(scenarios)
        result["stability"] = stability()
    finish(result, started, args.json)


if __name__ == "__main__":
    main()
