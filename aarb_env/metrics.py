"""Episode KPIs, the same for every policy (paired over seeds by the evaluation).

From the per-step ``info["signals"]`` (SI) and ``info["cost"]`` of one episode:
peak roll [deg], RMS yaw-rate error [deg/s], peak lateral deviation [m], RMS steering-wheel torque [N m],
roll-torque energy [kN^2 m^2 s: the integral of T_arb^2] and the total raw cost.
"""

from __future__ import annotations

import numpy as np

KPIS = ("peak_roll_deg", "rms_yaw_rate_error_degps", "peak_lateral_deviation_m", "rms_steering_wheel_torque_nm",
        "roll_torque_energy_kn2m2s", "cost", "terminated", "return")


SERIES = ("time", "roll", "yaw_rate", "yaw_rate_ref", "lateral_deviation", "lateral_acceleration",
          "steering_wheel_angle", "steering_wheel_torque", "roll_torque")
"""Signals kept as time series when asked (for figures)."""


class EpisodeLog:
    """Collects what the KPIs need, step by step."""

    def __init__(self, dt: float, keep_series: bool = False):
        self.dt = dt
        self.roll, self.yaw_error, self.deviation, self.hand, self.torque, self.cost = [], [], [], [], [], 0.0
        self.terminated = False
        self.episode_return = 0.0
        self.term_rewards: dict[str, float] = {}
        self.series = {name: [] for name in SERIES} if keep_series else None

    def add(self, info: dict, terminated: bool = False, reward: float = 0.0) -> None:
        s = info["signals"]
        self.episode_return += float(reward)
        for name, value in info["rewards"].items():
            self.term_rewards[name] = self.term_rewards.get(name, 0.0) + float(value)
        if self.series is not None:
            for name in SERIES:
                self.series[name].append(float(s[name]))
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
            "return": self.episode_return,
            **{f"reward_{name}": value for name, value in self.term_rewards.items()},
        }


def run_episode(env, policy, seed: int, series: bool = False):
    """Drive one episode of ``env`` with ``policy`` (the predict/reset interface) and return its KPIs
    (and, with ``series``, the time series of ``SERIES`` as a dict of arrays)."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    log = EpisodeLog(env.unwrapped.dt, keep_series=series)
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        log.add(info, terminated, reward)
        if terminated or truncated:
            if series:
                return log.kpis(), {k: np.array(v) for k, v in log.series.items()}
            return log.kpis()
