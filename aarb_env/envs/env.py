"""AARBEnv: steer a car with its active anti-roll bars (a Gymnasium environment).

A car drives a thesis scenario at constant speed (default 100 km/h), with a driver in the loop (a
lane-keeping driver who reacts 0.2 s late) or hands off. Each control period (default 10 ms) the agent
commands the combined bar torque; the physics is the roll-yaw model of the thesis (chapter 2) with a
steering system, at one of three fidelities (``design``, ``full``, ``nonlinear``).

Action
    Box(-1, 1, (1,), float32): the bar torque T_arb as a fraction of ``max_roll_torque`` [N m]. Values
    outside [-1, 1] are clipped; NaN or inf raise ValueError. Positive T_arb leans the body into a left
    turn (left side down); with kinematic setup 1 it yaws the car to the left.

Observation
    Box(float32) of named signals, each divided by a nominal scale (``observation_names`` and
    ``observation_scales``; multiply back to read SI values). Default: the design model's states
    (z, z_dot, pitch, pitch_rate, roll, roll_rate, v_y, yaw_rate), yaw_rate_ref and the integral of the
    yaw-rate error (what LQR and LQI need), lateral_deviation, heading, steering_wheel_angle,
    steering_wheel_torque, previous_action; with ``preview_s`` > 0, road heights ahead per side.
    ``sensors="production"``: what a production car's sensors measure instead, with their biases, noise,
    quantisation and latency (``aarb_env.episode.sensors``: IMU, steering angle and torque, ride heights, wheel
    speeds, bar torque, the lane-keeping system's yaw-rate request), then the road preview.

Reward
    minus a quadratic cost per step, dt * sum_i w_i (s_i / n_i)^2 (``aarb_env.episode.rewards``); presets
    ``in_loop`` (steering effort) and ``hands_off`` (straight-line stability), default by driver mode.
    ``info["rewards"]`` holds each term, ``info["signals"]`` every signal in SI units, ``info["cost"]``
    the raw cost. ``mixed`` divides rewards by the passive car's cost of the same episode (plus
    ``normalize_floor`` per second of episode, 0 by default: a floor that keeps the normaliser from
    vanishing on easy episodes; ``info["cost"]`` is never normalised).

Episode end
    terminated: |roll| > 10 deg (rollover risk), |lateral_deviation| > 1.5 m (lane departure) or a
    non-finite state; the step is priced r_min / (1 - gamma) so that ending early never pays.
    truncated: the scenario's time is up.

Versions (``aarb_env.registration.VERSION_HISTORY``; a former version's ID raises Gymnasium's ``DeprecatedEnv``)
    v0  aarb-gym 0.1: the thesis's roll-yaw plant at three fidelities with the steering system; within v0 the rack
        friction and the hands-off lanes were added, each moving every number.
    v1  aarb-gym 0.2: physics, second pass: camber to the road (each wheel leans with the body), the slip force at
        its pneumatic trail and the tyres' aligning moments, the rack friction's describing function hands off on
        the linear fidelities, a body-fixed accelerometer for the production IMU, the preset named large_suv
        (formerly sedan) with its CoG at 0.67 m; ``vehicle=`` takes presets, files and mappings. Moves every score.
    v2  aarb-gym 0.3: the production sensors gain the front lane camera (lateral offset and heading to the lane,
        15 frames/s, 100 ms late): ``sensors="production"`` observes 17 entries (v1: 15) and LQG keeps the lane
        hands off. Full-state envs are unchanged (their numbers are v1's); runs of v1 load and drive v2.
        aarb-gym 0.4: ``nonlinear`` is integrated by the exponential integrator (``integrator="rk4"`` gives 0.3's
        numbers); the linear fidelities are unchanged.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from aarb_env.envs.views import FleetViews
from aarb_env.episode.config import OBSERVATION_BOUND, make_config
from aarb_env.episode.episodes import scenario_option
from aarb_env.episode.fleet import Fleet
from aarb_env.episode.lazy import LazySignals

HISTORY_SIGNALS = {
    "time_s": "time", "roll_rad": "roll", "yaw_rate_radps": "yaw_rate", "yaw_rate_ref_radps": "yaw_rate_ref",
    "roll_torque_nm": "roll_torque", "lateral_deviation_m": "lateral_deviation", "heading_rad": "heading",
    "steering_wheel_angle_rad": "steering_wheel_angle",
}
"""What the renderer plots (its key: the signal's name)."""


def _scalar_info(info: dict | None, car: int = 0) -> dict:
    """One car's info: floats instead of arrays (``signals`` stays lazy where it is)."""
    if info is None:
        return {}

    def one(value):
        if isinstance(value, LazySignals):
            return LazySignals(lambda: {k: float(v[car]) for k, v in value.items()})
        if isinstance(value, dict):
            return {k: float(v[car]) for k, v in value.items()}
        return float(value[car])

    return LazySignals(lambda: {key: one(value) for key, value in info.items()})


class AARBEnv(FleetViews, gym.Env):
    """One car; see the module docstring. Build it with ``gymnasium.make("AARB/<Scenario>-v1", **kwargs)``."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, render_mode: str | None = None, **kwargs):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}; allowed: {self.metadata['render_modes']} or None")
        self.config = make_config(**kwargs)
        self.fleet = Fleet(self.config, 1)
        self.render_mode = render_mode
        size = len(self.fleet.observation_names)
        self.observation_space = spaces.Box(-OBSERVATION_BOUND, OBSERVATION_BOUND, (size,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self._history: dict[str, list] | None = None
        self._renderer = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """``options={"scenario": name or Scenario}`` drives that scenario this episode (the vehicle and
        the later episodes stay those of the seed)."""
        super().reset(seed=seed)
        self.fleet.reset_cars([0], [self.np_random], scenario_option(options))
        obs = self.fleet.add_noise(self.fleet.observe(), [self.np_random])
        self._history = {key: [] for key in HISTORY_SIGNALS} if self.render_mode else None
        self._record()
        scenario = self.fleet.scenarios[0]
        info = {"scenario": scenario.name, "duration_s": scenario.duration_s,
                "reference_cost": float(self.fleet.reference_cost[0])}
        return obs[0].astype(np.float32), info

    def step(self, action):
        if self.fleet.scenarios[0] is None:
            raise RuntimeError("call reset() before step()")
        obs, reward, terminated, truncated, info = self.fleet.step(action, info=self.config.info_signals)
        obs = self.fleet.add_noise(obs, [self.np_random])
        self._record()
        return obs[0].astype(np.float32), float(reward[0]), bool(terminated[0]), bool(truncated[0]), _scalar_info(info)

    def _record(self) -> None:
        if self._history is None:
            return
        values = self.fleet.sim.signals(tuple(HISTORY_SIGNALS.values()))[0]
        for key, value in zip(HISTORY_SIGNALS, values):
            self._history[key].append(value)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode; make the env with render_mode='rgb_array'")
            return None
        from aarb_env.envs.render import FrameRenderer

        if self._renderer is None:
            self._renderer = FrameRenderer(self.fleet.vehicle(0).track_m,
                                           max_roll_torque_nm=float(self.fleet.max_torque[0]))
        frame = {key: np.asarray(values) for key, values in self._history.items()}
        road = self.fleet.sim.signals(("road_fl", "road_fr"))[0]
        frame.update(road_left_m=float(road[0]), road_right_m=float(road[1]), scenario=self.fleet.scenarios[0].name,
                     driver=self.config.driver, fidelity=self.config.fidelity,
                     speed_mps=self.fleet.vehicle(0).speed_mps)
        return self._renderer.draw(frame)

    def close(self):
        self._renderer = None
