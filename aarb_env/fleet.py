"""The episode logic of the AARB environments, batched over N cars: action scaling, observation, reward,
termination and per-car episodes. The scalar env is a fleet of one, the vector env a fleet of N: the same
code path gives the same numbers.
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace

import numpy as np

from aarb_env import roads
from aarb_env.config import OBSERVATION_BOUND, OBSERVATION_SCALES, PREVIEW_POINTS, PREVIEW_SCALE_M, EnvConfig
from aarb_env.driver import Driver
from aarb_env.rewards import TERMS
from aarb_env.scenarios import make_scenario
from aarb_env.simulator import Simulator
from aarb_env.vehicle import KMH, VehicleParams, preset

ROLL_LIMIT_RAD = np.deg2rad(10.0)
"""Body roll beyond which an episode ends (rollover risk) [rad]."""
LANE_LIMIT_M = 1.5
"""Lateral deviation from the lane centre beyond which an episode ends (lane departure) [m]."""
TERM_BOUNDS = {
    "steering_wheel_torque": 10.0, "roll": ROLL_LIMIT_RAD, "yaw_rate_error": np.deg2rad(10.0),
    "lateral_deviation": LANE_LIMIT_M, "heading": np.deg2rad(5.0), "roll_torque": 1.0, "roll_torque_rate": 2.0,
}
"""Magnitudes that bound r_min, the worst step reward: SI units, except roll_torque as a fraction of the
maximum torque and roll_torque_rate as full swings (2 x max torque) per control period."""

REFERENCE_BLOCK = 8
"""Episodes drawn ahead per car when rewards are normalised by the passive car's cost (fewer for
large fleets: about a thousand episodes are priced per batch)."""

_DERIVED = ("yaw_rate_error", "yaw_rate_error_integral", "previous_action", "roll_torque_rate")


def vehicle_for(config: EnvConfig, rng: np.random.Generator | None = None) -> VehicleParams:
    """The episode's vehicle: the preset at the configured speed and torque, randomised if asked."""
    params = preset(config.vehicle, config.setup)
    speed_kmh, max_torque = config.speed_kmh, config.max_roll_torque or params.actuator.max_roll_torque_nm
    changes = {}
    r = config.randomize
    if rng is not None and r:
        draw = {key: float(rng.uniform(*bounds)) for key, bounds in sorted(r.items())}
        if "mass_scale" in draw:
            changes["mass_kg"] = params.mass_kg * draw["mass_scale"]
        speed_kmh = draw.get("speed_kmh", speed_kmh)
        max_torque = draw.get("max_roll_torque_nm", max_torque)
        steering = {}
        if "steering_friction_nm" in draw:
            steering["friction_torque_nm"] = draw["steering_friction_nm"]
        if "eps_assist_gain" in draw:
            steering["assist_gain"] = draw["eps_assist_gain"]
        if steering:
            changes["steering"] = replace(params.steering, **steering)
        if "bump_steer_scale" in draw:
            kc = params.kinematics
            changes["kinematics"] = replace(
                kc, bump_steer_rad_per_m=tuple(draw["bump_steer_scale"] * s for s in kc.bump_steer_rad_per_m))
    changes["speed_mps"] = speed_kmh * KMH
    changes["actuator"] = replace(params.actuator, max_roll_torque_nm=max_torque)
    return params.with_changes(**changes)


def preview_names(config: EnvConfig) -> tuple[str, ...]:
    """Names of the road-preview entries that follow the configured observation (none without preview)."""
    if config.preview_s <= 0:
        return ()
    return tuple(f"preview_{side}_{j}" for side in roads.SIDES for j in range(PREVIEW_POINTS))


def observation_names(config: EnvConfig) -> tuple[str, ...]:
    """The names of the observation's entries, in order (what ``Fleet.observation_names`` holds)."""
    return tuple(config.observation) + preview_names(config)


class Fleet:
    """N cars driving AARB episodes; every array has the car as its first axis."""

    def __init__(self, config: EnvConfig, num_cars: int = 1, params: VehicleParams | None = None):
        self.config, self.num_cars = config, int(num_cars)
        self.dt = 1.0 / config.control_hz
        self.substeps = max(1, int(round(self.dt / 0.001)))  # physics substeps of about 1 ms
        self.driver = Driver(config.driver, reaction_delay_s=config.driver_delay_s)
        self.weights = config.weights
        self._term_names = tuple(self.weights)
        self._term_weights = np.array([self.weights[n] for n in self._term_names])
        self._term_scales = np.array([TERMS[n].scale for n in self._term_names])
        self.params = vehicle_for(config) if params is None else params
        self.sim = self._simulator(self.params, self.num_cars)
        self.observation_names = tuple(config.observation) + self._preview_names()
        self.observation_scales = np.array([OBSERVATION_SCALES[n] for n in config.observation]
                                           + [PREVIEW_SCALE_M] * (len(self.observation_names) - len(config.observation)))
        sim_signals = [n for n in config.observation if n not in _DERIVED]
        reward_signals = [TERMS[n].signal for n in self._term_names if n not in ("yaw_rate_error", "roll_torque_rate")]
        needed = ["roll", "lateral_deviation", "yaw_rate", "yaw_rate_ref", "roll_torque"] + sim_signals + reward_signals
        self.signal_names = self.sim.signal_names
        self._read = tuple(dict.fromkeys(needed))
        self._col = {name: i for i, name in enumerate(self._read)}
        self._obs_from_signals = [i for i, n in enumerate(config.observation) if n in self._col]
        self._obs_signal_cols = [self._col[config.observation[i]] for i in self._obs_from_signals]
        self._obs_derived = [(i, n) for i, n in enumerate(config.observation) if n not in self._col]
        self._inverse_scales = 1.0 / self.observation_scales
        self._r_min = -self.dt * float(np.sum(self._term_weights * (self._bounds() / self._term_scales) ** 2))
        self.termination_penalty = self._r_min / (1.0 - config.gamma)
        n = self.num_cars
        self.max_torque = np.full(n, self.params.actuator.max_roll_torque_nm)
        self.previous_action = np.zeros(n)
        self.previous_torque = np.zeros(n)
        self.yaw_rate_error_integral = np.zeros(n)
        self.reference_cost = np.ones(n)
        self.episode_cost = np.zeros(n)
        self._preview = np.zeros((n, 1, 2 * PREVIEW_POINTS))
        self.scenarios = [None] * n
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._queues = [deque() for _ in range(n)]

    # --- construction helpers ---------------------------------------------------------------------------

    def _simulator(self, params: VehicleParams, num_cars: int) -> Simulator:
        return Simulator(params, fidelity=self.config.fidelity, driver=self.driver, control_period_s=self.dt,
                         substeps=self.substeps, num_cars=num_cars)

    def _preview_names(self) -> tuple[str, ...]:
        return preview_names(self.config)

    def _bounds(self) -> np.ndarray:
        bounds = dict(TERM_BOUNDS)
        bounds["roll_torque"] *= self.params.actuator.max_roll_torque_nm
        bounds["roll_torque_rate"] *= self.params.actuator.max_roll_torque_nm / self.dt
        return np.array([bounds[n] for n in self._term_names])

    @property
    def randomized(self) -> bool:
        return bool(self.config.randomize)

    # --- episodes ---------------------------------------------------------------------------------------

    def reset_cars(self, cars: list[int], rngs: list[np.random.Generator]) -> None:
        """New episodes for ``cars``. Episode j of a car is drawn from the j-th generator spawned from its
        generator (vehicle first, then scenario), so draws ahead of time change nothing, and observation
        noise, drawn from the car's generator itself, does not shift the episodes."""
        for car, rng in zip(cars, rngs):
            if self._rngs[car] is not rng:
                self._rngs[car] = rng
                self._queues[car].clear()
        episodes = [self._next_episode(car) for car in cars]
        if self.randomized:
            if self.num_cars != 1:
                raise ValueError("randomize needs a fleet of one car per vehicle (the scalar env)")
            self.params = episodes[0][0]
            self.sim = self._simulator(self.params, 1)
            self.max_torque[:] = self.params.actuator.max_roll_torque_nm
        scenarios = [scenario for _, scenario, _ in episodes]
        self.sim.reset(scenarios, cars)
        for car, scenario in zip(cars, scenarios):
            self.scenarios[car] = scenario
        idx = np.asarray(cars)
        self.previous_action[idx] = self.previous_torque[idx] = 0.0
        self.yaw_rate_error_integral[idx] = 0.0
        self.episode_cost[idx] = 0.0
        self.reference_cost[idx] = [cost for _, _, cost in episodes]
        if self.config.preview_s > 0:
            self._load_preview(cars, scenarios)

    def _draw(self, car: int) -> tuple[VehicleParams, object]:
        child = self._rngs[car].spawn(1)[0]
        params = vehicle_for(self.config, child) if self.randomized else self.params
        return params, make_scenario(self.config.scenario, child)

    def _next_episode(self, car: int) -> tuple[VehicleParams, object, float]:
        """(vehicle, scenario, reference cost) of the car's next episode."""
        if not self.config.normalized:
            return (*self._draw(car), 1.0)
        if not self._queues[car]:
            self._refill()
        return self._queues[car].popleft()

    def _refill(self) -> None:
        """Draw the next episodes of every car ahead (REFERENCE_BLOCK each) and price them all with one
        batched passive run: the normaliser costs a fraction of a step per episode, not an episode.

        The normaliser of an episode is its passive cost plus ``normalize_floor`` times its duration.
        Why the floor: the passive cost spans six decades over ``mixed`` (in the loop: ~3e-4 for a small
        bump, ~10 for a bank or a corner), so dividing by it alone amplifies the easy episodes' cost - and
        with it the torque and torque-rate price of the exploration noise, which does not shrink with the
        road - hundreds of times: the noise of those episodes then dominates the policy gradient. A floor
        of about the cost of a modest constant torque bounds that amplification and leaves the episodes
        whose passive cost is large (what there is to gain) normalised as before. It changes the training
        signal only: ``info["cost"]`` stays the raw quadratic cost."""
        block = 1 if self.randomized else max(1, min(REFERENCE_BLOCK, 1024 // self.num_cars))
        drawn = []
        for car in range(self.num_cars):
            if self._rngs[car] is None:
                continue
            while len(self._queues[car]) + sum(1 for c, *_ in drawn if c == car) < block:
                drawn.append((car, *self._draw(car)))
        for params in {id(p): p for _, p, _ in drawn}.values():
            group = [(car, scenario) for car, p, scenario in drawn if p is params]
            costs = self._passive_costs([scenario for _, scenario in group], params)
            costs = costs + self.config.normalize_floor * np.array([s.duration_s for _, s in group])
            for (car, scenario), cost in zip(group, costs):
                self._queues[car].append((params, scenario, float(cost)))

    def _load_preview(self, cars, scenarios) -> None:
        steps = self.sim.capacity
        if self._preview.shape[1] < steps:
            grown = np.zeros((self.num_cars, steps, 2 * PREVIEW_POINTS))
            grown[:, :self._preview.shape[1]] = self._preview
            self._preview = grown
        speed = self.params.speed_mps
        distances = speed * self.config.preview_s * np.arange(1, PREVIEW_POINTS + 1) / PREVIEW_POINTS
        x_front = speed * self.dt * np.arange(steps)
        for car, scenario in zip(cars, scenarios):
            heights = roads.preview(scenario.road, x_front, distances, self.params.track_m)  # (steps, 2, P)
            self._preview[car] = heights.reshape(steps, 2 * PREVIEW_POINTS)

    def _passive_costs(self, scenarios, params: VehicleParams) -> np.ndarray:
        """The passive car's (zero torque) raw cost of each episode: the normaliser of its rewards. On the
        nonlinear fidelity the passive car runs on ``full`` (its small-signal twin), 50 times faster."""
        fidelity = "full" if self.config.fidelity == "nonlinear" else self.config.fidelity
        reference = Fleet(replace(self.config, normalize=False, randomize={}, fidelity=fidelity), len(scenarios),
                          params)
        reference.sim.reset(scenarios)
        total = np.zeros(len(scenarios))
        alive = np.ones(len(scenarios), dtype=bool)
        zero = np.zeros((len(scenarios), 1))
        while alive.any():
            _, reward, terminated, truncated, _ = reference.step(zero, info=False)
            total += np.where(alive, -reward, 0.0)
            alive &= ~(terminated | truncated)
        return np.maximum(total, 1e-9)

    # --- stepping ---------------------------------------------------------------------------------------

    def check_actions(self, actions) -> np.ndarray:
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_cars, -1)
        if a.shape[1] != 1:
            raise ValueError(f"action must have shape ({self.num_cars}, 1) (or (1,) per env), got {np.shape(actions)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite (NaN/inf given): {a[:, 0].tolist()}; allowed: [-1, 1], "
                             "out-of-range values are clipped")
        return np.clip(a[:, 0], -1.0, 1.0)

    def step(self, actions, info: bool = True):
        """One control period for every car: (obs, reward, terminated, truncated, info arrays)."""
        action = self.check_actions(actions)
        torque = action * self.max_torque
        torque_rate = (torque - self.previous_torque) / self.dt
        self.sim.step(torque)
        if info:
            self.sim.snapshot()  # every signal once; the reads below are slices of it
        y = self.sim.signals(self._read)
        col = self._col
        yaw_rate_error = y[:, col["yaw_rate"]] - y[:, col["yaw_rate_ref"]]
        self.yaw_rate_error_integral += yaw_rate_error * self.dt
        self.previous_action, self.previous_torque = action, torque
        values = {"yaw_rate_error": yaw_rate_error, "roll_torque_rate": torque_rate}
        terms = np.stack([values[n] if n in values else y[:, col[TERMS[n].signal]] for n in self._term_names], axis=1)
        term_cost = self.dt * self._term_weights * (terms / self._term_scales) ** 2
        cost = term_cost.sum(axis=1)
        diverged = self.sim.diverged | ~np.isfinite(cost)
        terminated = (diverged | (np.abs(y[:, col["roll"]]) > ROLL_LIMIT_RAD)
                      | (np.abs(y[:, col["lateral_deviation"]]) > LANE_LIMIT_M))
        truncated = self.sim.time_up & ~terminated
        cost = np.where(diverged, -self._r_min, cost)
        self.episode_cost += cost
        reward = -cost + np.where(terminated, self.termination_penalty, 0.0)
        reward = reward / self.reference_cost
        observation = self.observe(y, values)
        if not info:
            return observation, reward, terminated, truncated, None
        term_rewards = -term_cost / self.reference_cost[:, None]
        extras = {
            "rewards": {n: term_rewards[:, i] for i, n in enumerate(self._term_names)},
            "signals": dict(zip(self.signal_names, self.sim.snapshot().T)),
            "cost": cost, "reference_cost": self.reference_cost.copy(),
            "termination_penalty": np.where(terminated, self.termination_penalty / self.reference_cost, 0.0),
        }
        extras["signals"]["yaw_rate_error"] = yaw_rate_error
        extras["signals"]["yaw_rate_error_integral"] = self.yaw_rate_error_integral.copy()
        return observation, reward, terminated, truncated, extras

    def observe(self, y: np.ndarray | None = None, values: dict | None = None) -> np.ndarray:
        """The observation of every car, shape (N, len(observation_names)), float64 in nominal scales."""
        if y is None:
            y = self.sim.signals(self._read)
            values = {"yaw_rate_error": y[:, self._col["yaw_rate"]] - y[:, self._col["yaw_rate_ref"]]}
        obs = np.empty((self.num_cars, len(self.observation_names)))
        obs[:, self._obs_from_signals] = y[:, self._obs_signal_cols]
        derived = {**values, "yaw_rate_error_integral": self.yaw_rate_error_integral,
                   "previous_action": self.previous_action}
        for position, name in self._obs_derived:
            obs[:, position] = derived[name]
        if self.config.preview_s > 0:
            k = np.minimum(self.sim.step_index, self._preview.shape[1] - 1)
            obs[:, len(self.config.observation):] = self._preview[np.arange(self.num_cars), k]
        obs *= self._inverse_scales
        np.clip(obs, -OBSERVATION_BOUND, OBSERVATION_BOUND, out=obs)
        if not np.isfinite(obs.sum()):
            np.nan_to_num(obs, nan=0.0, copy=False)
        return obs

    def add_noise(self, obs: np.ndarray, rngs: list[np.random.Generator]) -> np.ndarray:
        if self.config.sensor_noise <= 0 or len(rngs) == 0:
            return obs
        noise = np.stack([rng.standard_normal(obs.shape[1]) for rng in rngs])
        return obs + self.config.sensor_noise * noise
