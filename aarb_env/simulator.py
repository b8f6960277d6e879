"""The stepping core: N cars on their scenarios, stepped together with the roll-torque command.

Fidelities (one code path for one car or many):
- ``design``: the reduced 8-state roll-yaw model (thesis eq. 2.44) - what the controllers are designed on.
- ``full``: the 16-state model with unsprung masses (eq. 2.41) plus the roll moment of the lateral
  tyre forces about the roll axis (CoG height above the roll axis).
- ``nonlinear``: ``full`` with magic-formula tyres fed by the wheel loads (eqs. 2.2, 2.4), the rack
  friction's full Dahl law (stuck, then sliding at its Coulomb level) and the actuator's first-order
  lag, rate limit and saturation.
All include the steering system, the driver and the lane kinematics (``aarb_env.assembly``).

Linear fidelities step exactly (zero-order hold), the nonlinear one with fixed-step RK4 at the physics
substep: ``aarb_env.steppers`` holds one stepper per fidelity.

The driver's path layer runs at the control rate, ``reaction_delay_s`` late (a delay line of its
steering-wheel target); its arm acts without delay inside the continuous model.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from aarb_env import assembly
from aarb_env.driver import Driver, make_driver
from aarb_env.linear import Signals
from aarb_env.plant import UNITS
from aarb_env.scenarios import Scenario, exogenous_signals
from aarb_env.steppers import STEPPERS, LinearTransition
from aarb_env.tyres import static_wheel_loads
from aarb_env.vehicle import WHEELS, VehicleParams

FIDELITIES = ("design", "full", "nonlinear")

EXTRA_SIGNALS = ("roll_torque", "roll_torque_command", "yaw_rate_ref", "time") + tuple(f"wheel_load_{w}" for w in WHEELS)
"""Signals beside the assembled model's outputs: applied and commanded bar torque [N m], yaw-rate
reference [rad/s], time [s], and the wheel loads (static + change) [N]."""


PASSIVE_PATHS = 256
"""Hands-off lanes of the nonlinear fidelity kept per simulator (one per hand-torque profile and length)."""


EPISODE_INPUTS = 32
"""Episodes whose exogenous inputs a simulator keeps (a scenario driven again loads at once: the thesis's
scenarios in evaluation; ``mixed`` draws a new one every time)."""


class SimulationError(ValueError):
    """Bad input to the simulator (names the value and what is allowed)."""


FIDELITY_MODELS = {
    "design": {"full": False, "roll_moment_of_lateral_force": False, "linear_tyres": True},
    "full": {"full": True, "roll_moment_of_lateral_force": True, "linear_tyres": True},
    "nonlinear": {"full": True, "roll_moment_of_lateral_force": True, "linear_tyres": False},
}
"""What each fidelity assembles (``assembly.vehicle_system``); ``steppers.STEPPERS`` says how it steps."""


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
    linear: "LinearTransition | None"
    """The episode as a linear discrete system (linear fidelities; None on ``nonlinear``)."""


class Simulator:
    """``num_cars`` cars with the same vehicle, fidelity, driver and timing; each drives its own scenario.

    Signals are read by name with ``signal(name)`` (shape ``(num_cars,)``, SI units, see ``units``)."""

    def __init__(self, params: VehicleParams, fidelity: str = "design", driver: "str | Driver" = "in_loop",
                 control_period_s: float = 0.01, substeps: int = 10, num_cars: int = 1):
        if fidelity not in FIDELITIES:
            raise SimulationError(f"unknown fidelity {fidelity!r}; allowed: {list(FIDELITIES)}")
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
        self.speed_mps = params.speed_mps
        self.delay_steps = int(round(self.driver.reaction_delay_s / self.dt)) if self.driver.in_loop else 0
        model = FIDELITY_MODELS[fidelity]
        sys = assembly.vehicle_system(params, params.speed_mps, model["full"], self.driver,
                                      roll_moment_of_lateral_force=model["roll_moment_of_lateral_force"],
                                      linear_tyres=model["linear_tyres"])
        self.system = sys
        """The assembled continuous system (``assembly.vehicle_system``)."""
        self.state_names = tuple(sys.state_labels)
        self.output_names = tuple(sys.output_labels)
        self.exo_names = assembly.exogenous_inputs(model["full"])
        self.stepper = STEPPERS[fidelity](sys, params, self.dt, self.substeps, len(self.exo_names))
        self.driver_gain, self.driver_curvature_gain = self._path_layer(params)
        self._output_index = {name: i for i, name in enumerate(self.output_names)}
        self._plans: dict = {}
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
        # outputs = [state, roll_torque, driver_target, exogenous (, tyre forces)] @ _output_map.T
        self._output_map = np.hstack([sys.C, sys.D])
        self._load_change_rows = [self._output_index[f"wheel_load_change_{w}"] for w in WHEELS]
        self._cars = np.arange(num_cars)
        self._snapshot = None
        self._static_loads = static_wheel_loads(params)
        self._lanes_from_passive_path = True
        self._unit_passive_paths: dict = {}
        self._passive_paths: dict = {}
        self._episode_inputs: dict = {}
        self._kernel_model = None
        self._allocate(1)

    def _path_layer(self, params: VehicleParams) -> tuple[np.ndarray, float]:
        """The driver's path layer as gains: target = driver_gain @ state + curvature_gain * curvature ahead."""
        names = self.state_names
        if not self.driver.in_loop:
            return np.zeros(len(names)), 0.0
        sig = Signals(names + ("curvature_ahead",), ())
        target = self.driver.target_angle(params, params.speed_mps, sig("lateral_deviation"), sig("heading"),
                                          sig("curvature_ahead"))
        return target.X[0, :-1], float(target.X[0, -1])

    # --- episodes ----------------------------------------------------------------------------------------

    def _allocate(self, steps: int) -> None:
        n, N = len(self.state_names), self.num_cars
        self.state = np.zeros((N, n))
        self.step_index = np.zeros(N, dtype=np.int64)
        self.num_steps = np.zeros(N, dtype=np.int64)
        self.diverged = np.zeros(N, dtype=bool)
        self.roll_torque = np.zeros(N)
        self.roll_torque_command = np.zeros(N)
        self.stepper.allocate(N, steps)
        self._exo = np.zeros((N, steps + 1, len(self.exo_names)))
        self._yaw_rate_ref = np.zeros((N, steps + 1))
        self._curvature_ahead = np.zeros((N, steps + 1))
        self._delay_line = np.zeros((N, max(self.delay_steps, 1)))
        self.scenarios: list[Scenario | None] = [None] * N
        self._passive_yaw_rate: list[np.ndarray | None] = [None] * N

    def reset(self, scenarios: "Scenario | Sequence[Scenario]", cars: Sequence[int] | None = None,
              passive_yaw_rates: "Sequence[np.ndarray | None] | None" = None) -> None:
        """Start new episodes: one scenario for all cars, or one per car in ``cars`` (default: all).

        ``passive_yaw_rates`` gives the hands-off lanes of scenarios with a prescribed hand torque (one array
        per car, from another simulator's ``passive_yaw_rate``: a linear twin then drives the same lane as
        the nonlinear car); by default they are computed on this simulator."""
        cars = list(range(self.num_cars)) if cars is None else [int(c) for c in cars]
        if isinstance(scenarios, Scenario):
            scenarios = [scenarios] * len(cars)
        if len(scenarios) != len(cars):
            raise SimulationError(f"{len(scenarios)} scenarios for {len(cars)} cars")
        for scenario in scenarios:
            if not isinstance(scenario, Scenario):
                raise SimulationError(f"expected a Scenario, got {type(scenario).__name__}")
        steps = [int(round(s.duration_s / self.dt)) for s in scenarios]
        if max(steps) + 1 > self.capacity:
            if len(cars) != self.num_cars and any(s is not None for s in self.scenarios):
                self._grow(max(steps))
            else:
                self._allocate(max(steps))
        passive = self._passive_yaw_rates(scenarios, steps) if passive_yaw_rates is None else list(passive_yaw_rates)
        if len(passive) != len(cars):
            raise SimulationError(f"{len(passive)} passive yaw-rate arrays for {len(cars)} cars")
        for car, scenario, n_steps, yaw_rate in zip(cars, scenarios, steps, passive):
            self._load_episode(car, scenario, n_steps, yaw_rate)
            self._passive_yaw_rate[car] = yaw_rate

    def passive_yaw_rate(self, car: int) -> np.ndarray | None:
        """The yaw rate [rad/s] per control step of the passive path that defines the car's hands-off lane
        (None where the lane is the scenario's own)."""
        return self._passive_yaw_rate[car]

    def _passive_yaw_rates(self, scenarios: Sequence[Scenario], steps: Sequence[int]) -> list:
        """Hands off, a scenario's prescribed hand torque defines the lane: the path of the passive car (this
        fidelity, zero bar torque, flat road) under that torque (thesis 5.3.2: the driver-out-of-the-loop
        corner is driven with 1 N m of steering torque). Its yaw rate [rad/s] at every control step, one
        array per scenario (None where the lane is the scenario's own).

        The linear fidelities' path is linear in the torque: it is computed once per torque profile for
        1 N m and scaled (cached; ``mixed`` draws the amplitude per episode). The nonlinear one's is not
        (the friction breaks away): it is simulated for each torque profile (the last PASSIVE_PATHS kept)."""
        wanted = [i for i, s in enumerate(scenarios) if not self.driver.in_loop and s.hand_torque is not None]
        out = [None] * len(scenarios)
        if not wanted or not self._lanes_from_passive_path:
            return out
        if not self.stepper.linear:
            keys = [(scenarios[i].hand_torque, steps[i]) for i in wanted]
            missing = list(dict.fromkeys(key for key in keys if key not in self._passive_paths))
            if missing:
                paths = self._simulate_passive([torque for torque, _ in missing], [n for _, n in missing])
                self._passive_paths.update(zip(missing, paths))
                while len(self._passive_paths) > PASSIVE_PATHS:
                    self._passive_paths.pop(next(iter(self._passive_paths)))
            for i, key in zip(wanted, keys):
                out[i] = self._passive_paths[key]
            return out
        for i in wanted:
            torque = scenarios[i].hand_torque
            unit = replace(torque, torque_nm=1.0)
            key = (unit, steps[i])
            if key not in self._unit_passive_paths:
                self._unit_passive_paths[key] = self._simulate_passive([unit], [steps[i]])[0]
            out[i] = torque.torque_nm * self._unit_passive_paths[key]
        return out

    def _simulate_passive(self, hand_torques: list, steps: list[int]) -> list[np.ndarray]:
        """Yaw rate [rad/s] per control step of the passive car hands off under each hand-torque profile."""
        helper = Simulator(self.params, self.fidelity, self.driver, self.dt, self.substeps, num_cars=len(hand_torques))
        helper._lanes_from_passive_path = False  # its lane is irrelevant: hands off, nothing steers by it
        helper.reset([Scenario("passive", hand_torque=t, duration_s=n * self.dt) for t, n in zip(hand_torques, steps)])
        yaw_rate = np.zeros((len(hand_torques), max(steps) + 1))
        for k in range(yaw_rate.shape[1]):
            yaw_rate[:, k] = helper.signal("yaw_rate")
            helper.step(np.zeros(len(hand_torques)))
        return [yaw_rate[row, :n + 1] for row, n in enumerate(steps)]

    def _grow(self, steps: int) -> None:
        extra = steps + 1 - self.capacity
        pad = lambda a: np.concatenate([a, np.zeros(a.shape[:1] + (extra,) + a.shape[2:])], axis=1)  # noqa: E731
        self.stepper.grow(pad)
        self._exo = pad(self._exo)
        self._yaw_rate_ref, self._curvature_ahead = pad(self._yaw_rate_ref), pad(self._curvature_ahead)

    def _load_episode(self, car: int, scenario: Scenario, n_steps: int, passive_yaw_rate: np.ndarray | None) -> None:
        key = (scenario, n_steps, None if passive_yaw_rate is None else passive_yaw_rate.tobytes())
        inputs = self._episode_inputs.pop(key, None)
        if inputs is None:
            inputs = self._exogenous_inputs(scenario, n_steps, passive_yaw_rate)
        self._episode_inputs[key] = inputs  # the newest last; the oldest leaves first
        while len(self._episode_inputs) > EPISODE_INPUTS:
            self._episode_inputs.pop(next(iter(self._episode_inputs)))
        exo_fine, yaw_rate_ref, ahead = inputs
        end = n_steps + 1
        self.stepper.load(car, exo_fine)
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

    def _exogenous_inputs(self, scenario: Scenario, n_steps: int, passive_yaw_rate: np.ndarray | None) -> tuple:
        """An episode's exogenous inputs per control step and substep (K + 1, substeps, n_exo), its yaw-rate
        reference [rad/s] and the lane curvature at the driver's preview point [1/m] per control step."""
        p, speed = self.params, self.speed_mps
        t_fine = np.arange((n_steps + 1) * self.substeps) * self.h
        signals = exogenous_signals(scenario, p, speed, t_fine)
        x_cog = speed * t_fine - p.cog_to_front_axle_m
        if self.driver.in_loop:
            signals["prescribed_hand_torque"] = np.zeros_like(t_fine)
            curvature = scenario.lane_curvature(x_cog)
            ahead = scenario.lane_curvature(x_cog + self.driver.preview_distance_m(speed))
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
        n_steps = int(self.num_steps[car])
        return Episode(
            num_steps=n_steps, exogenous=self._exo[car, :n_steps + 1],
            yaw_rate_ref=self._yaw_rate_ref[car, :n_steps + 1], curvature_ahead=self._curvature_ahead[car, :n_steps + 1],
            output_map=self._output_map, driver_gain=self.driver_gain, driver_curvature_gain=self.driver_curvature_gain,
            delay_steps=self.delay_steps, driver_in_loop=self.driver.in_loop,
            linear=self.stepper.transition_of(car, n_steps))

    def kernel_arrays(self) -> tuple:
        """The per-car arrays the compiled step (``aarb_env.kernel``) reads and advances in place, in its order."""
        self._snapshot = None
        return (self.state, self.roll_torque, self.roll_torque_command, self.step_index, self.num_steps, self.diverged,
                self._delay_line, self.stepper.episode_inputs, self._exo, self._yaw_rate_ref, self._curvature_ahead)

    def kernel_model(self) -> tuple:
        """The model as the compiled step takes it (the stepper's matrices, the driver's path layer); built once."""
        if self._kernel_model is None:
            self._kernel_model = self.stepper.kernel_model(self.driver_gain, float(self.driver_curvature_gain),
                                                           int(self.delay_steps), bool(self.driver.in_loop))
        return self._kernel_model

    def driver_buffer(self, car: int) -> np.ndarray:
        """The driver's pending targets, oldest first: entry 0 is applied at this step, the newest
        (computed from the state now) joins at the end (``delay_steps`` entries)."""
        d = self.delay_steps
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
            self.state, self.roll_torque = self.stepper.advance(self.state, self.roll_torque, command, target, k,
                                                                self._cars)
        self.step_index = self.step_index + 1
        self._snapshot = None
        with np.errstate(invalid="ignore", over="ignore"):
            bad = ~np.isfinite(self.state.sum(axis=1))
        self.diverged |= bad

    def _driver_target(self, k: np.ndarray) -> np.ndarray:
        """The path layer's steering-wheel target, ``delay_steps`` control periods late."""
        if not self.driver.in_loop:
            return np.zeros(self.num_cars)
        cars = np.arange(self.num_cars)
        now = self.state @ self.driver_gain + self.driver_curvature_gain * self._curvature_ahead[cars, k]
        if self.delay_steps == 0:
            return now
        slot = k % self.delay_steps
        late = self._delay_line[cars, slot].copy()
        self._delay_line[cars, slot] = now
        return late

    def transition(self, z: np.ndarray, torque: np.ndarray, command: np.ndarray, target: np.ndarray,
                   k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One control period of the nonlinear fidelity from given states, a pure function
        (``NonlinearStepper.transition``): state z (N, n) and applied bar torque [N m] (N,) after the period."""
        if self.stepper.linear:
            raise SimulationError(f"transition() is the nonlinear fidelity's; this simulator is {self.fidelity!r}")
        return self.stepper.transition(z, torque, command, target, k)

    # --- signals -----------------------------------------------------------------------------------------

    def _current_target(self, k: np.ndarray) -> np.ndarray:
        """The target the arm pulls towards over the coming period (signals are read at its start)."""
        if not self.driver.in_loop:
            return np.zeros(self.num_cars)
        cars = np.arange(self.num_cars)
        if self.delay_steps == 0:
            return self.state @ self.driver_gain + self.driver_curvature_gain * self._curvature_ahead[cars, k]
        return self._delay_line[cars, k % self.delay_steps]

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
                "columns": columns, "only_outputs": only_outputs, "is_output": is_output,
                "map": np.ascontiguousarray(self._output_map[rows].T),
                "output_positions": np.searchsorted(rows, columns[is_output]) if not only_outputs else None,
                "load_positions": np.searchsorted(rows, self._load_change_rows) if not only_outputs else None,
                "extra_positions": columns[~is_output] - n_out,
            }
        return plan

    def moment(self, copy: bool = True, target: np.ndarray | None = None) -> "Moment":
        """What the signals of this step are computed from (copied: ``signals_at`` may read them later);
        ``target``: the driver's current target [rad] where the caller has it."""
        k = np.minimum(self.step_index, self.capacity - 1)
        own = np.copy if copy else (lambda a: a)  # noqa: E731
        return Moment(own(self.state), own(self.roll_torque), own(self.roll_torque_command),
                      self._current_target(k) if target is None else target, self._exo[self._cars, k],
                      self._yaw_rate_ref[self._cars, k], self.step_index * self.dt)

    def signals_at(self, moment: "Moment", names: Sequence[str]) -> np.ndarray:
        """The named signals at a ``moment`` of this simulator, shape (num_cars, len(names)), SI units."""
        return self._compute(self._plan(names), moment)

    def _compute(self, plan: dict, moment: "Moment | None" = None) -> np.ndarray:
        """Model outputs as one product [state, controls, exogenous (, tyre forces)] @ map; then the extras."""
        m = self.moment(copy=False) if moment is None else moment
        parts = [m.state, m.roll_torque[:, None], m.target[:, None], m.exo,
                 *self.stepper.output_parts(m.state, m.roll_torque, m.target, m.exo)]
        y = np.concatenate(parts, axis=1) @ plan["map"]
        if plan["only_outputs"]:
            return y
        loads = self._static_loads + y[:, plan["load_positions"]]
        extras = np.concatenate([m.roll_torque[:, None], m.command[:, None], m.yaw_rate_ref[:, None],
                                 m.time_s[:, None], loads, m.exo], axis=1)
        out = np.empty((self.num_cars, plan["columns"].size))
        out[:, plan["is_output"]] = y[:, plan["output_positions"]]
        out[:, ~plan["is_output"]] = extras[:, plan["extra_positions"]]
        return out

    def readout_map(self, names: Sequence[str]) -> np.ndarray:
        """The named signals as one linear map of the extended parts vector of a car (``READOUT_PARTS``):
        signals = [z, torque, target, exogenous (, tyre forces), command, yaw_rate_ref, time, 1] @ map, shape
        (parts, len(names)); what the compiled step reads its signals with."""
        n_model = self._output_map.shape[1]
        command, reference, time, one = n_model, n_model + 1, n_model + 2, n_model + 3
        exo_start = len(self.state_names) + 2
        columns = []
        for name in names:
            column = np.zeros(n_model + 4)
            if name in self._output_index:
                column[:n_model] = self._output_map[self._output_index[name]]
            elif name.startswith("wheel_load_") and name[len("wheel_load_"):] in WHEELS:
                wheel = WHEELS.index(name[len("wheel_load_"):])
                column[:n_model] = self._output_map[self._load_change_rows[wheel]]
                column[one] = self._static_loads[wheel]
            elif name in self.exo_names:
                column[exo_start + self.exo_names.index(name)] = 1.0
            else:
                index = {"roll_torque": len(self.state_names), "roll_torque_command": command,
                         "yaw_rate_ref": reference, "time": time}
                if name not in index:
                    raise SimulationError(f"unknown signal {name!r}; known: {list(self.signal_names)}")
                column[index[name]] = 1.0
            columns.append(column)
        return np.ascontiguousarray(np.array(columns).T)

    def signal(self, name: str) -> np.ndarray:
        """One named signal now, shape (num_cars,), SI units (``units[name]``)."""
        return self.signals((name,))[:, 0]
