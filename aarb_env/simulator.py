"""The stepping core: N cars on their scenarios, stepped together with the roll-torque command.

Fidelities (one code path for one car or many):
- ``design``: the reduced 8-state roll-yaw model (thesis eq. 2.44) - what the controllers are designed on.
- ``full``: the 16-state model with unsprung masses (eq. 2.41) plus the roll moment of the lateral
  tyre forces about the roll axis (CoG height above the roll axis).
- ``nonlinear``: ``full`` with magic-formula tyres fed by the wheel loads (eqs. 2.2, 2.4), the rack
  friction's full Dahl law (stuck, then sliding at its Coulomb level) and the actuator's first-order
  lag, rate limit and saturation.
All include the steering system, the driver and the lane kinematics (``aarb_env.assembly``).

Linear fidelities step exactly: zero-order hold of the commands over the control period (matrix
exponential), and the exogenous road, gravity and wind inputs folded at reset into one forcing array
(exact for inputs held over each physics substep). A step is then one small matrix-vector product per car.
The nonlinear fidelity integrates with fixed-step RK4 at the physics substep.

The driver's path layer runs at the control rate, ``reaction_delay_s`` late (a delay line of its
steering-wheel target); its arm acts without delay inside the continuous model.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
import scipy.linalg

from aarb_env import assembly
from aarb_env.driver import Driver, make_driver
from aarb_env.plant import TYRE_FORCE_INPUTS, UNITS
from aarb_env.scenarios import Scenario, exogenous_signals
from aarb_env.steering import dahl_correction
from aarb_env.tyres import LateralTyres, static_wheel_loads
from aarb_env.vehicle import WHEELS, VehicleParams

FIDELITIES = ("design", "full", "nonlinear")

EXTRA_SIGNALS = ("roll_torque", "roll_torque_command", "yaw_rate_ref", "time") + tuple(f"wheel_load_{w}" for w in WHEELS)
"""Signals beside the assembled model's outputs: applied and commanded bar torque [N m], yaw-rate
reference [rad/s], time [s], and the wheel loads (static + change) [N]."""


class SimulationError(ValueError):
    """Bad input to the simulator (names the value and what is allowed)."""


@dataclass
class _Model:
    """One car's discretised model."""

    system: object  # the continuous control.StateSpace
    Phi: np.ndarray  # (n, n) state transition over the control period
    Gamma: np.ndarray  # (n, 2) ZOH input matrix of CONTROL_INPUTS over the control period
    forcing_map: np.ndarray  # (substeps * n_exo, n): Phi_h^(s-1-j) Gamma_h,exo for substep j, to fold a period at once
    driver_gain: np.ndarray  # (n,) the path layer's target angle from the state
    driver_curvature_gain: float  # target angle per preview curvature [rad m]


def _zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation (Van Loan's block matrix exponential)."""
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    expm = scipy.linalg.expm(block * dt)
    return expm[:n, :n], expm[:n, n:]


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
        self.model = self._discretise(params)
        sys = self.model.system
        self.state_names = tuple(sys.state_labels)
        self.output_names = tuple(sys.output_labels)
        self.exo_names = assembly.exogenous_inputs(fidelity != "design")
        self._exo_slice = slice(len(assembly.CONTROL_INPUTS), len(assembly.CONTROL_INPUTS) + len(self.exo_names))
        self._C, self._D = sys.C, sys.D
        self._output_index = {name: i for i, name in enumerate(self.output_names)}
        self._plans: dict = {}
        self.units = {**{n: UNITS.get(n, "") for n in self.output_names}, "steering_wheel_angle": "rad",
                      "steering_wheel_rate": "rad/s", "steering_friction_torque": "N m", "lateral_deviation": "m",
                      "heading": "rad", "steering_wheel_torque": "N m", "road_wheel_angle": "rad",
                      "front_steer_angle": "rad", "kingpin_moment": "N m",
                      "roll_torque": "N m", "roll_torque_command": "N m", "yaw_rate_ref": "rad/s", "time": "s",
                      **{f"wheel_load_{w}": "N" for w in WHEELS}}
        self.signal_names = self.output_names + EXTRA_SIGNALS + self.exo_names
        self._signal_index = {name: i for i, name in enumerate(self.signal_names)}
        # outputs = [state, roll_torque, driver_target, exogenous (, tyre forces)] @ _output_map.T
        self._output_map = np.hstack([self._C, self._D])
        self._load_change_rows = [self._output_index[f"wheel_load_change_{w}"] for w in WHEELS]
        self._cars = np.arange(num_cars)
        self._all_columns = np.arange(len(self.signal_names))
        self._snapshot = None
        self.units.update({name: UNITS.get(name, "") for name in self.exo_names})
        self.units.update(prescribed_hand_torque="N m", lane_curvature="1/m")
        if fidelity == "nonlinear":
            self.tyres = LateralTyres(params)
            self._tyre_slice = slice(sys.ninputs - len(TYRE_FORCE_INPUTS), sys.ninputs)
            rows = lambda prefix: [self._output_index[f"{prefix}_{w}"] for w in WHEELS]  # noqa: E731
            self._slip_rows, self._camber_rows = rows("slip_angle"), rows("camber")
            self._load_rows = rows("wheel_load_change")
            tyre_rows = self._slip_rows + self._camber_rows + self._load_rows
            self._tyre_map_state = np.ascontiguousarray(self._C[tyre_rows].T)
            self._tyre_map_torque = self._D[tyre_rows, 0]
            self._tyre_map_target = self._D[tyre_rows, 1]
            self._tyre_map_exo = np.ascontiguousarray(self._D[tyre_rows][:, self._exo_slice].T)
            B = sys.B
            self._rate_index = self.state_names.index("steering_wheel_rate")
            self._friction_index = self.state_names.index("steering_friction_torque")
            self._rk4_matrices = (np.ascontiguousarray(sys.A.T), B[:, 0], B[:, 1],
                                  np.ascontiguousarray(B[:, self._exo_slice].T),
                                  np.ascontiguousarray(B[:, self._tyre_slice].T))
        self._static_loads = static_wheel_loads(params)
        self._lanes_from_passive_path = True
        self._unit_passive_paths: dict = {}
        self._allocate(1)

    # --- model -------------------------------------------------------------------------------------------

    def _discretise(self, params: VehicleParams) -> _Model:
        full, nonlinear = self.fidelity != "design", self.fidelity == "nonlinear"
        sys = assembly.vehicle_system(params, params.speed_mps, full, self.driver,
                                      roll_moment_of_lateral_force=full, linear_tyres=not nonlinear)
        A, B = sys.A, sys.B
        n_ctrl, n_exo = len(assembly.CONTROL_INPUTS), len(assembly.exogenous_inputs(full))
        Phi, Gamma = _zoh(A, B[:, :n_ctrl], self.dt)
        Phi_h, Gamma_h = _zoh(A, B[:, n_ctrl:n_ctrl + n_exo], self.h)
        terms = [Gamma_h]
        for _ in range(self.substeps - 1):
            terms.append(Phi_h @ terms[-1])
        substep_terms = np.stack(terms[::-1])  # term j multiplies the input held over substep j
        # The path layer: target = driver_gain @ state + curvature_gain * curvature ahead.
        names = list(sys.state_labels)
        driver_gain, curvature_gain = np.zeros(len(names)), 0.0
        if self.driver.in_loop:
            from aarb_env.linear import Signals
            sig = Signals(tuple(names) + ("curvature_ahead",), ())
            target = self.driver.target_angle(params, params.speed_mps, sig("lateral_deviation"), sig("heading"),
                                              sig("curvature_ahead"))
            driver_gain, curvature_gain = target.X[0, :-1], float(target.X[0, -1])
        forcing_map = np.ascontiguousarray(substep_terms.transpose(0, 2, 1).reshape(-1, substep_terms.shape[1]))
        return _Model(sys, Phi, Gamma, forcing_map, driver_gain, curvature_gain)

    # --- episodes ----------------------------------------------------------------------------------------

    def _allocate(self, steps: int) -> None:
        n, N = len(self.state_names), self.num_cars
        self.state = np.zeros((N, n))
        self.step_index = np.zeros(N, dtype=np.int64)
        self.num_steps = np.zeros(N, dtype=np.int64)
        self.diverged = np.zeros(N, dtype=bool)
        self.roll_torque = np.zeros(N)
        self.roll_torque_command = np.zeros(N)
        self._forcing = np.zeros((N, steps + 1, n))
        self._exo = np.zeros((N, steps + 1, len(self.exo_names)))
        self._yaw_rate_ref = np.zeros((N, steps + 1))
        self._curvature_ahead = np.zeros((N, steps + 1))
        self._delay_line = np.zeros((N, max(self.delay_steps, 1)))
        if self.fidelity == "nonlinear":
            self._exo_fine = np.zeros((N, steps + 1, self.substeps, len(self.exo_names)))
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
        if max(steps) + 1 > self._forcing.shape[1]:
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
        (the friction breaks away): it is simulated for each episode."""
        wanted = [i for i, s in enumerate(scenarios) if not self.driver.in_loop and s.hand_torque is not None]
        out = [None] * len(scenarios)
        if not wanted or not self._lanes_from_passive_path:
            return out
        if self.fidelity == "nonlinear":
            paths = self._simulate_passive([scenarios[i].hand_torque for i in wanted], [steps[i] for i in wanted])
            for i, path in zip(wanted, paths):
                out[i] = path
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
        extra = steps + 1 - self._forcing.shape[1]
        pad = lambda a: np.concatenate([a, np.zeros(a.shape[:1] + (extra,) + a.shape[2:])], axis=1)  # noqa: E731
        self._forcing, self._exo = pad(self._forcing), pad(self._exo)
        self._yaw_rate_ref, self._curvature_ahead = pad(self._yaw_rate_ref), pad(self._curvature_ahead)
        if self.fidelity == "nonlinear":
            self._exo_fine = pad(self._exo_fine)

    def _load_episode(self, car: int, scenario: Scenario, n_steps: int, passive_yaw_rate: np.ndarray | None) -> None:
        p, model, speed = self.params, self.model, self.speed_mps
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
        end = n_steps + 1
        self._forcing[car] = 0.0
        self._forcing[car, :end] = exo_fine.reshape(end, -1) @ model.forcing_map
        self._exo[car] = 0.0
        self._exo[car, :end] = exo_fine[:, 0]
        self._yaw_rate_ref[car, :end] = yaw_rate_ref[::self.substeps]
        self._curvature_ahead[car, :end] = ahead[::self.substeps]
        if self.fidelity == "nonlinear":
            self._exo_fine[car] = 0.0
            self._exo_fine[car, :end] = exo_fine
        self.state[car] = 0.0
        self.step_index[car], self.num_steps[car] = 0, n_steps
        self.diverged[car] = False
        self.roll_torque[car] = self.roll_torque_command[car] = 0.0
        self._delay_line[car] = 0.0
        self.scenarios[car] = scenario
        self._snapshot = None

    # --- stepping ----------------------------------------------------------------------------------------

    def episode(self, car: int) -> dict:
        """One car's episode as a linear discrete system (linear fidelities; for the clairvoyant optimum):
        z[k+1] = Phi z[k] + Gamma [torque[k], target[k]] + forcing[k], outputs at step k
        y = output_map @ [z, torque, target, exogenous[k]], the driver's target as in ``driver_buffer``."""
        n_steps = int(self.num_steps[car])
        return {
            "Phi": self.model.Phi, "Gamma": self.model.Gamma, "forcing": self._forcing[car, :n_steps + 1],
            "exogenous": self._exo[car, :n_steps + 1], "yaw_rate_ref": self._yaw_rate_ref[car, :n_steps + 1],
            "curvature_ahead": self._curvature_ahead[car, :n_steps + 1], "driver_gain": self.model.driver_gain,
            "driver_curvature_gain": self.model.driver_curvature_gain, "delay_steps": self.delay_steps,
            "output_map": self._output_map, "num_steps": n_steps, "driver_in_loop": self.driver.in_loop,
        }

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
        return self._forcing.shape[1]

    @property
    def time_s(self) -> np.ndarray:
        return self.step_index * self.dt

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
        k = np.minimum(self.step_index, self._forcing.shape[1] - 1)
        cars = np.arange(self.num_cars)
        target = self._driver_target(k)
        self.roll_torque_command = command
        with np.errstate(invalid="ignore", over="ignore"):  # divergence is reported below, not warned
            if self.fidelity == "nonlinear":
                self._step_nonlinear(command, target, k)
            else:
                self.roll_torque = command
                controls = np.stack([command, target], axis=1)
                self.state = self.state @ self.model.Phi.T + controls @ self.model.Gamma.T + self._forcing[cars, k]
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
        now = self.state @ self.model.driver_gain + self.model.driver_curvature_gain * self._curvature_ahead[cars, k]
        if self.delay_steps == 0:
            return now
        slot = k % self.delay_steps
        late = self._delay_line[cars, slot].copy()
        self._delay_line[cars, slot] = now
        return late

    def _step_nonlinear(self, command: np.ndarray, target: np.ndarray, k: np.ndarray) -> None:
        self.state, self.roll_torque = self.transition(self.state, self.roll_torque, command, target, k)

    def transition(self, z: np.ndarray, torque: np.ndarray, command: np.ndarray, target: np.ndarray,
                   k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One control period of the nonlinear fidelity from given states, a pure function: the state z
        (N, n) and applied bar torque [N m] (N,) after the period under the commanded torque [N m] and the
        driver's target angle [rad] held over it, with each car's exogenous inputs of step k (N,). RK4 at
        the physics substep over the plant, the magic-formula tyres, the Dahl friction and the actuator."""
        a = self.params.actuator
        A_T, B_torque, B_target, B_exo_T, B_tyre_T = self._rk4_matrices
        limited = np.clip(command, -a.max_roll_torque_nm, a.max_roll_torque_nm)
        rate_per_s, max_rate = 2 * np.pi * a.bandwidth_hz, a.max_roll_torque_rate_nm_per_s
        rate, friction = self._rate_index, self._friction_index
        cars = np.arange(len(z))

        def derivative(z, torque, held, tyre_held):
            forces = self._tyre_forces_from(z, torque, tyre_held)
            z_dot = z @ A_T + torque[:, None] * B_torque + held + forces @ B_tyre_T
            z_dot[:, friction] += dahl_correction(self.params, z[:, rate], z[:, friction])  # sliding rack friction
            return z_dot, np.clip(rate_per_s * (limited - torque), -max_rate, max_rate)

        h = self.h
        for j in range(self.substeps):
            exo = self._exo_fine[cars, k, j]
            held = exo @ B_exo_T + target[:, None] * B_target  # inputs held over the substep
            tyre_held = target[:, None] * self._tyre_map_target + exo @ self._tyre_map_exo
            k1 = derivative(z, torque, held, tyre_held)
            k2 = derivative(z + 0.5 * h * k1[0], torque + 0.5 * h * k1[1], held, tyre_held)
            k3 = derivative(z + 0.5 * h * k2[0], torque + 0.5 * h * k2[1], held, tyre_held)
            k4 = derivative(z + h * k3[0], torque + h * k3[1], held, tyre_held)
            z = z + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            torque = torque + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        return z, torque

    def _tyre_forces_from(self, z: np.ndarray, torque: np.ndarray, held: np.ndarray) -> np.ndarray:
        """Magic-formula lateral forces [N], (N, 4), from the slip, camber and load-change outputs (which do
        not depend on the tyre forces themselves); ``held`` is the part from the driver target and road."""
        v = z @ self._tyre_map_state + torque[:, None] * self._tyre_map_torque + held  # (N, 12)
        return self.tyres.force(v[:, 0:4], v[:, 4:8], self._static_loads + v[:, 8:12])

    def _tyre_forces(self, z: np.ndarray, controls: np.ndarray, exo: np.ndarray) -> np.ndarray:
        held = controls[:, 1:2] * self._tyre_map_target + exo @ self._tyre_map_exo
        return self._tyre_forces_from(z, controls[:, 0], held)

    # --- signals -----------------------------------------------------------------------------------------

    def _current_target(self, k: np.ndarray) -> np.ndarray:
        """The target the arm pulls towards over the coming period (signals are read at its start)."""
        if not self.driver.in_loop:
            return np.zeros(self.num_cars)
        cars = np.arange(self.num_cars)
        if self.delay_steps == 0:
            return self.state @ self.model.driver_gain + self.model.driver_curvature_gain * self._curvature_ahead[cars, k]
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

    def _compute(self, plan: dict) -> np.ndarray:
        """Model outputs as one product [state, controls, exogenous (, tyre forces)] @ map; then the extras."""
        k = np.minimum(self.step_index, self.capacity - 1)
        target = self._current_target(k)
        exo = self._exo[self._cars, k]
        parts = [self.state, self.roll_torque[:, None], target[:, None], exo]
        if self.fidelity == "nonlinear":
            parts.append(self._tyre_forces(self.state, np.stack([self.roll_torque, target], axis=1), exo))
        y = np.concatenate(parts, axis=1) @ plan["map"]
        if plan["only_outputs"]:
            return y
        loads = self._static_loads + y[:, plan["load_positions"]]
        extras = np.concatenate([self.roll_torque[:, None], self.roll_torque_command[:, None],
                                 self._yaw_rate_ref[self._cars, k][:, None], (self.step_index * self.dt)[:, None],
                                 loads, exo], axis=1)
        out = np.empty((self.num_cars, plan["columns"].size))
        out[:, plan["is_output"]] = y[:, plan["output_positions"]]
        out[:, ~plan["is_output"]] = extras[:, plan["extra_positions"]]
        return out

    def signal(self, name: str) -> np.ndarray:
        """One named signal now, shape (num_cars,), SI units (``units[name]``)."""
        return self.signals((name,))[:, 0]
