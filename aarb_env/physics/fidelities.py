"""The fidelities, one table: what each assembles (``assembly.vehicle_system``), whether it is linear (and so stepped
by its exact discretisation and the linear kernel, else by RK4 and the nonlinear kernel: ``steppers.stepper_for``),
and its linear twin, the linear fidelity that is its small-signal model (the passive normaliser and the oracle's
first solve run on it)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Fidelity:
    name: str
    full: bool
    """16 states with the unsprung masses (thesis eq. 2.41), else the reduced 8 (eq. 2.44)."""
    roll_moment_of_lateral_force: bool
    """The roll row carries h * sum(F_y) + m g h * roll (``plant``)."""
    linear_tyres: bool
    """Linear tyres (thesis eq. 2.3), else Pacejka's with load transfer (eqs 2.2, 2.4)."""
    linear_twin: str
    """The linear fidelity of the same assembly with linear tyres (itself where it is linear)."""

    @property
    def linear(self) -> bool:
        return self.linear_tyres


FIDELITY_TABLE: dict[str, Fidelity] = {
    "design": Fidelity("design", full=False, roll_moment_of_lateral_force=False, linear_tyres=True,
                       linear_twin="design"),
    "full": Fidelity("full", full=True, roll_moment_of_lateral_force=True, linear_tyres=True, linear_twin="full"),
    "nonlinear": Fidelity("nonlinear", full=True, roll_moment_of_lateral_force=True, linear_tyres=False,
                          linear_twin="full"),
}
FIDELITIES = tuple(FIDELITY_TABLE)
"""The fidelities' names, from the model the controllers are designed on to the one they meet."""


def fidelity(name: str) -> Fidelity:
    """The fidelity called ``name``; ValueError naming the allowed ones otherwise."""
    if name not in FIDELITY_TABLE:
        raise ValueError(f"unknown fidelity {name!r}; allowed: {list(FIDELITIES)}")
    return FIDELITY_TABLE[name]
