"""LQI: LQR on the design model augmented with the integral of the yaw-rate error (thesis 3.1,
eqs. 3.5-3.9: integral action to track the yaw angle), u = -K [x; integral(yaw_rate - yaw_rate_ref)].

Default weights from the env's reward: roll, yaw-rate error and torque as in ``lqr``; the integral of the
yaw-rate error is the heading change, so it takes the reward's heading weight. A reward without yaw terms
(the ``in_loop`` preset) gets the thesis's yaw-rate-weighted ratios Q/R (table 3.3.2: 2e6/0.001 on the
yaw rate, 2e4/0.001 on its integral) on top of its own R.

``torque_weight_scale`` (the tuning knob): multiplies R after it is chosen (reward or thesis; the ratios
above use the unscaled R); 1 is the default design, > 1: a costlier torque, a softer controller.
"""

from __future__ import annotations

import control
import numpy as np

from aarb_env.physics.plant import REDUCED_STATES
from baselines.base import Policy, design_model
from baselines.lqr import THESIS_R, check_scale, check_tuning, reward_weights, thesis_weights


def lqi_design(policy: Policy, A: np.ndarray, B: np.ndarray, tuning: str, weighting: str, torque_weight_scale: float):
    """(Q, R, K, closed-loop poles) of the LQI on the design model (A, B) augmented with the integral of
    the yaw-rate error (see the module docstring); K acts on the 8 states and the integral."""
    n = A.shape[0]
    yaw = REDUCED_STATES.index("yaw_rate")
    A_aug = np.zeros((n + 1, n + 1))
    A_aug[:n, :n] = A
    A_aug[n, yaw] = 1.0  # d/dt integral = yaw-rate error (eq. 3.7)
    B_aug = np.vstack([B, [[0.0]]])
    if tuning == "thesis":
        Q, R = np.diag(thesis_weights(policy.config.driver, policy.config.setup, weighting, "lqi")), THESIS_R
    else:
        w = reward_weights(policy)
        R = w["roll_torque"]
        q = np.zeros(n + 1)
        q[REDUCED_STATES.index("roll")] = w.get("roll", 0.0)
        q[yaw], q[n] = w.get("yaw_rate_error", 0.0), w.get("heading", 0.0)
        if q[yaw] == 0.0 and q[n] == 0.0:
            q[yaw], q[n] = 2e6 / THESIS_R * R, 2e4 / THESIS_R * R
        Q = np.diag(q)
    R = np.atleast_2d(R) * torque_weight_scale
    # scipy's ARE solver: with the roll-weighted tables (Q from 1 to 5e7) SLICOT's SB02MD leaves a relative
    # residual of 2e-6 and a gain 7e-4 off; scipy's Schur solution's residual is 3e-14
    gain, _, poles = control.lqr(A_aug, B_aug, Q, R, method="scipy")
    return Q, R, np.asarray(gain), poles


class LQI(Policy):
    """LQR with integral action on the yaw-rate error; ``torque_weight_scale`` multiplies R."""

    name = "lqi"

    def __init__(self, env, tuning: str = "reward", weighting: str = "yaw_rate", torque_weight_scale: float = 1.0):
        super().__init__(env)
        check_tuning(tuning)
        self.torque_weight_scale = check_scale("torque_weight_scale", torque_weight_scale)
        A, B = design_model(self)
        self.Q, self.R, self.gain, self.closed_loop_poles = lqi_design(self, A, B, tuning, weighting,
                                                                       self.torque_weight_scale)
        self.state_names = REDUCED_STATES + ("yaw_rate_error_integral",)
        self.require(self.state_names + ("yaw_rate_ref",))

    def torque(self, v):
        x = np.stack([v[n] for n in self.state_names], axis=1)
        x[:, REDUCED_STATES.index("yaw_rate")] -= v["yaw_rate_ref"]
        return -(x @ self.gain.T)[:, 0]
