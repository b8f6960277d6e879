"""Episode KPIs, the same for every policy (paired over seeds by the evaluation).

From the per-step ``info["signals"]`` (SI) and ``info["cost"]`` of one episode:
peak roll [deg], RMS yaw-rate error [deg/s], peak lateral deviation [m], RMS steering-wheel torque [N m],
roll-torque energy [kN^2 m^2 s: the integral of T_arb^2] and the total raw cost.
"""

from __future__ import annotations

import numpy as np

KPIS = ("peak_roll_deg", "rms_yaw_rate_error_degps", "peak_lateral_deviation_m", "rms_steering_wheel_torque_nm",
        "roll_torque_energy_kn2m2s", "cost", "terminated")


class EpisodeLog:
    """Collects what the KPIs need, step by step."""

    def __init__(self, dt: float):
        self.dt = dt
        self.roll, self.yaw_error, self.deviation, self.hand, self.torque, self.cost = [], [], [], [], [], 0.0
        self.terminated = False

    def add(self, info: dict, terminated: bool = False) -> None:
        s = info["signals"]
        self.roll.append(s["roll"])
        self.yaw_error.append(s["yaw_rate"] - s["yaw_rate_ref"])
        self.deviation.append(s["lateral_deviation"])
        self.hand.append(s["steering_wheel_torque"])
        self.torque.append(s["roll_torque"])
        self.cost += float(info["cost"]) - float(info.get("termination_penalty", 0.0)) * float(info.get("reference_cost", 1.0))
        self.terminated |= bool(terminated)

    def kpis(self) -> dict[str, float]:
        rms = lambda x: float(np.sqrt(np.mean(np.square(x)))) if len(x) else 0.0  # noqa: E731
        peak = lambda x: float(np.max(np.abs(x))) if len(x) else 0.0  # noqa: E731
        return {
            "peak_roll_deg": np.degrees(peak(self.roll)),
            "rms_yaw_rate_error_degps": np.degrees(rms(self.yaw_error)),
            "peak_lateral_deviation_m": peak(self.deviation),
            "rms_steering_wheel_torque_nm": rms(self.hand),
            "roll_torque_energy_kn2m2s": float(np.sum(np.square(self.torque)) * self.dt / 1e6),
            "cost": self.cost,
            "terminated": float(self.terminated),
        }


def run_episode(env, policy, seed: int) -> dict[str, float]:
    """Drive one episode of ``env`` with ``policy`` (the predict/reset interface) and return its KPIs."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    log = EpisodeLog(env.unwrapped.dt)
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        log.add(info, terminated)
        if terminated or truncated:
            return log.kpis()
