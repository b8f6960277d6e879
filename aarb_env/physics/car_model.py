"""One car's model as the simulator steps it: the assembled system of its vehicle and driver, the stepper
of its fidelity, the driver's path layer as gains, and the maps from the model's parts to its signals.

A fleet whose cars share one vehicle holds one ``CarModel``; a randomised fleet one per car, each built
once per drawn vehicle (``car_model`` keeps the newest MODELS_KEPT, so that the passive normaliser and
the car's own episode share one build).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import control
import numpy as np

from aarb_env.physics import assembly
from aarb_env.physics.driver import Driver
from aarb_env.physics.fidelities import fidelity as fidelity_spec
from aarb_env.physics.linear import Signals
from aarb_env.physics.steppers import stepper_for
from aarb_env.physics.tyres import static_wheel_loads
from aarb_env.physics.vehicle import WHEELS, VehicleParams

MODELS_KEPT = 4096
"""Car models kept for reuse: a fleet of 1024 cars draws about a thousand episodes ahead."""

@dataclass(frozen=True, eq=False)
class CarModel:
    """One vehicle with its driver at one fidelity and control timing (see the module doc)."""

    params: VehicleParams
    driver: Driver
    fidelity: str
    system: control.StateSpace
    """The assembled continuous system (``assembly.vehicle_system``)."""
    stepper: object
    """How the fidelity advances this car over a control period (``steppers``)."""
    exo_names: tuple[str, ...]
    output_map: np.ndarray
    """outputs = [state, roll_torque, driver_target, exogenous (, tyre forces)] @ output_map.T"""
    driver_gain: np.ndarray
    """(n,) the path layer's target angle per state [rad per state unit]."""
    driver_curvature_gain: float
    """Target angle per previewed curvature [rad m]."""
    delay_steps: int
    """The driver's reaction delay in control periods (0 hands off)."""
    static_loads: np.ndarray
    """(4,) static wheel loads [N]."""

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(self.system.state_labels)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(self.system.output_labels)

    @property
    def speed_mps(self) -> float:
        return self.params.speed_mps

    def readout_map(self, names, signal_names) -> np.ndarray:
        """The named signals as one linear map of the extended parts vector of a car: signals = [z, torque,
        target, exogenous (, tyre forces), command, yaw_rate_ref, time, 1] @ map, shape (parts, len(names))."""
        outputs = {name: i for i, name in enumerate(self.output_names)}
        load_rows = [outputs[f"wheel_load_change_{w}"] for w in WHEELS]
        n_model = self.output_map.shape[1]
        command, reference, time, one = n_model, n_model + 1, n_model + 2, n_model + 3
        n_states = len(self.state_names)
        columns = []
        for name in names:
            column = np.zeros(n_model + 4)
            if name in outputs:
                column[:n_model] = self.output_map[outputs[name]]
            elif name.startswith("wheel_load_") and name[len("wheel_load_"):] in WHEELS:
                wheel = WHEELS.index(name[len("wheel_load_"):])
                column[:n_model] = self.output_map[load_rows[wheel]]
                column[one] = self.static_loads[wheel]
            elif name in self.exo_names:
                column[n_states + 2 + self.exo_names.index(name)] = 1.0
            else:
                index = {"roll_torque": n_states, "roll_torque_command": command, "yaw_rate_ref": reference,
                         "time": time}
                if name not in index:
                    raise ValueError(f"unknown signal {name!r}; known: {list(signal_names)}")
                column[index[name]] = 1.0
            columns.append(column)
        return np.ascontiguousarray(np.array(columns).T)


def _path_layer(params: VehicleParams, driver: Driver, state_names: tuple[str, ...]) -> tuple[np.ndarray, float]:
    """The driver's path layer as gains: target = driver_gain @ state + curvature_gain * curvature ahead."""
    if not driver.in_loop:
        return np.zeros(len(state_names)), 0.0
    sig = Signals(state_names + ("curvature_ahead",), ())
    target = driver.target_angle(params, params.speed_mps, sig("lateral_deviation"), sig("heading"),
                                 sig("curvature_ahead"))
    return target.X[0, :-1], float(target.X[0, -1])


@lru_cache(maxsize=MODELS_KEPT)
def car_model(params: VehicleParams, fidelity: str, driver: Driver, control_period_s: float,
              substeps: int, integrator: str = "exponential") -> CarModel:
    """The car model of a vehicle and driver at a fidelity and control timing (built once, then kept); the
    nonlinear fidelity advanced by ``integrator`` (``steppers.INTEGRATORS``)."""
    spec = fidelity_spec(fidelity)
    system = assembly.vehicle_system(params, params.speed_mps, spec.full, driver,
                                     roll_moment_of_lateral_force=spec.roll_moment_of_lateral_force,
                                     linear_tyres=spec.linear_tyres)
    exo_names = assembly.exogenous_inputs(spec.full)
    options = {} if spec.linear else {"integrator": integrator}
    stepper = stepper_for(spec)(system, params, control_period_s, substeps, len(exo_names), **options)
    gain, curvature_gain = _path_layer(params, driver, tuple(system.state_labels))
    delay_steps = int(round(driver.reaction_delay_s / control_period_s)) if driver.in_loop else 0
    return CarModel(params, driver, fidelity, system, stepper, exo_names, np.hstack([system.C, system.D]), gain,
                    curvature_gain, delay_steps, static_wheel_loads(params))
