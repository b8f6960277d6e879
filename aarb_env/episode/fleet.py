"""N cars driving AARB episodes, composed of the episode logic's parts: the simulator (physics), the
episode source (vehicles, scenarios, normalisers), the observation model, the cost model and the
termination check. The scalar env is a fleet of one, the vector env a fleet of N: the same code path
gives the same numbers.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from aarb_env.episode import termination
from aarb_env.episode.config import OBSERVATION_BOUND, EnvConfig
from aarb_env.episode.episodes import EpisodeSource, simulator_for, vehicle_for
from aarb_env.episode.lazy import LazySignals
from aarb_env.episode.normaliser import passive_costs
from aarb_env.episode.observation import ObservationModel
from aarb_env.episode.rewards import TERMS, CostModel
from aarb_env.kernel import linear as kernel
from aarb_env.physics.simulator import DIVERGENCE_BOUND
from aarb_env.physics.vehicle import VehicleParams


class Fleet:
    """N cars driving AARB episodes; every array has the car as its first axis."""

    def __init__(self, config: EnvConfig, num_cars: int):
        """``num_cars`` cars of the config's vehicle (a randomised config draws each car's vehicle per episode
        around it, ``EpisodeSource``)."""
        self.config, self.num_cars = config, int(num_cars)
        self.dt = 1.0 / config.control_hz
        self.params = vehicle_for(config)
        self.sim = simulator_for(config, self.params, self.num_cars)
        self.cost = CostModel(config.weights, self.dt, self.params.actuator.max_roll_torque_nm, config.gamma)
        self.termination_penalty = self.cost.termination_penalty
        self.observation = ObservationModel(config, self.num_cars, self.dt)
        self.observation_names, self.observation_scales = self.observation.names, self.observation.scales
        self.episodes = EpisodeSource(config, self.num_cars, self.params, partial(passive_costs, config, self.params))
        needed = (("yaw_rate", "yaw_rate_ref", "roll_torque") + termination.SIGNALS + self.observation.signals
                  + self.cost.signals)
        self._read = tuple(dict.fromkeys(needed))
        self._col = {name: i for i, name in enumerate(self._read)}
        self.observation.bind(self._col)
        self._logic = self._kernel_logic()
        n = self.num_cars
        self.max_torque = np.full(n, self.params.actuator.max_roll_torque_nm)
        self.previous_action = np.zeros(n)
        self.previous_torque = np.zeros(n)
        self.yaw_rate_error_integral = np.zeros(n)
        self.reference_cost = np.ones(n)
        self.episode_cost = np.zeros(n)
        self.scenarios = [None] * n

    def _kernel_logic(self) -> tuple:
        """The episode logic's constants as the compiled step takes them (``aarb_env.kernel.linear``)."""
        col = self._col
        derived = {"yaw_rate_error": kernel.SOURCE_YAW_RATE_ERROR, "roll_torque_rate": kernel.SOURCE_ROLL_TORQUE_RATE,
                   "yaw_rate_error_integral": kernel.SOURCE_YAW_RATE_ERROR_INTEGRAL,
                   "previous_action": kernel.SOURCE_PREVIOUS_ACTION}
        source = lambda name: derived[name] if name in derived else col[name]
        constants = {"dt": self.dt, "r_min": self.cost.r_min, "termination_penalty": self.termination_penalty,
                     "roll_limit_rad": termination.ROLL_LIMIT_RAD, "lane_limit_m": termination.LANE_LIMIT_M,
                     "observation_bound": OBSERVATION_BOUND, "divergence_bound": DIVERGENCE_BOUND}
        return (np.array([constants[n] for n in kernel.LOGIC_CONSTANTS], dtype=np.float64),
                np.array([col[n] for n in kernel.LOGIC_COLUMNS], dtype=np.int64),
                np.array([source(TERMS[n].signal) for n in self.cost.names], dtype=np.int64),
                np.ascontiguousarray(self.cost.weights, dtype=np.float64),
                np.ascontiguousarray(self.cost.scales, dtype=np.float64),
                np.array([source(n) for n in self.config.observation], dtype=np.int64),
                np.ascontiguousarray(1.0 / self.observation.raw_scales))

    # --- episodes ---------------------------------------------------------------------------------------

    def reset_cars(self, cars: list[int], rngs: list[np.random.Generator], scenario=None) -> None:
        """New episodes for ``cars``, drawn from their generators (``EpisodeSource``); observation noise,
        drawn from the car's generator itself, does not shift the episodes. ``scenario`` (a name or a
        ``Scenario``) replaces the drawn scenario of these episodes."""
        draws = self.episodes.next(cars, rngs, scenario)
        scenarios = [draw.scenario for draw in draws]
        idx = np.asarray(cars)
        if self.episodes.randomized:
            self.sim.reset(scenarios, cars, vehicles=[d.params for d in draws], drivers=[d.driver for d in draws])
            self.max_torque[idx] = [d.params.actuator.max_roll_torque_nm for d in draws]
        else:
            self.sim.reset(scenarios, cars)
        for car, scenario in zip(cars, scenarios):
            self.scenarios[car] = scenario
        self.previous_action[idx] = self.previous_torque[idx] = 0.0
        self.yaw_rate_error_integral[idx] = 0.0
        self.episode_cost[idx] = 0.0
        self.reference_cost[idx] = [draw.reference_cost for draw in draws]
        vehicles = [self.sim.vehicle(car) for car in cars]
        speeds, tracks = [p.speed_mps for p in vehicles], [p.track_m for p in vehicles]
        self.observation.load_preview(cars, scenarios, speeds, tracks, self.sim.capacity)
        self.observation.start_sensors(cars, np.array(speeds), np.array(tracks))

    @property
    def signals_read(self) -> tuple[str, ...]:
        """The signals the episode logic reads each step (reward, termination, observation), in its order."""
        return self._read

    def vehicle(self, car: int) -> VehicleParams:
        """The car's vehicle this episode (``params`` unless the fleet is randomised)."""
        return self.sim.vehicle(car)

    # --- stepping ---------------------------------------------------------------------------------------

    def _action_array(self, actions) -> np.ndarray:
        """The actions as (N,) float64 (a wrong shape raises; the values are checked where they are used)."""
        raw = np.asarray(actions)
        if raw.dtype.kind not in "biuf":
            shown = np.array2string(raw, threshold=8, separator=", ").replace("\n", "")
            raise ValueError(f"action must be real numbers, got {shown} (dtype {raw.dtype}); allowed: floats in "
                             f"[-1, 1], shape ({self.num_cars}, 1) (or (1,) per env)")
        a = raw.astype(np.float64, copy=False)
        if a.size != self.num_cars:
            raise ValueError(f"action must have shape ({self.num_cars}, 1) (or (1,) per env), got {np.shape(actions)}")
        return a.reshape(self.num_cars)

    def check_actions(self, actions) -> np.ndarray:
        """The actions as (N,) float64 in [-1, 1] (clipped); a wrong shape or a NaN/inf raises."""
        a = self._action_array(actions)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite (NaN/inf given): {a.tolist()}; allowed: [-1, 1], "
                             "out-of-range values are clipped")
        return np.clip(a, -1.0, 1.0)

    def step(self, actions, info: bool):
        """One control period for every car: (obs, reward, terminated, truncated, info arrays)."""
        if self.config.backend == "numba":
            return self._compiled_step(actions, info)
        return self._reference_step(actions, info)

    def _compiled_step(self, actions, info: bool):
        """``_reference_step`` as one compiled loop over the cars (``aarb_env.kernel.linear``)."""
        action = self._action_array(actions)
        sim, n = self.sim, self.num_cars
        readout = sim.readout_map(self._read)
        constants, columns, term_sources, weights, scales, observation_sources, inverse_scales = self._logic
        observation = self.observation
        logic = (constants, columns, term_sources, weights, scales, observation_sources, inverse_scales,
                 observation.preview_heights, self.config.preview_s > 0)
        fleet = (self.previous_action, self.previous_torque, self.yaw_rate_error_integral, self.reference_cost,
                 self.episode_cost)
        obs = np.empty((n, len(self.observation.raw_names)))
        reward, cost, target = np.empty(n), np.empty(n), np.empty(n)
        terminated, truncated = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        term_cost = np.empty((n, len(self.cost.names)))
        parts = np.empty((n, readout[0].shape[2]))
        out = (obs, reward, terminated, truncated, cost, term_cost, target, parts)
        if sim.stepper.linear:
            stepped = kernel.step_linear(action, self.max_torque, sim.kernel_arrays(), sim.kernel_model(),
                                         readout, logic, fleet, out)
        else:
            stepped = kernel.step_nonlinear(action, self.max_torque, sim.kernel_arrays(), sim.kernel_model(),
                                            sim.kernel_plants(), readout, logic, fleet, out)
        if not stepped:
            self.check_actions(action)  # raises, naming the bad value
        if not info:
            return obs, reward, terminated, truncated, None
        if self.episodes.randomized:  # a car's map changes at its reset, maybe before the info is read: keep the moment
            moment = sim.moment(target=target)
            snapshot = lambda: sim.signals_at(moment, sim.signal_names)
        else:  # the fleet's one map, applied to the parts vectors the step wrote
            snapshot = lambda: parts @ sim.readout_map(sim.signal_names)[0][0].T
        return obs, reward, terminated, truncated, self._info(cost, term_cost, terminated, snapshot)

    def _info(self, cost, term_cost, terminated, snapshot) -> LazySignals:
        """The step's info arrays, computed at the first read of the info (``LazySignals``), ``signals`` at the
        first read of its own; ``snapshot()`` gives every signal of the step, (N, len(signal_names))."""
        sim, names, penalty = self.sim, self.cost.names, self.termination_penalty
        integral, reference = self.yaw_rate_error_integral.copy(), self.reference_cost.copy()

        def signals() -> dict:
            values = dict(zip(sim.signal_names, snapshot().T))
            values["yaw_rate_error"] = values["yaw_rate"] - values["yaw_rate_ref"]
            values["yaw_rate_error_integral"] = integral
            return values

        def fill() -> dict:
            term_rewards = -term_cost / reference[:, None]
            return {"rewards": {name: term_rewards[:, i] for i, name in enumerate(names)},
                    "signals": LazySignals(signals), "cost": cost, "reference_cost": reference,
                    "termination_penalty": np.where(terminated, penalty / reference, 0.0)}

        return LazySignals(fill)

    def _reference_step(self, actions, info: bool):
        """The numpy reference of a step (the compiled one does the same arithmetic)."""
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
        derived = {"yaw_rate_error": yaw_rate_error, "roll_torque_rate": torque_rate}
        cost, term_cost, diverged = self.cost.step_cost(lambda s: derived[s] if s in derived else y[:, col[s]],
                                                        self.sim.diverged)
        terminated = termination.terminated(y[:, col["roll"]], y[:, col["lateral_deviation"]], diverged)
        truncated = self.sim.time_up & ~terminated
        self.episode_cost += cost
        reward = -cost + np.where(terminated, self.termination_penalty, 0.0)
        reward = reward / self.reference_cost
        observation = self.observation.observe(y, self._derived(yaw_rate_error), self.sim.step_index)
        if not info:
            return observation, reward, terminated, truncated, None
        term_rewards = -term_cost / self.reference_cost[:, None]
        extras = {
            "rewards": {n: term_rewards[:, i] for i, n in enumerate(self.cost.names)},
            "signals": dict(zip(self.sim.signal_names, self.sim.snapshot().T)),
            "cost": cost, "reference_cost": self.reference_cost.copy(),
            "termination_penalty": np.where(terminated, self.termination_penalty / self.reference_cost, 0.0),
        }
        extras["signals"]["yaw_rate_error"] = yaw_rate_error
        extras["signals"]["yaw_rate_error_integral"] = self.yaw_rate_error_integral.copy()
        return observation, reward, terminated, truncated, extras

    def _derived(self, yaw_rate_error: np.ndarray) -> dict[str, np.ndarray]:
        return {"yaw_rate_error": yaw_rate_error, "yaw_rate_error_integral": self.yaw_rate_error_integral,
                "previous_action": self.previous_action}

    def observe(self) -> np.ndarray:
        """The raw observation of every car now (before ``add_noise``), shape (N, len(observation.raw_names)),
        float64 in nominal scales."""
        y = self.sim.signals(self._read)
        yaw_rate_error = y[:, self._col["yaw_rate"]] - y[:, self._col["yaw_rate_ref"]]
        return self.observation.observe(y, self._derived(yaw_rate_error), self.sim.step_index)

    def add_noise(self, obs: np.ndarray, rngs: list[np.random.Generator], cars=None) -> np.ndarray:
        """What the policy observes of ``obs`` (rows of ``cars``, default all; one generator each): the
        sensor noise added, or the production sensors' measurements (``ObservationModel.add_noise``)."""
        return self.observation.add_noise(obs, rngs, cars)
