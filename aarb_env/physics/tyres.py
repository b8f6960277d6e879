"""Tyre lateral force: Pacejka's magic formula with load-dependent stiffness (thesis eqs. 2.2-2.5).

The linear models use F_y = C_alpha * alpha + K_gamma * gamma (eq. 2.3 with the camber thrust of eq. 2.35),
with alpha the plant's slip output, steer minus velocity angle: minus the thesis's alpha, hence eq. 2.3's sign.
The nonlinear fidelity replaces it by the magic formula (eq. 2.2) with peak D = mu * F_z and a cornering
stiffness B*C*D that grows with the wheel load. The thesis's eq. 2.4 makes it proportional to the load;
real tyres are degressive, and we use the magic formula's own law (Bakker, Pacejka and Lidner 1989,
SAE 890087): B*C*D = c1 * sin(2 * atan(F_z / c2)), scaled so that at the static load it equals the linear
tyre's C_alpha. With c2 -> infinity it becomes eq. 2.4. At the static load and small slip the nonlinear
tyre equals the linear one exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aarb_env.physics.units import GRAVITY_MPS2
from aarb_env.physics.vehicle import VehicleParams, check_range


@dataclass(frozen=True)
class MagicFormula:
    """Lateral magic-formula shape (typical passenger-car values, Pacejka 2012, Tyre and Vehicle Dynamics)."""

    friction: float = 1.0
    """Peak friction coefficient mu on dry asphalt [-]."""
    shape: float = 1.3
    """Shape factor C of the lateral force curve [-]."""
    curvature: float = -1.0
    """Curvature factor E [-] (negative: a sharper peak and a falling tail)."""
    stiffness_peak_load_ratio: float = 2.0
    """c2 / F_z0: the load, in static loads, at which the cornering stiffness peaks [-] (typical value)."""

    def __post_init__(self) -> None:
        check_range("MagicFormula", "friction", self.friction, 0.0, 3.0)
        check_range("MagicFormula", "shape", self.shape, 1.0, 2.0, low_open=False)
        check_range("MagicFormula", "curvature", self.curvature, -10.0, 1.0, low_open=False)
        check_range("MagicFormula", "stiffness_peak_load_ratio", self.stiffness_peak_load_ratio, 0.1, 1e6)


def static_wheel_loads(params: VehicleParams) -> np.ndarray:
    """Static vertical load on each wheel (fl, fr, rl, rr) [N]: m*g split by the axle distances."""
    weight = params.mass_kg * GRAVITY_MPS2
    front = weight * params.cog_to_rear_axle_m / params.wheelbase_m / 2
    rear = weight * params.cog_to_front_axle_m / params.wheelbase_m / 2
    return np.array([front, front, rear, rear])


class LateralTyres:
    """The four tyres' lateral forces F_y [N] from slip angle [rad], camber [rad] and wheel load [N]."""

    def __init__(self, params: VehicleParams, formula: MagicFormula = MagicFormula()):
        self.static_load_n = static_wheel_loads(params)
        self.cornering_n_per_rad = np.array(params.per_wheel(
            "cornering_stiffness_front_n_per_rad", "cornering_stiffness_rear_n_per_rad"))
        self.camber_n_per_rad = np.array(params.kinematics.camber_stiffness_n_per_rad())
        self.formula = formula
        self.peak_stiffness_load_n = formula.stiffness_peak_load_ratio * self.static_load_n
        """c2 [N] per wheel: the load at which the cornering stiffness peaks (Pacejka's B*C*D load law)."""

    def cornering_stiffness(self, load_n: np.ndarray) -> np.ndarray:
        """B*C*D [N/rad] at the wheel load [N]: C_alpha * sin(2 atan(F_z/c2)) / sin(2 atan(F_z0/c2))."""
        def law(load):
            return np.sin(2.0 * np.arctan(load / self.peak_stiffness_load_n))

        return self.cornering_n_per_rad * law(load_n) / law(self.static_load_n)

    def force(self, slip_rad: np.ndarray, camber_rad: np.ndarray, load_n: np.ndarray) -> np.ndarray:
        """Lateral force per wheel [N]; arrays of shape (..., 4). A lifted wheel (load <= 0) has none."""
        load = np.maximum(load_n, 0.0)
        f = self.formula
        peak = f.friction * load
        stiffness_factor = self.cornering_stiffness(load) / (f.shape * np.maximum(peak, 1e-9))  # B
        bx = stiffness_factor * slip_rad
        slip_force = peak * np.sin(f.shape * np.arctan(bx - f.curvature * (bx - np.arctan(bx))))  # eq. 2.2
        camber_force = self.camber_n_per_rad * (load / self.static_load_n) * camber_rad
        return slip_force + camber_force
