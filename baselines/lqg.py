"""LQG: the LQR gain (``integral=True``: the LQI's) on the state estimate of a steady-state Kalman filter
(``baselines.kalman``): linear-quadratic-Gaussian control by the separation principle (Anderson & Moore,
Optimal Control: Linear Quadratic Methods, 1990, ch. 8), the observer the thesis's future work asks for
(6.2.2).

Production sensors (``sensors="production"``, ``aarb_env.episode.sensors``). The filter reads the IMU, the ride
heights and the wheel speeds (``kalman.production_channels``), each with its latency and datasheet noise;
the steering-angle sensor gives its road-wheel-angle input and the camera's request is the yaw-rate
reference. The steering torque and the bar's torque sensor are not used: the design model has no steering
system, and the filter knows its own torque commands. Three things differ from a full-state LQR, each
because these sensors cannot resolve what the LQR would need:

- Offsets. A sensor's bias is a constant of the episode that no other sensor can tell apart from a signal
  (the IMU's yaw-rate offset, 0.1 deg/s, exceeds the peak yaw rate of the thesis's bump, 0.07 deg/s): the
  controller calibrates at the episode's start, where every scenario holds the car at rest in its equilibrium,
  as an ECU does at standstill. For ``calibration_s`` [s] it commands no torque and averages each sensor's
  reading there (its offset: the readings at rest are 0); then it subtracts the offsets. Without it, and
  without a lane sensor, the hands-off bump costs hundreds of times the passive car's (the offsets steer the car
  off its lane). Sensors without offsets (``production_ideal``) are not calibrated.
- Relative attitude. Ride heights measure the body against the road, and the roll gyro's integral drifts
  with its remaining offset: the absolute heave, pitch and roll are not observable to the precision a gain
  needs. The gain acts on them relative to the body's rest attitude on the estimated road
  (``DesignModel.rest``), which is what the ride heights resolve (``relative``; not for an ideal roll gyro).
- The lane from the camera. The front camera's lateral offset and heading to the lane (sampled at its frame
  rate, 100 ms late) are fed back as measured, not calibrated (a car at rest is not known to be at its lane's
  centre: the camera's offsets stay); the gain is the LQR's with the lane states (hands off, where the
  reward prices the lane).

Full-state envs (``sensors="full_state"``). The filter reads the design model's states the observation
holds, with the env's ``sensor_noise`` (that fraction of each nominal scale, at least
``FULL_STATE_NOISE_FLOOR``): a filtered LQR. Without noise, and with all eight states observed, the
estimate is the measured state: LQG is LQR. The lane
states, when observed, are fed back as measured; no calibration, no relative states.

``process_noise_scale`` (the filter's knob) multiplies the road's process noise: > 1 trusts the sensors
more. ``torque_weight_scale`` multiplies R as in ``lqr``. The policy is stateful: ``reset()`` at an
episode's start (``predict(..., episode_start=...)`` resets the starting cars only), one ``predict`` per step.
"""

from __future__ import annotations

import numpy as np

from aarb_env.episode import sensors as sensor_models
from aarb_env.physics.plant import REDUCED_STATES
from baselines.base import Policy, design_model
from baselines.kalman import DesignModel, KalmanFilter, production_channels, state_channels
from baselines.lqi import lqi_design
from baselines.lqr import check_scale, check_tuning, lqr_design

YAW = REDUCED_STATES.index("yaw_rate")
LANE_CAMERA = ("camera_lateral_offset", "camera_heading")
"""The production sensors that see the lane (``aarb_env.episode.sensors``): lateral offset [m], heading [rad]."""
FULL_STATE_NOISE_FLOOR = 1e-4
"""The least measurement noise a full-state filter assumes [nominal scales]: a regular noise covariance."""


def check_duration(name: str, value, high: float) -> float:
    """``value`` [s] as a float if it is a finite number in [0, high], else a ValueError."""
    number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    if not number or not np.isfinite(value) or not 0.0 <= value <= high:
        raise ValueError(f"{name}={value!r}; allowed: a number of seconds in [0, {high}]")
    return float(value)


class LQG(Policy):
    """LQR (``integral=True``: LQI) gain on a Kalman filter's estimate; see the module docstring."""

    name = "lqg"

    def __init__(self, env, integral: bool = False, tuning: str = "reward", weighting: str | None = None,
                 torque_weight_scale: float = 1.0, process_noise_scale: float = 1.0, calibration_s: float = 0.5):
        super().__init__(env)
        if not isinstance(integral, (bool, np.bool_)):
            raise ValueError(f"integral={integral!r}; allowed: True (the LQI gain) or False (the LQR gain)")
        check_tuning(tuning)
        self.integral = bool(integral)
        self.weighting = ("yaw_rate" if self.integral else "roll") if weighting is None else weighting
        self.tuning = tuning
        self.torque_weight_scale = check_scale("torque_weight_scale", torque_weight_scale)
        self.process_noise_scale = check_scale("process_noise_scale", process_noise_scale)
        calibration_s = check_duration("calibration_s", calibration_s, 2.0)
        self.model = DesignModel(self.params, self.params.speed_mps)
        sensors = sensor_models.sensor_set(self.config.sensors)
        self.production = sensors is not None
        if self.production:
            channels = production_channels(self.model, sensors, self.dt)
            self._steer_name, self._reference_name = "sas_steering_wheel_angle", "camera_yaw_rate_ref"
            self._steer_latency = sensor_models.latency_steps({s.name: s for s in sensors}[self._steer_name], self.dt)
            biased = any(sensor.bias_std > 0 for sensor in sensors)
            self.calibration_steps = int(round(calibration_s / self.dt)) if biased else 0
            roll_gyro = {sensor.name: sensor for sensor in sensors}["imu_roll_rate"]
            self.relative = roll_gyro.bias_std > 0 or roll_gyro.noise_std > 0
        else:
            channels = state_channels(self.observation_names, self.observation_scales,
                                      max(self.config.sensor_noise, FULL_STATE_NOISE_FLOOR))
            if not channels:
                raise ValueError(f"{self.name} needs some of the design model's states {list(REDUCED_STATES)} in "
                                 f"the observation, or sensors='production'; the env observes "
                                 f"{list(self.observation_names)}")
            self._steer_name = "steering_wheel_angle" if "steering_wheel_angle" in self.observation_names else None
            self._reference_name, self._steer_latency, self.calibration_steps = "yaw_rate_ref", 0, 0
            self.relative = False
        self.channels = channels
        passes = not self.production and self.config.sensor_noise == 0 and len(channels) == len(REDUCED_STATES)
        self.filter = None if passes else KalmanFilter(self.model, channels, self.dt, self.process_noise_scale)
        """None where the measured state is the estimate (a noise-free full-state env)."""
        self._lane_names = LANE_CAMERA if self.production else ("lateral_deviation", "heading")
        self._lane_observed = all(n in self.observation_names for n in self._lane_names)
        A, B = design_model(self)
        self.Q, self.R, self.gain, self.closed_loop_poles, self.state_names = self.design(A, B, self.params.speed_mps)
        self.lane = not self.integral and len(self.state_names) > len(REDUCED_STATES)
        """Whether the gain feeds back the measured lane states (observed, and priced by the reward)."""
        self.require(tuple(dict.fromkeys(e for c in channels for e in c.entries))
                     + ((self._steer_name,) if self._steer_name else ()) + (self._reference_name,)
                     + (self._lane_names if self.lane else ()))
        self._depth = max([c.latency for c in channels] + [self._steer_latency]) + 2
        self.reset()

    def design(self, A: np.ndarray, B: np.ndarray, speed_mps: float):
        """(Q, R, K, closed-loop poles, state names) of the gain on the design model (A, B) at ``speed_mps``."""
        if self.integral:
            Q, R, K, poles = lqi_design(self, A, B, self.tuning, self.weighting, self.torque_weight_scale)
            return Q, R, K, poles, REDUCED_STATES + ("yaw_rate_error_integral",)
        return lqr_design(self, A, B, speed_mps, self.tuning, self.weighting, self.torque_weight_scale,
                          lane=self._lane_observed)

    # --- the policy -------------------------------------------------------------------------------------

    def reset(self) -> None:
        self._start(0)

    def _start(self, cars: int) -> None:
        self._cars = cars
        if self.filter is not None:
            self.filter.reset(cars)
        self._torque = np.zeros((cars, self._depth))  # commands T[k-1], T[k-2], ... [N m]
        self._steer = np.zeros((cars, self._depth))  # road-wheel angle samples, newest first [rad]
        self._integral = np.zeros(cars)
        self._steps = np.zeros(cars, dtype=np.int64)  # periods since the episode's start
        self._offsets = np.zeros((cars, len(self.channels) + 1))  # the channels' and the steering angle's
        self._measured = np.zeros((cars, len(self.channels)))

    def _restart(self, starts: np.ndarray) -> None:
        if self.filter is not None:
            self.filter.restart(starts)
        for array in (self._torque, self._steer, self._integral, self._steps, self._offsets):
            array[starts] = 0

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        if episode_start is not None:
            starts = np.atleast_1d(np.asarray(episode_start, dtype=bool))
            if self._cars == len(starts):
                self._restart(starts)
            elif starts.any():
                self.reset()
        return super().predict(obs, state, None, deterministic)

    def estimate(self) -> np.ndarray:
        """The latest estimate of each car: the design model's states, then the road under each wheel (the
        filter's, ``kalman.FILTER_STATES``; a pass-through filter gives the measured states only)."""
        return self.filter.estimate if self.filter is not None else self._measured

    def feedback_state(self, v: dict) -> np.ndarray:
        """The state the gain acts on (n_cars, len(state_names)); runs the filter one period."""
        n = len(v[self._reference_name])
        if self._cars != n:
            self._start(n)
        steer = v[self._steer_name] / self.params.steering.ratio if self._steer_name else np.zeros(n)
        measured = np.stack([sum(w * v[e] for e, w in zip(c.entries, c.weights)) for c in self.channels], axis=1)
        readings = np.column_stack([measured, steer])
        calibrating = self._steps < self.calibration_steps
        if calibrating.any():
            self._offsets[calibrating] += readings[calibrating] / self.calibration_steps
        self._steps += 1
        readings = readings - self._offsets
        measured, steer = readings[:, :-1], readings[:, -1]
        running = ~calibrating
        self._steer[running] = np.concatenate([steer[running, None], self._steer[running, :-1]], axis=1)
        if self.filter is None:
            self._measured = measured
            x = measured.copy()
        else:
            held = self._steer[:, max(1 - self._steer_latency, 0)]  # the angle at the period's start
            inputs = np.column_stack([self._torque[:, 0], held])[running]
            feedthrough = np.stack([c.feedthrough[0] * self._torque[:, c.latency]
                                    + c.feedthrough[1] * self._steer[:, max(c.latency - self._steer_latency, 0)]
                                    for c in self.channels], axis=1)
            self.filter.update(inputs, measured[running], feedthrough[running], running)
            estimate = self.filter.estimate
            x = estimate[:, :len(REDUCED_STATES)].copy()
            if self.relative:
                x -= estimate[:, len(REDUCED_STATES):] @ self.model.rest.T
        x[:, YAW] -= v[self._reference_name]
        x[calibrating] = 0.0
        if self.integral:
            self._integral += x[:, YAW] * self.dt
            return np.column_stack([x, self._integral])
        if self.lane:
            return np.column_stack([x] + [v[name] for name in self._lane_names])
        return x

    def torque_of(self, x: np.ndarray, v: dict) -> np.ndarray:
        """The law's torque [N m] from the feedback state (``lpv_lqr`` schedules the gain)."""
        return -(x @ self.gain.T)[:, 0]

    def torque(self, v):
        x = self.feedback_state(v)
        calibrating = self._steps <= self.calibration_steps
        torque = np.where(calibrating, 0.0, np.clip(self.torque_of(x, v), -self.max_torque_nm, self.max_torque_nm))
        self._torque = np.concatenate([torque[:, None], self._torque[:, :-1]], axis=1)
        return torque


