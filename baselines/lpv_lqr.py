"""Speed-scheduled LQR, a linear-parameter-varying (LPV) controller with the forward speed as its parameter
(the thesis's future work, 6.2.2: "the controller ... assumes constant vehicle speed"). Gain scheduling by
interpolation between point designs (Rugh & Shamma 2000, "Research on gain scheduling", Automatica 36(10)):
LQR gains designed on the design model at each of ``DESIGN_SPEEDS_KMH`` (``aarb_env.physics.plant.reduced_model``
at that speed, ``lqr``'s weights and options; with the lane states of ``baselines.base.with_lane`` at that
speed when the reward prices them), interpolated linearly, entry by entry, in the measured speed and held
beyond the grid's ends. At a design speed the gain is that speed's LQR gain.

The measured speed: the mean of the four wheel speeds with production sensors (for v_i = V - yaw_rate * y_i
the mean is V: the left and right offsets cancel), the vehicle's configured speed otherwise. The state is
``lqg``'s: the Kalman filter's estimate with production sensors (its filter is designed at the configured
speed, as the env's cars keep it today) or the measured states on a full-state env (see ``lqg``).
"""

from __future__ import annotations

import numpy as np

from aarb_env.physics.plant import reduced_model
from aarb_env.physics.units import KMH
from aarb_env.physics.vehicle import WHEELS
from baselines.lqg import LQG

DESIGN_SPEEDS_KMH = (60.0, 80.0, 100.0, 120.0, 140.0)
"""Where the gains are designed [km/h]."""


class LPVLQR(LQG):
    """LQR gains scheduled in the measured speed; see the module docstring."""

    name = "lpv_lqr"

    def __init__(self, env, tuning: str = "reward", weighting: str = "roll", torque_weight_scale: float = 1.0,
                 process_noise_scale: float = 1.0, calibration_s: float = 0.5):
        super().__init__(env, integral=False, tuning=tuning, weighting=weighting,
                         torque_weight_scale=torque_weight_scale, process_noise_scale=process_noise_scale,
                         calibration_s=calibration_s)
        self.design_speeds_mps = np.array(DESIGN_SPEEDS_KMH) * KMH
        gains = []
        for speed in self.design_speeds_mps:
            sys = reduced_model(self.params, speed)
            B = sys.B[:, [list(sys.input_labels).index("roll_torque")]]
            gains.append(self.design(sys.A, B, speed)[2])
        self.gains = np.stack(gains)
        """(speeds, 1, states): the LQR gain at each design speed."""
        self._wheel_speeds = tuple(f"wheel_speed_{w}" for w in WHEELS)
        if self.production:
            self.require(self._wheel_speeds)

    def measured_speed(self, v: dict) -> np.ndarray:
        """The forward speed [m/s] per car: the wheel speeds' mean (production), else the configured one."""
        if self.production:
            return np.mean([v[name] for name in self._wheel_speeds], axis=0)
        return np.full(len(v[self._reference_name]), self.params.speed_mps)

    def gain_at(self, speed_mps: np.ndarray) -> np.ndarray:
        """The scheduled gain per car (n_cars, states), linear in the speed between the design speeds."""
        flat = self.gains[:, 0, :]
        speed = np.atleast_1d(np.asarray(speed_mps, dtype=float))
        return np.stack([np.interp(speed, self.design_speeds_mps, flat[:, j]) for j in range(flat.shape[1])], axis=1)

    def torque_of(self, x: np.ndarray, v: dict) -> np.ndarray:
        return -np.einsum("ns,ns->n", x, self.gain_at(self.measured_speed(v)))
