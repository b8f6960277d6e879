"""Reward terms and presets: one quadratic cost, one source of truth for its weights.

The per-step cost is  c_k = dt * sum_i w_i * (s_i / n_i)^2  over named terms i, with s_i a signal in SI
units, n_i its nominal scale and w_i its weight; the reward is -c_k. Scaling by the control period dt
makes an episode's cost an integral over time, independent of the control rate. The classical
controllers read the same weights and scales (``quadratic_weights``), so that the env's reward *is*
their design cost (as in controlgym).

Presets follow the thesis's two objectives (ch. 5):
- ``in_loop`` (driver in the loop): the driver's steering effort - steering-wheel torque - and body roll;
- ``hands_off`` (driver out of the loop): straight-line stability - yaw-rate error, lateral deviation and
  heading error.
Both price the roll torque and its rate, so that a policy cannot buy small gains with large or
wiggling torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aarb_env.episode.termination import LANE_LIMIT_M, ROLL_LIMIT_RAD
from aarb_env.physics.units import DEG


@dataclass(frozen=True)
class Term:
    """A quadratic cost term on one signal."""

    signal: str
    """The signal it prices (a simulator signal, or ``yaw_rate_error`` / ``roll_torque_rate``)."""
    scale: float
    """Nominal magnitude in the signal's SI unit: a signal of this size costs ``weight`` per second."""
    unit: str


TERMS: dict[str, Term] = {
    "steering_wheel_torque": Term("steering_wheel_torque", 1.0, "N m"),
    "roll": Term("roll", 1.0 * DEG, "rad"),
    "yaw_rate_error": Term("yaw_rate_error", 1.0 * DEG, "rad/s"),
    "lateral_deviation": Term("lateral_deviation", 0.1, "m"),
    "heading": Term("heading", 0.5 * DEG, "rad"),
    "roll_torque": Term("roll_torque", 2000.0, "N m"),
    "roll_torque_rate": Term("roll_torque_rate", 20000.0, "N m/s"),
}
"""Every term the reward can hold, with its nominal scale."""

PRESETS: dict[str, dict[str, float]] = {
    "in_loop": {"steering_wheel_torque": 1.0, "roll": 0.1, "roll_torque": 0.1, "roll_torque_rate": 0.01},
    "hands_off": {"yaw_rate_error": 1.0, "lateral_deviation": 1.0, "heading": 0.1, "roll_torque": 0.1,
                  "roll_torque_rate": 0.01},
}
"""Weights per preset; the default preset is the driver mode's."""


def make_weights(reward: str | dict[str, float]) -> dict[str, float]:
    """Validated weights from a preset name or a dict {term: weight >= 0}."""
    if isinstance(reward, str):
        if reward not in PRESETS:
            raise ValueError(f"unknown reward preset {reward!r}; allowed: {list(PRESETS)} or a dict of weights")
        return dict(PRESETS[reward])
    if not isinstance(reward, dict) or not reward:
        raise ValueError(f"reward must be a preset name {list(PRESETS)} or a non-empty dict of weights, got {reward!r}")
    weights = {}
    for name, weight in reward.items():
        if name not in TERMS:
            raise ValueError(f"unknown reward term {name!r}; allowed: {list(TERMS)}")
        if not isinstance(weight, (int, float)) or not math.isfinite(weight) or weight < 0:
            raise ValueError(f"reward weight {name!r} = {weight!r}; allowed: a finite number >= 0")
        weights[name] = float(weight)
    return weights


def quadratic_weights(weights: dict[str, float]) -> dict[str, float]:
    """Weight per squared SI signal, w_i / n_i^2 (per second): the Q and R entries of the same cost."""
    return {name: w / TERMS[name].scale ** 2 for name, w in weights.items()}


TERM_BOUNDS = {
    "steering_wheel_torque": 10.0, "roll": ROLL_LIMIT_RAD, "yaw_rate_error": 10.0 * DEG,
    "lateral_deviation": LANE_LIMIT_M, "heading": 5.0 * DEG, "roll_torque": 1.0, "roll_torque_rate": 2.0,
}
"""Magnitudes that bound r_min, the worst step reward: SI units, except roll_torque as a fraction of the
maximum torque and roll_torque_rate as full swings (2 x max torque) per control period."""

DERIVED = ("yaw_rate_error", "roll_torque_rate")
"""Priced signals the simulator does not output: yaw_rate - yaw_rate_ref, and the commanded torque's rate."""


class CostModel:
    """The running cost of a step, dt * sum_i w_i (s_i / n_i)^2, per car, and the price of ending early.

    ``names``, ``weights`` and ``scales`` list the priced terms in order (what the clairvoyant optimum
    minimises too). An early termination is priced r_min / (1 - gamma), r_min the worst step reward
    (every term at its ``TERM_BOUNDS``), so that ending an episode never pays."""

    def __init__(self, weights: dict[str, float], dt: float, max_torque_nm: float, gamma: float):
        self.dt = dt
        self.names = tuple(weights)
        self.weights = np.array([weights[n] for n in self.names])
        self.scales = np.array([TERMS[n].scale for n in self.names])
        self.signals = tuple(TERMS[n].signal for n in self.names if n not in DERIVED)
        """The simulator signals the cost reads."""
        bounds = dict(TERM_BOUNDS, roll_torque=TERM_BOUNDS["roll_torque"] * max_torque_nm,
                      roll_torque_rate=TERM_BOUNDS["roll_torque_rate"] * max_torque_nm / dt)
        self.r_min = -dt * float(np.sum(self.weights * (np.array([bounds[n] for n in self.names]) / self.scales) ** 2))
        self.termination_penalty = self.r_min / (1.0 - gamma)

    def term_costs(self, signal) -> np.ndarray:
        """Each term's cost (N, terms) from ``signal(name)``, the priced signal's values (N,) in SI units."""
        terms = np.stack([signal(TERMS[n].signal) for n in self.names], axis=1)
        return self.dt * self.weights * (terms / self.scales) ** 2

    def step_cost(self, signal, diverged: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(cost (N,), term costs (N, terms), diverged (N,)) of a step: a car whose state or cost is not
        finite has diverged, and its step costs -r_min."""
        term_cost = self.term_costs(signal)
        cost = term_cost.sum(axis=1)
        diverged = diverged | ~np.isfinite(cost)
        return np.where(diverged, -self.r_min, cost), term_cost, diverged
