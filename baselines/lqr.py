"""LQR: state feedback on the design model (thesis 3.1, eqs. 3.1-3.4), u = -K x, K from ``control.lqr``.

Weights: by default the env's own reward weights mapped onto the design model's states (one source of
truth: ``aarb_env.episode.rewards.quadratic_weights``): roll -> Q_roll, yaw-rate error -> Q_yaw_rate, torque ->
R; with lateral-deviation or heading terms the lane states are appended. Terms the design model cannot
see (steering-wheel torque, torque rate) are left out. ``tuning="thesis"`` takes the thesis's tables
3.3.1-3.3.6 (R = 0.001) for the env's driver mode and setup; ``weighting`` picks the roll- or the
yaw-rate-weighted row where the thesis has both (driver in the loop). The yaw-rate state is fed back as
its error to the yaw-rate reference.

``torque_weight_scale`` (the tuning knob): multiplies R after it is chosen (reward or thesis); 1 is the
default design, > 1: a costlier torque, a softer controller.
"""

from __future__ import annotations

import control
import numpy as np

from aarb_env.episode.rewards import quadratic_weights
from aarb_env.physics.plant import REDUCED_STATES
from baselines.base import Policy, design_model, thesis_tuning, with_lane

# Thesis 3.3: Q diagonals over (z, z_dot, pitch, pitch_rate, roll, roll_rate, v_y, yaw_rate[, integral]).
_ONES = [1.0] * 8
THESIS_TUNING = {
    ("in_loop", "setup1", "roll"): {"lqr": _ONES[:4] + [5e7] + _ONES[:3], "lqi": _ONES[:4] + [5e7] + _ONES[:3] + [1.0]},
    ("in_loop", "setup1", "yaw_rate"): {"lqr": _ONES[:7] + [5e6], "lqi": _ONES[:7] + [2e6, 2e4]},
    ("in_loop", "setup2", "roll"): {"lqr": _ONES[:4] + [5e7] + _ONES[:3], "lqi": _ONES[:4] + [5e7] + _ONES[:3] + [1.0]},
    ("in_loop", "setup2", "yaw_rate"): {"lqr": _ONES[:7] + [5e6], "lqi": _ONES[:7] + [2e6, 2e4]},
    ("hands_off", "setup1", "yaw_rate"): {"lqr": _ONES[:7] + [5e6], "lqi": _ONES[:7] + [5e4, 5e6]},
    ("hands_off", "setup2", "yaw_rate"): {"lqr": _ONES[:7] + [2e6], "lqi": _ONES[:7] + [5e4, 5e4]},
}
THESIS_R = 0.001
TUNINGS = ("reward", "thesis")


def thesis_weights(driver: str, setup: str, weighting: str, kind: str) -> np.ndarray:
    """The thesis's Q diagonal of ``kind`` ("lqr" or "lqi") for a driver mode, setup and weighting."""
    return np.array(thesis_tuning(THESIS_TUNING, driver, setup, weighting, "LQR/LQI")[kind])


def check_tuning(tuning: str) -> None:
    if tuning not in TUNINGS:
        raise ValueError(f"tuning={tuning!r}; allowed: {list(TUNINGS)}")


def check_scale(name: str, value) -> float:
    """``value`` as a float if it is a finite number > 0 (a tuning knob's scale), else a ValueError."""
    number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    if not number or not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name}={value!r}; allowed: a finite number > 0 (1 is the default design)")
    return float(value)


def reward_weights(policy: Policy) -> dict[str, float]:
    """The env's reward as weights per squared SI signal; R (the torque's) must be positive."""
    w = quadratic_weights(policy.config.weights)
    if w.get("roll_torque", 0.0) <= 0:
        raise ValueError(f"{policy.name}: the reward has no roll_torque weight, so R = 0; give it one or use "
                         "tuning='thesis'")
    return w


def lqr_design(policy: Policy, A: np.ndarray, B: np.ndarray, speed_mps: float, tuning: str, weighting: str,
               torque_weight_scale: float, lane: bool = True):
    """(Q, R, K, closed-loop poles, state names) of the LQR on the design model (A, B) at speed_mps [m/s]
    (see the module docstring); ``lane=False`` leaves the reward's lane terms out (8 states)."""
    states = list(REDUCED_STATES)
    if tuning == "thesis":
        Q, R = np.diag(thesis_weights(policy.config.driver, policy.config.setup, weighting, "lqr")), THESIS_R
    else:
        w = reward_weights(policy)
        q = np.zeros(len(states))
        q[states.index("roll")] = w.get("roll", 0.0)
        q[states.index("yaw_rate")] = w.get("yaw_rate_error", 0.0)
        if lane and ("lateral_deviation" in w or "heading" in w):
            A, B = with_lane(A, B, speed_mps)
            states += ["lateral_deviation", "heading"]
            q = np.append(q, [w.get("lateral_deviation", 0.0), w.get("heading", 0.0)])
        Q, R = np.diag(q), w["roll_torque"]
    R = np.atleast_2d(R) * torque_weight_scale
    gain, _, poles = control.lqr(A, B, Q, R, method="scipy")  # as lqi (its note on the solvers)
    return Q, R, np.asarray(gain), poles, tuple(states)


class LQR(Policy):
    """LQR state feedback; ``torque_weight_scale`` multiplies R (see the module docstring)."""

    name = "lqr"

    def __init__(self, env, tuning: str = "reward", weighting: str = "roll", torque_weight_scale: float = 1.0):
        super().__init__(env)
        check_tuning(tuning)
        self.torque_weight_scale = check_scale("torque_weight_scale", torque_weight_scale)
        A, B = design_model(self)
        self.Q, self.R, self.gain, self.closed_loop_poles, self.state_names = lqr_design(
            self, A, B, self.params.speed_mps, tuning, weighting, self.torque_weight_scale)
        self.require(self.state_names + ("yaw_rate_ref",))

    def feedback_state(self, v: dict) -> np.ndarray:
        x = np.stack([v[n] for n in self.state_names], axis=1)
        x[:, self.state_names.index("yaw_rate")] -= v["yaw_rate_ref"]
        return x

    def torque(self, v):
        return -(self.feedback_state(v) @ self.gain.T)[:, 0]
