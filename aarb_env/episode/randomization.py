"""Domain randomisation: each car's vehicle and driver drawn per episode from declared distributions.

``randomize={key: spec}`` with a spec of
- ``[low, high]`` or ``{"distrib": "uniform", "args": [low, high]}``: uniform on [low, high];
- ``{"distrib": "truncnorm", "args": [mean, std, low, high]}``: a normal of ``mean`` and ``std`` cut to
  [low, high] (drawn by the inverse CDF);
- ``{"distrib": "constant", "args": [value]}``: that value in every episode (a one-at-a-time perturbation).
An unbounded normal is refused: it can give any value, a negative mass among them. Every value a
distribution can give must lie in the key's physical range (``KEYS``); what lies outside is named with the
range before any episode runs. (The style of safe-control-gym's ``{distrib, ...}`` randomisation info.)

Scales multiply the preset's value. The actuator's bandwidth and rate limit act on the ``nonlinear``
fidelity only (the linear ones have an ideal actuator); the driver's delay only in the loop.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.special import ndtr, ndtri

from aarb_env.physics.driver import Driver
from aarb_env.physics.units import KMH
from aarb_env.physics.vehicle import VehicleParams

KEYS: dict[str, tuple[float, float, str]] = {
    "mass_scale": (0.5, 2.0, "sprung mass, times the preset's [-]"),
    "inertia_scale": (0.5, 2.0, "roll, pitch and yaw inertia, times the preset's [-]"),
    "cog_height_scale": (0.5, 1.5, "CoG height, times the preset's [-]"),
    "speed_kmh": (20.0, 200.0, "forward speed [km/h]"),
    "bump_steer_scale": (0.0, 3.0, "bump-steer gradients, times the setup's [-]"),
    "bump_camber_scale": (0.0, 3.0, "bump-camber gradients, times the setup's [-]"),
    "cornering_stiffness_scale": (0.5, 2.0, "tyre cornering stiffness front and rear, times the preset's [-]"),
    "steering_friction_nm": (0.1, 10.0, "rack friction's Coulomb level at the steering wheel [N m]"),
    "eps_assist_gain": (0.0, 10.0, "EPS assist gain [-]"),
    "max_roll_torque_nm": (1.0, 10000.0, "bar torque limit (the torque at action 1) [N m]"),
    "actuator_bandwidth_hz": (1.0, 100.0, "actuator's first-order bandwidth [Hz] (nonlinear fidelity)"),
    "actuator_rate_nm_per_s": (100.0, 1e6, "actuator's slew-rate limit [N m/s] (nonlinear fidelity)"),
    "driver_delay_s": (0.0, 1.0, "in-loop driver's reaction delay [s]"),
}
"""Randomisable keys: (lowest, highest physical value, what it is) - the range every draw must lie in."""

DISTRIBUTIONS = {"uniform": 2, "truncnorm": 4, "constant": 1}
"""Distributions and their number of arguments."""


@dataclass(frozen=True)
class Distribution:
    """One key's distribution: ``distrib`` with ``args`` (see the module doc)."""

    key: str
    distrib: str
    args: tuple[float, ...]

    @property
    def support(self) -> tuple[float, float]:
        """The lowest and highest value a draw can take."""
        if self.distrib == "constant":
            return self.args[0], self.args[0]
        return self.args[-2], self.args[-1]

    def draw(self, rng: np.random.Generator) -> float:
        if self.distrib == "uniform":
            return float(rng.uniform(*self.args))
        if self.distrib == "constant":
            return float(self.args[0])
        mean, std, low, high = self.args
        a, b = ndtr((low - mean) / std), ndtr((high - mean) / std)
        return float(np.clip(mean + std * ndtri(a + rng.uniform() * (b - a)), low, high))


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)


def parse(randomize) -> dict[str, Distribution]:
    """The distributions of a ``randomize`` option, by key (sorted); a bad key, spec or range raises
    naming it and what is allowed."""
    if not isinstance(randomize, dict):
        raise ValueError(f"randomize={randomize!r}; allowed: a dict {{key: [low, high] or {{'distrib': ..., "
                         f"'args': [...]}}}} with keys {list(KEYS)}")
    out = {}
    for key in sorted(randomize):
        given = spec = randomize[key]
        if key not in KEYS:
            raise ValueError(f"randomize key {key!r} is not allowed; allowed: {list(KEYS)}")
        low_bound, high_bound, what = KEYS[key]
        if isinstance(spec, (list, tuple)):
            spec = {"distrib": "uniform", "args": list(spec)}
        if not isinstance(spec, dict) or set(spec) != {"distrib", "args"}:
            raise ValueError(f"randomize[{key!r}]={spec!r}; allowed: [low, high] or {{'distrib': one of "
                             f"{list(DISTRIBUTIONS)}, 'args': [...]}}")
        distrib, args = spec["distrib"], spec["args"]
        if distrib == "normal":
            raise ValueError(f"randomize[{key!r}]: an unbounded normal can give any value, so {key} could leave "
                             f"its physical range [{low_bound}, {high_bound}]; use 'truncnorm' with args "
                             "[mean, std, low, high]")
        if distrib not in DISTRIBUTIONS:
            raise ValueError(f"randomize[{key!r}]: distrib {distrib!r} is unknown; allowed: {list(DISTRIBUTIONS)}")
        if not isinstance(args, (list, tuple)) or len(args) != DISTRIBUTIONS[distrib] or not all(map(_number, args)):
            form = ("value" if distrib == "constant" else "[low, high]" if distrib == "uniform"
                    else "[mean, std, low, high]")
            raise ValueError(f"randomize[{key!r}]: {distrib} takes {DISTRIBUTIONS[distrib]} finite numbers as args "
                             f"({form}), got {args!r}")
        d = Distribution(key, distrib, tuple(float(a) for a in args))
        low, high = d.support
        if distrib == "truncnorm" and not d.args[1] > 0:
            raise ValueError(f"randomize[{key!r}]: truncnorm needs std > 0, got {d.args[1]}")
        if not low_bound <= low <= high <= high_bound:
            raise ValueError(f"randomize[{key!r}]={given!r} can give values in [{low}, {high}]; allowed: "
                             f"{low_bound} <= low <= high <= {high_bound} ({what})")
        out[key] = d
    return out


FIELDS: dict[str, tuple[str, tuple[str, ...], bool]] = {
    "mass_scale": ("", ("mass_kg",), True),
    "inertia_scale": ("", ("roll_inertia_kgm2", "pitch_inertia_kgm2", "yaw_inertia_kgm2"), True),
    "cog_height_scale": ("", ("cog_height_m",), True),
    "cornering_stiffness_scale": ("", ("cornering_stiffness_front_n_per_rad", "cornering_stiffness_rear_n_per_rad"),
                                  True),
    "bump_steer_scale": ("kinematics", ("bump_steer_rad_per_m",), True),
    "bump_camber_scale": ("kinematics", ("bump_camber_rad_per_m",), True),
    "steering_friction_nm": ("steering", ("friction_torque_nm",), False),
    "eps_assist_gain": ("steering", ("assist_gain",), False),
    "max_roll_torque_nm": ("actuator", ("max_roll_torque_nm",), False),
    "actuator_bandwidth_hz": ("actuator", ("bandwidth_hz",), False),
    "actuator_rate_nm_per_s": ("actuator", ("max_roll_torque_rate_nm_per_s",), False),
}
"""The VehicleParams fields each key sets: (the part holding them, "" for the vehicle itself; the fields;
whether the value scales the preset's or replaces it). ``speed_kmh`` and ``driver_delay_s`` are set apart."""


def _scaled(value, scale: float):
    return tuple(scale * v for v in value) if isinstance(value, tuple) else scale * value


def draw_car(params: VehicleParams, driver: Driver, distributions: dict[str, Distribution],
             rng: np.random.Generator) -> tuple[VehicleParams, Driver]:
    """One episode's vehicle and driver: each key drawn from ``rng`` in sorted order, applied to the
    nominal ``params`` and ``driver``."""
    drawn = {key: d.draw(rng) for key, d in distributions.items()}
    parts: dict[str, dict] = {}
    for key, value in drawn.items():
        if key not in FIELDS:
            continue
        part, names, scales = FIELDS[key]
        owner = getattr(params, part) if part else params
        for name in names:
            parts.setdefault(part, {})[name] = _scaled(getattr(owner, name), value) if scales else value
    changes = parts.pop("", {})
    changes.update({part: replace(getattr(params, part), **fields) for part, fields in parts.items()})
    if "speed_kmh" in drawn:
        changes["speed_mps"] = drawn["speed_kmh"] * KMH
    if "driver_delay_s" in drawn and driver.in_loop:
        driver = replace(driver, reaction_delay_s=drawn["driver_delay_s"], preview_time_s=None)
    return (params.with_changes(**changes) if changes else params), driver
