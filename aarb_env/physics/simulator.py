"""The stepping core: N cars on their scenarios, stepped together with the roll-torque command.

Fidelities (one code path for one car or many):
- ``design``: the reduced 8-state roll-yaw model (thesis eq. 2.44) - what the controllers are designed on.
- ``full``: the 16-state model with unsprung masses (eq. 2.41) plus the roll moment of the lateral
  tyre forces about the roll axis (CoG height above the roll axis).
- ``nonlinear``: ``full`` with magic-formula tyres fed by the wheel loads (eqs. 2.2, 2.4), the rack
  friction's full Dahl law (stuck, then sliding at its Coulomb level) and the actuator's first-order
  lag, rate limit and saturation.
All include the steering system, the driver and the lane kinematics (``aarb_env.physics.assembly``).

Linear fidelities step exactly (zero-order hold), the nonlinear one with fixed-step RK4 at the physics
substep: ``aarb_env.physics.steppers`` holds one stepper per fidelity.

The driver's path layer runs at the control rate, ``reaction_delay_s`` late (a delay line of its
steering-wheel target); its arm acts without delay inside the continuous model.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from aarb_env.kernel.linear import linear_response
from aarb_env.physics.car_model import CarModel, car_model
from aarb_env.physics.driver import Driver, make_driver
from aarb_env.physics.fidelities import FIDELITIES
from aarb_env.physics.plant import TYRE_INPUTS, UNITS
from aarb_env.physics.scenarios import Scenario, exogenous_signals
from aarb_env.physics.steppers import INTEGRATORS, LinearTransition
from aarb_env.physics.vehicle import WHEELS, VehicleParams

DIVERGENCE_BOUND = 1e6
"""A state entry of larger magnitude (in its SI unit: m, rad, m/s, rad/s, N m) than this, or not finite, is a
diverged simulation: no car's state comes near it (the episode ends at 10 deg of roll or 1.5 m off the lane
first), but an explicit integrator made unstable (RK4 on a stiff rack friction, ``aarb_env.kernel.nonlinear``)
grows past
it within a step or two, before its cost would overflow."""

EXTRA_SIGNALS = (("roll_torque", "roll_torque_command", "yaw_rate_ref", "time")
                 + tuple(f"wheel_load_{w}" for w in WHEELS))
"""Signals beside the assembled model's outputs: applied and commanded bar torque [N m], yaw-rate
reference [rad/s], time [s], and the wheel loads (static + change) [N]."""


PASSIVE_PATHS = 256
"""Hands-off lanes of the nonlinear fidelity kept per simulator (one per hand-torque profile and length)."""

UNIT_LANES_KEPT = 4096
"""Hands-off lanes of the linear fidelities kept for 1 N m, by (what the car model is built from, torque profile,
length), shared by every simulator: a randomised car's normaliser and its own episode compute it once. The key
holds the model's parameters, not the model: a lane kept does not keep alive the matrices of a model that the model
cache (``car_model.MODELS_KEPT``) has dropped."""
_UNIT_LANES: dict = {}


def unit_lanes_kept() -> tuple[int, int]:
    """(lanes, bytes) the hands-off lanes' cache holds now (at most UNIT_LANES_KEPT lanes): what a long run's
    memory grows by as it fills."""
    return len(_UNIT_LANES), sum(np.asarray(lane).nbytes for lane in _UNIT_LANES.values())


EPISODE_INPUTS = 32
"""Episodes whose exogenous inputs a simulator keeps (a scenario driven again loads at once: the thesis's
scenarios in evaluation; ``mixed`` draws a new one every time)."""


class SimulationError(ValueError):
    """Bad input to the simulator (names the value and what is allowed)."""


@dataclass(frozen=True)
class Moment:
    """The cars at one step, what their signals are computed from: state (N, n), applied and commanded bar
    torque [N m], the driver's target [rad], the exogenous inputs (N, n_exo), the yaw-rate reference
    [rad/s] and the time [s]."""

    state: np.ndarray
    roll_torque: np.ndarray
    command: np.ndarray
    target: np.ndarray
    exo: np.ndarray
    yaw_rate_ref: np.ndarray
    time_s: np.ndarray


@dataclass(frozen=True)
class Episode:
    """One car's loaded episode, what the clairvoyant optimum plans with: outputs at step k are
    y = output_map @ [z, torque, target, exogenous[k] (, tyre forces)], the driver's path layer gives
    target = driver_gain @ z + driver_curvature_gain * curvature_ahead[k], ``delay_steps`` periods late."""

    num_steps: int
    exogenous: np.ndarray
    """(K + 1, n_exo) the exogenous inputs at each control step (``Simulator.exo_names``)."""
    yaw_rate_ref: np.ndarray
    """(K + 1,) the yaw-rate reference [rad/s]."""
    curvature_ahead: np.ndarray
    """(K + 1,) the lane curvature at the driver's preview point [1/m]."""
    output_map: np.ndarray
    driver_gain: np.ndarray
    """(n,) the path layer's target angle per state [rad per state unit]."""
    driver_curvature_gain: float
    """Target angle per previewed curvature [rad m]."""
    delay_steps: int
    driver_in_loop: bool
    linear: LinearTransition | None
    """The episode as a linear discrete system (linear fidelities; None on ``nonlinear``)."""


def nonzero_columns(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The True columns of each row of a boolean matrix (rows, columns), in order: (columns (rows, width) padded
    with 0, count (rows,)), width the largest count."""
    counts = mask.sum(axis=1)
    columns = np.zeros((mask.shape[0], max(1, int(counts.max(initial=0)))), dtype=np.int64)
    for r in range(mask.shape[0]):
        columns[r, :counts[r]] = np.flatnonzero(mask[r])
    return columns, counts.astype(np.int64)


def covers(columns: np.ndarray, counts: np.ndarray, maps: np.ndarray) -> bool:
    """True if every nonzero entry of ``maps`` (models, rows, parts) lies in its row's listed columns."""
    outside = maps != 0.0
    for r in range(columns.shape[0]):
        outside[:, r, columns[r, :counts[r]]] = False
    return not outside.any()


class Simulator:
    """``num_cars`` cars with one fidelity, driver mode and timing; each drives its own scenario, with the
    vehicle the simulator was built with or, per car, one given at reset (``reset(..., vehicles=...)``).

    Signals are read by name with ``signal(name)`` (shape ``(num_cars,)``, SI units, see ``units``)."""

    def __init__(self, params: VehicleParams, fidelity: str = "design", driver: str | Driver = "in_loop",
                 control_period_s: float = 0.01, substeps: int = 10, num_cars: int = 1,
                 integrator: str = "exponential"):
        if fidelity not in FIDELITIES:
            raise SimulationError(f"unknown fidelity {fidelity!r}; allowed: {list(FIDELITIES)}")
        if integrator not in INTEGRATORS:
            raise SimulationError(f"integrator = {integrator!r}; allowed: {list(INTEGRATORS)}")
        if not (np.isfinite(control_period_s) and 1e-4 <= control_period_s <= 0.1):
            raise SimulationError(f"control_period_s = {control_period_s!r} is out of range; allowed [0.0001, 0.1] s")
        if not (isinstance(substeps, (int, np.integer)) and 1 <= substeps <= 1000):
            raise SimulationError(f"substeps = {substeps!r}; allowed an integer in [1, 1000]")
        if not (isinstance(num_cars, (int, np.integer)) and num_cars >= 1):
            raise SimulationError(f"num_cars = {num_cars!r}; allowed an integer >= 1")
        if not isinstance(params, VehicleParams):
            raise SimulationError(f"params must be a VehicleParams, got {type(params).__name__}")
        self.params, self.fidelity, self.driver = params, fidelity, make_driver(driver)
        self.dt, self.substeps, self.num_cars = float(control_period_s), int(substeps), int(num_cars)
        self.h = self.dt / self.substeps
        self.integrator = integrator
        """How the nonlinear fidelity is integrated (``steppers.INTEGRATORS``); the linear ones step exactly."""
        self.nominal = car_model(params, fidelity, self.driver, self.dt, self.substeps, integrator)
        """The model of the vehicle the simulator was built with (every car's, unless ``reset`` gives others)."""
        self.stepper = self.nominal.stepper
        self.state_names = self.nominal.state_names
        self.output_names = self.nominal.output_names
        self.exo_names = self.nominal.exo_names
        self.compiled_transition = False
        """Whether ``transition`` runs the compiled plant (the nonlinear clairvoyant's lab, numba backend)."""
        self.units = {**{n: UNITS.get(n, "") for n in self.output_names}, "steering_wheel_angle": "rad",
                      "steering_wheel_rate": "rad/s", "steering_friction_torque": "N m", "lateral_deviation": "m",
                      "heading": "rad", "steering_wheel_torque": "N m", "road_wheel_angle": "rad",
                      "front_steer_angle": "rad", "kingpin_moment": "N m",
                      "roll_torque": "N m", "roll_torque_command": "N m", "yaw_rate_ref": "rad/s", "time": "s",
                      **{f"wheel_load_{w}": "N" for w in WHEELS},
                      **{name: UNITS.get(name, "") for name in self.exo_names},
                      "prescribed_hand_torque": "N m", "lane_curvature": "1/m"}
        self.signal_names = self.output_names + EXTRA_SIGNALS + self.exo_names
        self._signal_index = {name: i for i, name in enumerate(self.signal_names)}
        self._load_change_rows = [self.output_names.index(f"wheel_load_change_{w}") for w in WHEELS]
        self._cars = np.arange(num_cars)
        self._models: list[CarModel] = [self.nominal]
        self.model_of_car = np.zeros(num_cars, dtype=np.int64)
        """Each car's row in the per-model arrays: all 0 with one vehicle, the car itself with one per car."""
        self._stacks: dict = {}
        """Per-model arrays by key, (rows, ...), one row per model (``_stack``)."""
        self._kernel_views: dict = {}
        """What ``kernel_model`` and ``readout_map`` return, built once per layout of the per-model arrays."""
        self._plans: dict = {}
        self._snapshot = None
        self._lanes_from_passive_path = True
        self._passive_paths: dict = {}
        self._episode_inputs: dict = {}
        self._allocate(1)

    # --- vehicles ----------------------------------------------------------------------------------------

    def model(self, car: int) -> CarModel:
        """The car's model: its vehicle, driver, matrices and path layer."""
        return self._models[int(self.model_of_car[car])]

    def vehicle(self, car: int) -> VehicleParams:
        """The car's vehicle (at its speed and torque limit)."""
        return self.model(car).params

    def _set_models(self, cars: list[int], models: list[CarModel]) -> None:
        """Give ``cars`` their own models; the first that differs from the nominal one makes every car's
        model its own row of the per-model arrays."""
        if all(m is self.nominal for m in (*self._models, *models)):
            return  # every car keeps the nominal vehicle
        if len(self._models) != self.num_cars:
            self._models = [self.nominal] * self.num_cars
            self.model_of_car = np.arange(self.num_cars, dtype=np.int64)
            self._stacks, self._kernel_views = {}, {}
        for car, model in zip(cars, models):
            self._models[car] = model
        for _key, (build, rows) in self._stacks.items():
            for car in cars:
                rows[car] = build(self._models[car])
        for key, view in list(self._kernel_views.items()):  # a readout's columns must cover the new maps' entries
            if key[0] == "readout" and not covers(view[1], view[2], view[0][cars]):
                del self._kernel_views[key]
        delay = max(m.delay_steps for m in models)
        if delay > self._delay_line.shape[1]:
            grown = np.zeros((self.num_cars, delay))
            grown[:, :self._delay_line.shape[1]] = self._delay_line
            self._delay_line = grown

    def _stack(self, key, build) -> np.ndarray:
        """``build(model)`` of every model as one array (rows, ...), kept up to date at each reset."""
        if key not in self._stacks:
            self._stacks[key] = (build, np.ascontiguousarray(np.stack([np.asarray(build(m)) for m in self._models])))
        return self._stacks[key][1]

    def _per_car_rows(self, key, build) -> np.ndarray:
        """Each car's row of a per-model array, (N, ...): the rows are the cars' own (no copy) with a model per
        car."""
        rows = self._stack(key, build)
        return rows if len(self._models) == self.num_cars else rows[self.model_of_car]

    def _groups(self):
        """(model, cars) for each model in use: one group with one vehicle, else one per car."""
        if len(self._models) == 1:
            return [(self._models[0], self._cars)]
        return [(m, np.array([car])) for car, m in enumerate(self._models)]

    # --- episodes ----------------------------------------------------------------------------------------

    def _allocate(self, steps: int) -> None:
        n, N = len(self.state_names), self.num_cars
        self.state = np.zeros((N, n))
        self.step_index = np.zeros(N, dtype=np.int64)
        self.num_steps = np.zeros(N, dtype=np.int64)
        self.diverged = np.zeros(N, dtype=bool)
        self.roll_torque = np.zeros(N)
        self.roll_torque_command = np.zeros(N)
        self._inputs = np.zeros(self.stepper.inputs_shape(N, steps))
        self._exo = np.zeros((N, steps + 1, len(self.exo_names)))
        self._yaw_rate_ref = np.zeros((N, steps + 1))
        self._curvature_ahead = np.zeros((N, steps + 1))
        self._delay_line = np.zeros((N, max([m.delay_steps for m in self._models] + [1])))
        self.scenarios: list[Scenario | None] = [None] * N
        self._passive_yaw_rate: list[np.ndarray | None] = [None] * N

    def reset(self, scenarios: Scenario | Sequence[Scenario], cars: Sequence[int] | None = None,
              passive_yaw_rates: Sequence[np.ndarray | None] | None = None,
              vehicles: Sequence[VehicleParams] | None = None, drivers: Sequence[Driver] | None = None) -> None:
        """Start new episodes: one scenario for all cars, or one per car in ``cars`` (default: all).

        ``passive_yaw_rates`` gives the hands-off lanes of scenarios with a prescribed hand torque (one array
        per car, from another simulator's ``passive_yaw_rate``: a linear twin then drives the same lane as
        the nonlinear car); by default they are computed on this simulator. ``vehicles`` and ``drivers``
        (one per car, the driver's mode that of the simulator) give these cars their own vehicle and driver;
        by default they keep theirs."""
        cars = list(range(self.num_cars)) if cars is None else [int(c) for c in cars]
        if isinstance(scenarios, Scenario):
            scenarios = [scenarios] * len(cars)
        if len(scenarios) != len(cars):
            raise SimulationError(f"{len(scenarios)} scenarios for {len(cars)} cars")
        for scenario in scenarios:
            if not isinstance(scenario, Scenario):
                raise SimulationError(f"expected a Scenario, got {type(scenario).__name__}")
        if vehicles is not None or drivers is not None:
            self._set_models(cars, self._models_for(cars, vehicles, drivers))
        steps = [int(round(s.duration_s / self.dt)) for s in scenarios]
        if max(steps) + 1 > self.capacity:
            if len(cars) != self.num_cars and any(s is not None for s in self.scenarios):
                self._grow(max(steps))
            else:
                self._allocate(max(steps))
        models = [self.model(car) for car in cars]
        passive = (self._passive_yaw_rates(scenarios, steps, models) if passive_yaw_rates is None
                   else list(passive_yaw_rates))
        if len(passive) != len(cars):
            raise SimulationError(f"{len(passive)} passive yaw-rate arrays for {len(cars)} cars")
        for car, scenario, n_steps, yaw_rate in zip(cars, scenarios, steps, passive):
            self._load_episode(car, scenario, n_steps, yaw_rate)
            self._passive_yaw_rate[car] = yaw_rate

    def _models_for(self, cars: list[int], vehicles, drivers) -> list[CarModel]:
        vehicles = [self.vehicle(car) for car in cars] if vehicles is None else list(vehicles)
        drivers = [self.model(car).driver for car in cars] if drivers is None else list(drivers)
        if len(vehicles) != len(cars) or len(drivers) != len(cars):
            raise SimulationError(f"{len(vehicles)} vehicles and {len(drivers)} drivers for {len(cars)} cars")
        for params, driver in zip(vehicles, drivers):
            if not isinstance(params, VehicleParams):
                raise SimulationError(f"vehicles must be VehicleParams, got {type(params).__name__}")
            if not isinstance(driver, Driver) or driver.mode != self.driver.mode:
                raise SimulationError(f"drivers must be Drivers in the {self.driver.mode!r} mode, got {driver!r}")
        return [car_model(p, self.fidelity, d, self.dt, self.substeps, self.integrator)
                for p, d in zip(vehicles, drivers)]

    def passive_yaw_rate(self, car: int) -> np.ndarray | None:
        """The yaw rate [rad/s] per control step of the passive path that defines the car's hands-off lane
        (None where the lane is the scenario's own)."""
        return self._passive_yaw_rate[car]

    def _passive_yaw_rates(self, scenarios: Sequence[Scenario], steps: Sequence[int], models: list) -> list:
        """Hands off, a scenario's prescribed hand torque defines the lane: the path of the passive car (this
        fidelity, its vehicle, zero bar torque, flat road) under that torque (thesis 5.3.2: the
        driver-out-of-the-loop corner is driven with 1 N m of steering torque). Its yaw rate [rad/s] at every
        control step, one array per scenario (None where the lane is the scenario's own).

        The linear fidelities' path is linear in the torque: it is computed once per vehicle and torque
        profile for 1 N m and scaled (cached; ``mixed`` draws the amplitude per episode). The nonlinear
        one's is not (the friction breaks away): it is simulated for each torque profile (the last
        PASSIVE_PATHS kept). The paths missing are simulated together, one car each."""
        wanted = [i for i, s in enumerate(scenarios) if not self.driver.in_loop and s.hand_torque is not None]
        out = [None] * len(scenarios)
        if not wanted or not self._lanes_from_passive_path:
            return out
        linear = self.stepper.linear
        cache = _UNIT_LANES if linear else self._passive_paths
        kept = UNIT_LANES_KEPT if linear else PASSIVE_PATHS
        keys, model_of = {}, {}
        for i in wanted:
            torque = scenarios[i].hand_torque
            keys[i] = (self._model_key(models[i]), replace(torque, torque_nm=1.0) if linear else torque, steps[i])
            model_of[keys[i]] = models[i]
        missing = list(dict.fromkeys(key for key in keys.values() if key not in cache))
        if missing:
            cache.update(zip(missing, self._simulate_passive([(model_of[key], *key[1:]) for key in missing])))
            while len(cache) > kept:
                cache.pop(next(iter(cache)))
        for i, key in keys.items():
            out[i] = scenarios[i].hand_torque.torque_nm * cache[key] if linear else cache[key]
        return out

    def _model_key(self, model: CarModel) -> tuple:
        """What a car model is built from (``car_model``'s arguments), as a cache key: equal for a model built
        again after the model cache dropped it, and not keeping the model (its matrices) alive."""
        return model.params, model.driver, model.fidelity, self.dt, self.substeps, self.integrator

    def _simulate_passive(self, paths: list[tuple]) -> list[np.ndarray]:
        """Yaw rate [rad/s] per control step of the passive car hands off, for each (model, hand-torque
        profile, steps)."""
        models = [m for m, _, _ in paths]
        helper = Simulator(self.params, self.fidelity, self.driver, self.dt, self.substeps, num_cars=len(paths),
                           integrator=self.integrator)
        helper._lanes_from_passive_path = False  # its lane is irrelevant: hands off, nothing steers by it
        helper._set_models(list(range(len(paths))), models)
        helper.reset([Scenario("passive", hand_torque=t, duration_s=n * self.dt) for _, t, n in paths])
        steps = [n for _, _, n in paths]
        if self.stepper.linear:  # exact and compiled: the same recursion as stepping the helper
            n_states, n_exo = len(self.state_names), len(self.exo_names)
            out = []
            for row, (model, _, n) in enumerate(paths):
                yaw_row = model.output_map[self.output_names.index("yaw_rate")]
                yaw_rate = np.empty(n + 1)
                linear_response(model.stepper.Phi, helper._inputs[row], np.ascontiguousarray(yaw_row[:n_states]),
                                np.ascontiguousarray(yaw_row[n_states + 2:n_states + 2 + n_exo]), helper._exo[row],
                                yaw_rate)
                out.append(yaw_rate)
            return out
        # the nonlinear plant by the compiled transition (equal to the numpy reference to ~1e-12), the cars of
        # each vehicle together; the yaw rate is a state
        yaw = self.state_names.index("yaw_rate")
        yaw_rate = np.zeros((len(paths), max(steps) + 1))
        for model, cars in helper._groups():
            z, torque, zero = np.zeros((len(cars), len(self.state_names))), np.zeros(len(cars)), np.zeros(len(cars))
            for k in range(yaw_rate.shape[1]):
                yaw_rate[cars, k] = z[:, yaw]
                inputs_k = helper._inputs[cars, min(k, helper.capacity - 1)]
                with np.errstate(invalid="ignore", over="ignore"):
                    z, torque = model.stepper.transition(z, torque, zero, zero, inputs_k, compiled=True)
        return [yaw_rate[row, :n + 1] for row, n in enumerate(steps)]

    def _grow(self, steps: int) -> None:
        extra = steps + 1 - self.capacity
        pad = lambda a: np.concatenate([a, np.zeros(a.shape[:1] + (extra,) + a.shape[2:])], axis=1)
        self._inputs = pad(self._inputs)
        self._exo = pad(self._exo)
        self._yaw_rate_ref, self._curvature_ahead = pad(self._yaw_rate_ref), pad(self._curvature_ahead)

    def _load_episode(self, car: int, scenario: Scenario, n_steps: int, passive_yaw_rate: np.ndarray | None) -> None:
        model = self.model(car)
        key = (self._model_key(model), scenario, n_steps,
               None if passive_yaw_rate is None else passive_yaw_rate.tobytes())
        inputs = self._episode_inputs.pop(key, None)
        if inputs is None:
            inputs = self._exogenous_inputs(model, scenario, n_steps, passive_yaw_rate)
        self._episode_inputs[key] = inputs  # the newest last; the oldest leaves first
        while len(self._episode_inputs) > EPISODE_INPUTS:
            self._episode_inputs.pop(next(iter(self._episode_inputs)))
        exo_fine, yaw_rate_ref, ahead = inputs
        end = n_steps + 1
        model.stepper.fill(self._inputs[car], exo_fine)
        self._exo[car] = 0.0
        self._exo[car, :end] = exo_fine[:, 0]
        self._yaw_rate_ref[car, :end] = yaw_rate_ref
        self._curvature_ahead[car, :end] = ahead
        self.state[car] = 0.0
        self.step_index[car], self.num_steps[car] = 0, n_steps
        self.diverged[car] = False
        self.roll_torque[car] = self.roll_torque_command[car] = 0.0
        self._delay_line[car] = 0.0
        self.scenarios[car] = scenario
        self._snapshot = None

    def _exogenous_inputs(self, model: CarModel, scenario: Scenario, n_steps: int,
                          passive_yaw_rate: np.ndarray | None) -> tuple:
        """An episode's exogenous inputs per control step and substep (K + 1, substeps, n_exo), its yaw-rate
        reference [rad/s] and the lane curvature at the driver's preview point [1/m] per control step."""
        p, speed = model.params, model.speed_mps
        t_fine = np.arange((n_steps + 1) * self.substeps) * self.h
        signals = exogenous_signals(scenario, p, speed, t_fine)
        x_cog = speed * t_fine - p.cog_to_front_axle_m
        if self.driver.in_loop:
            signals["prescribed_hand_torque"] = np.zeros_like(t_fine)
            curvature = scenario.lane_curvature(x_cog)
            ahead = scenario.lane_curvature(x_cog + model.driver.preview_distance_m(speed))
            yaw_rate_ref = scenario.yaw_rate_scale * speed * curvature
        elif passive_yaw_rate is not None:  # the lane is the passive car's path, scaled (thesis fig. 5.33)
            coarse = np.arange(n_steps + 1) * self.dt
            curvature = scenario.yaw_rate_scale * np.interp(t_fine, coarse, passive_yaw_rate) / speed
            ahead = np.zeros_like(t_fine)
            yaw_rate_ref = speed * curvature
        else:
            curvature = ahead = yaw_rate_ref = np.zeros_like(t_fine)
        signals["lane_curvature"] = curvature
        exo_fine = np.stack([signals[name] for name in self.exo_names], axis=-1).reshape(
            n_steps + 1, self.substeps, len(self.exo_names))
        return exo_fine, yaw_rate_ref[::self.substeps].copy(), ahead[::self.substeps].copy()

    # --- stepping ----------------------------------------------------------------------------------------

    def episode(self, car: int) -> Episode:
        """One car's loaded episode (see ``Episode``)."""
        n_steps, model = int(self.num_steps[car]), self.model(car)
        return Episode(
            num_steps=n_steps, exogenous=self._exo[car, :n_steps + 1],
            yaw_rate_ref=self._yaw_rate_ref[car, :n_steps + 1],
            curvature_ahead=self._curvature_ahead[car, :n_steps + 1],
            output_map=model.output_map, driver_gain=model.driver_gain,
            driver_curvature_gain=model.driver_curvature_gain, delay_steps=model.delay_steps,
            driver_in_loop=self.driver.in_loop,
            linear=model.stepper.transition_of(self._inputs[car, :n_steps + 1]))

    def kernel_arrays(self) -> tuple:
        """The per-car arrays the compiled step (``aarb_env.kernel.linear``) reads and advances in place, in its
        order."""
        self._snapshot = None
        return (self.state, self.roll_torque, self.roll_torque_command, self.step_index, self.num_steps, self.diverged,
                self._delay_line, self._inputs, self._exo, self._yaw_rate_ref, self._curvature_ahead)

    def kernel_model(self) -> tuple:
        """The models as the compiled step takes them: per-model rows of the driver's path layer (and, on the
        linear fidelities, of the transition matrices), the driver mode, and each car's row."""
        if "model" not in self._kernel_views:
            self._kernel_views["model"] = self._kernel_model()
        return self._kernel_views["model"]

    def _kernel_model(self) -> tuple:
        driver = (self._stack("driver_gain", lambda m: m.driver_gain),
                  self._stack("curvature_gain", lambda m: m.driver_curvature_gain),
                  self._stack("delay_steps", lambda m: np.int64(m.delay_steps)), bool(self.driver.in_loop),
                  self.model_of_car)
        if not self.stepper.linear:
            return driver
        return (self._stack("Phi", lambda m: m.stepper.Phi), self._stack("Gamma", lambda m: m.stepper.Gamma)) + driver

    def kernel_plants(self):
        """The nonlinear plants' constants per model (``kernel_nonlinear.NonlinearConstants``), a numba list."""
        if "plants" not in self._stacks:
            from numba.typed import List  # numba only for the compiled path

            self._stacks["plants"] = (lambda m: m.stepper.kernel_constants(),
                                      List([m.stepper.kernel_constants() for m in self._models]))
        return self._stacks["plants"][1]

    def readout_map(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The named signals as one linear map per model of the extended parts vector of a car
        (``CarModel.readout_map``), transposed: (models, len(names), parts); with the parts each signal reads
        in any model (columns (len(names), width) and their count (len(names),), ``nonzero_columns``): most
        signals are one state, and the compiled step reads only those entries."""
        key = ("readout", tuple(names))
        if key not in self._kernel_views:
            maps = self._stack(key, lambda m: np.ascontiguousarray(m.readout_map(key[1], self.signal_names).T))
            self._kernel_views[key] = (maps, *nonzero_columns(np.any(maps != 0.0, axis=0)))
        return self._kernel_views[key]

    def driver_buffer(self, car: int) -> np.ndarray:
        """The driver's pending targets, oldest first: entry 0 is applied at this step, the newest
        (computed from the state now) joins at the end (``delay_steps`` entries)."""
        d = self.model(car).delay_steps
        if d == 0:
            return np.zeros(0)
        k = int(self.step_index[car])
        return self._delay_line[car, (k + np.arange(d)) % d].copy()

    @property
    def capacity(self) -> int:
        """Number of control steps (plus one) the episode arrays hold."""
        return self._exo.shape[1]

    @property
    def time_up(self) -> np.ndarray:
        """True for cars whose scenario has run its full duration."""
        return self.step_index >= self.num_steps

    def step(self, roll_torque_nm) -> None:
        """Advance every car by one control period with the commanded bar torque T_arb [N m], shape (N,)."""
        command = np.asarray(roll_torque_nm, dtype=float).reshape(-1)
        if command.shape != (self.num_cars,):
            raise SimulationError(f"roll_torque_nm must have shape ({self.num_cars},), got {np.shape(roll_torque_nm)}")
        if not np.all(np.isfinite(command)):
            raise SimulationError(f"roll_torque_nm must be finite, got {command.tolist()}")
        k = np.minimum(self.step_index, self.capacity - 1)
        target = self._driver_target(k)
        self.roll_torque_command = command
        with np.errstate(invalid="ignore", over="ignore"):  # divergence is reported below, not warned
            if len(self._models) == 1:
                self.state, self.roll_torque = self._models[0].stepper.advance(
                    self.state, self.roll_torque, command, target, self._inputs[self._cars, k])
            else:
                self.state, self.roll_torque = self._advance_per_car(command, target, k)
        self.step_index = self.step_index + 1
        self._snapshot = None
        with np.errstate(invalid="ignore", over="ignore"):
            bad = ~(np.abs(self.state).max(axis=1) < DIVERGENCE_BOUND)  # NaN compares False: diverged
        self.diverged |= bad

    def _advance_per_car(self, command, target, k):
        """One period of cars with their own vehicles: the linear fidelities in one product over the cars'
        matrices, the nonlinear one car by car."""
        inputs_k = self._inputs[self._cars, k]
        if self.stepper.linear:
            Phi = self._per_car_rows("Phi", lambda m: m.stepper.Phi)
            Gamma = self._per_car_rows("Gamma", lambda m: m.stepper.Gamma)
            controls = np.stack([command, target], axis=1)
            state = (np.einsum("ij,ikj->ik", self.state, Phi) + np.einsum("ij,ikj->ik", controls, Gamma) + inputs_k)
            return state, command.copy()
        state, torque = np.empty_like(self.state), np.empty_like(self.roll_torque)
        for model, cars in self._groups():
            state[cars], torque[cars] = model.stepper.advance(self.state[cars], self.roll_torque[cars], command[cars],
                                                              target[cars], inputs_k[cars])
        return state, torque

    def _path_terms(self, k: np.ndarray) -> np.ndarray:
        """The path layer's target now [rad] for every car: driver_gain @ state + curvature_gain * ahead."""
        ahead = self._curvature_ahead[self._cars, k]
        if len(self._models) == 1:
            return self.state @ self._models[0].driver_gain + self._models[0].driver_curvature_gain * ahead
        gain = self._per_car_rows("driver_gain", lambda m: m.driver_gain)
        curvature_gain = self._per_car_rows("curvature_gain", lambda m: m.driver_curvature_gain)
        return np.einsum("ij,ij->i", self.state, gain) + curvature_gain * ahead

    def _delays(self) -> np.ndarray:
        """Each car's reaction delay in control periods."""
        return self._per_car_rows("delay_steps", lambda m: np.int64(m.delay_steps))

    def _driver_target(self, k: np.ndarray) -> np.ndarray:
        """The path layer's steering-wheel target, each car's ``delay_steps`` control periods late."""
        if not self.driver.in_loop:
            return np.zeros(self.num_cars)
        now = self._path_terms(k)
        delays = self._delays()
        late = now.copy()
        delayed = delays > 0
        if delayed.any():
            cars = self._cars[delayed]
            slot = k[delayed] % delays[delayed]
            late[delayed] = self._delay_line[cars, slot]
            self._delay_line[cars, slot] = now[delayed]
        return late

    def transition(self, z: np.ndarray, torque: np.ndarray, command: np.ndarray, target: np.ndarray,
                   k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One control period of the nonlinear fidelity from given states, a pure function
        (``NonlinearStepper.transition``) of cars 0..len(z)-1, which must share one vehicle: state z (N, n)
        and applied bar torque [N m] (N,) after the period."""
        if self.stepper.linear:
            raise SimulationError(f"transition() is the nonlinear fidelity's; this simulator is {self.fidelity!r}")
        cars = np.arange(len(z))
        if len({id(self.model(car)) for car in cars}) != 1:
            raise SimulationError("transition() needs cars of one vehicle")
        return self.model(0).stepper.transition(z, torque, command, target, self._inputs[cars, k],
                                                compiled=self.compiled_transition)

    # --- signals -----------------------------------------------------------------------------------------

    def _current_target(self, k: np.ndarray) -> np.ndarray:
        """The target the arm pulls towards over the coming period (signals are read at its start)."""
        if not self.driver.in_loop:
            return np.zeros(self.num_cars)
        now = self._path_terms(k)
        delays = self._delays()
        delayed = delays > 0
        if delayed.any():
            now[delayed] = self._delay_line[self._cars[delayed], k[delayed] % delays[delayed]]
        return now

    def snapshot(self) -> np.ndarray:
        """Every signal now, shape (num_cars, len(signal_names)), SI units; computed once per step."""
        if self._snapshot is None:
            self._snapshot = self._compute(self._plan(self.signal_names))
        return self._snapshot

    def signals(self, names: Sequence[str]) -> np.ndarray:
        """The named signals now, shape (num_cars, len(names)), SI units (``units[name]``)."""
        plan = self._plan(names)
        if self._snapshot is not None:
            return self._snapshot[:, plan["columns"]]
        return self._compute(plan)

    def _plan(self, names: Sequence[str]) -> dict:
        """How to compute the named signals: the rows of the output map they need, and where they go."""
        key = tuple(names)
        plan = self._plans.get(key)
        if plan is None:
            unknown = [n for n in key if n not in self._signal_index]
            if unknown:
                raise SimulationError(f"unknown signal(s) {unknown}; known: {list(self.signal_names)}")
            columns = np.array([self._signal_index[n] for n in key], dtype=np.int64)
            n_out = len(self.output_names)
            is_output = columns < n_out
            only_outputs = bool(is_output.all())
            rows = columns if only_outputs else np.union1d(columns[is_output], self._load_change_rows)
            plan = self._plans[key] = {
                "key": key, "columns": columns, "only_outputs": only_outputs, "is_output": is_output, "rows": rows,
                "output_positions": np.searchsorted(rows, columns[is_output]) if not only_outputs else None,
                "load_positions": np.searchsorted(rows, self._load_change_rows) if not only_outputs else None,
                "extra_positions": columns[~is_output] - n_out,
            }
        return plan

    def moment(self, copy: bool = True, target: np.ndarray | None = None) -> Moment:
        """What the signals of this step are computed from (copied: ``signals_at`` may read them later);
        ``target``: the driver's current target [rad] where the caller has it."""
        k = np.minimum(self.step_index, self.capacity - 1)
        own = np.copy if copy else (lambda a: a)
        return Moment(own(self.state), own(self.roll_torque), own(self.roll_torque_command),
                      self._current_target(k) if target is None else target, self._exo[self._cars, k],
                      self._yaw_rate_ref[self._cars, k], self.step_index * self.dt)

    def signals_at(self, moment: Moment, names: Sequence[str]) -> np.ndarray:
        """The named signals at a ``moment`` of this simulator, shape (num_cars, len(names)), SI units."""
        return self._compute(self._plan(names), moment)

    def _compute(self, plan: dict, moment: Moment | None = None) -> np.ndarray:
        """Model outputs as one product [state, controls, exogenous (, tyre forces and moments)] @ map; then the
        extras."""
        m = self.moment(copy=False) if moment is None else moment
        rows = plan["rows"]
        output_map = self._stack(("map", plan["key"]), lambda model: np.ascontiguousarray(model.output_map[rows].T))
        if len(self._models) == 1:
            tyres = self._models[0].stepper.output_parts(m.state, m.roll_torque, m.target, m.exo)
            y = np.concatenate([m.state, m.roll_torque[:, None], m.target[:, None], m.exo, *tyres], axis=1) \
                @ output_map[0]
            static_loads = self._models[0].static_loads
        else:
            tyres = [np.empty((self.num_cars, 0))]
            if not self.stepper.linear:
                tyres = [np.empty((self.num_cars, len(TYRE_INPUTS)))]
                for model, cars in self._groups():
                    tyres[0][cars] = model.stepper.output_parts(m.state[cars], m.roll_torque[cars], m.target[cars],
                                                                m.exo[cars])[0]
            parts = np.concatenate([m.state, m.roll_torque[:, None], m.target[:, None], m.exo, *tyres], axis=1)
            y = np.einsum("ip,ipr->ir", parts, output_map if len(self._models) == self.num_cars
                          else output_map[self.model_of_car])
            static_loads = self._per_car_rows("static_loads", lambda model: model.static_loads)
        if plan["only_outputs"]:
            return y
        loads = static_loads + y[:, plan["load_positions"]]
        extras = np.concatenate([m.roll_torque[:, None], m.command[:, None], m.yaw_rate_ref[:, None],
                                 m.time_s[:, None], loads, m.exo], axis=1)
        out = np.empty((self.num_cars, plan["columns"].size))
        out[:, plan["is_output"]] = y[:, plan["output_positions"]]
        out[:, ~plan["is_output"]] = extras[:, plan["extra_positions"]]
        return out

    def signal(self, name: str) -> np.ndarray:
        """One named signal now, shape (num_cars,), SI units (``units[name]``)."""
        return self.signals((name,))[:, 0]
