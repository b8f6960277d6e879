"""The classical baselines on the thesis's scenarios: one markdown table per cell.

    python benchmarks/baseline_table.py [--fidelity design] [--seed 0] [--out results.md]

Cells: scenario (bump, double bump, bank, corner) x driver (hands off, in loop) x setup; design fidelity by
default, 1 s of road preview in every env (so that preview_lqr can run; the others ignore it). Cost is the
env's raw episode cost without termination penalty; "ratio" is the cost over the clairvoyant floor's.
"""

from __future__ import annotations

import argparse

import gymnasium as gym

import aarb_env  # noqa: F401
import baselines
from aarb_env.metrics import run_episode

SCENARIOS = {"bump": "AARB/Bump-v0", "double_bump": "AARB/DoubleBump-v0", "bank": "AARB/Bank-v0",
             "corner": "AARB/Corner-v0"}
POLICIES = ("passive", "lqr", "lqi", "hinf", "preview_lqr", "clairvoyant")


def table(fidelity: str, seed: int) -> str:
    lines = []
    for scenario, env_id in SCENARIOS.items():
        for driver in ("hands_off", "in_loop"):
            for setup in ("setup1", "setup2"):
                env = gym.make(env_id, driver=driver, setup=setup, fidelity=fidelity, preview_s=1.0)
                rows = {}
                for name in POLICIES:
                    if name not in baselines.POLICIES:
                        continue
                    try:
                        rows[name] = run_episode(env, baselines.make(name, env), seed)
                    except ValueError as error:
                        rows[name] = {"error": str(error)}
                floor = rows.get("clairvoyant", {}).get("cost", float("nan"))
                lines.append(f"\n**{scenario}, {driver}, {setup}** ({fidelity})\n")
                lines.append("| policy | peak roll [deg] | RMS yaw-rate error [deg/s] | peak lat. dev. [m] | "
                             "RMS steering-wheel torque [N m] | cost | ratio | ended early |")
                lines.append("|---|---|---|---|---|---|---|---|")
                for name, r in rows.items():
                    if "error" in r:
                        lines.append(f"| {name} | {r['error']} |||||||")
                        continue
                    lines.append(f"| {name} | {r['peak_roll_deg']:.3f} | {r['rms_yaw_rate_error_degps']:.4f} | "
                                 f"{r['peak_lateral_deviation_m']:.3f} | {r['rms_steering_wheel_torque_nm']:.3f} | "
                                 f"{r['cost']:.4g} | {r['cost'] / floor:.2f} | {'yes' if r['terminated'] else 'no'} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fidelity", default="design", choices=("design", "full", "nonlinear"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    text = table(args.fidelity, args.seed)
    print(text)
    if args.out:
        with open(args.out, "w") as handle:
            handle.write(text + "\n")


if __name__ == "__main__":
    main()
