"""Tyre lateral force: Pacejka's magic formula with load-dependent stiffness (thesis eqs. 2.2-2.5).

The linear models use F_y = C_alpha * alpha + K_gamma * gamma (eq. 2.3 with the camber thrust of eq. 2.35).
The nonlinear fidelity replaces it by the magic formula (eq. 2.2) whose peak D = mu * F_z and whose
cornering stiffness B*C*D grows in proportion to the wheel load (eq. 2.4, C_alpha = CC_alpha0 * F_z), so
that at the static load and small slip it equals the linear tyre exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aarb_env.vehicle import VehicleParams, check_range

GRAVITY_MPS2 = 9.81


@dataclass(frozen=True)
class MagicFormula:
    """Lateral magic-formula shape (typical passenger-car values, Pacejka 2012, Tyre and Vehicle Dynamics)."""

    friction: float = 1.0
    """Peak friction coefficient mu on dry asphalt [-]."""
    shape: float = 1.3
    """Shape factor C of the lateral force curve [-]."""
    curvature: float = -1.0
    """Curvature factor E [-] (negative: a sharper peak and a falling tail)."""

    def __post_init__(self) -> None:
        check_range("MagicFormula", "friction", self.friction, 0.0, 3.0)
        check_range("MagicFormula", "shape", self.shape, 1.0, 2.0, low_open=False)
        check_range("MagicFormula", "curvature", self.curvature, -10.0, 1.0, low_open=False)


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
        # B from B*C*D = C_alpha at the static load, D = mu*F_z0 (eqs. 2.2, 2.4); constant in the load.
        self.stiffness_factor = self.cornering_n_per_rad / (formula.shape * formula.friction * self.static_load_n)

    def force(self, slip_rad: np.ndarray, camber_rad: np.ndarray, load_n: np.ndarray) -> np.ndarray:
        """Lateral force per wheel [N]; arrays of shape (..., 4). A lifted wheel (load <= 0) has none."""
        load = np.maximum(load_n, 0.0)
        f = self.formula
        bx = self.stiffness_factor * slip_rad
        slip_force = f.friction * load * np.sin(f.shape * np.arctan(bx - f.curvature * (bx - np.arctan(bx))))  # eq. 2.2
        camber_force = self.camber_n_per_rad * (load / self.static_load_n) * camber_rad
        return slip_force + camber_force
