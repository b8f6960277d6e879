"""Scenarios: a road, a manoeuvre and a duration, turned into exogenous signals for a whole episode.

The thesis's tests (ch. 5) at 100 km/h: a road bump under the right wheels (5.1, driver out of the
loop), a double bump right then left (5.1, driver in the loop), a 4 % banked road after 50 m (5.2),
and steady-state cornering of large radius (5.3). Crowns, side-wind gusts (thesis 1.2) and ISO 8608
rough roads complete the set; ``mixed`` draws one of them with random parameters per episode.

Everything a scenario produces is exogenous (known at reset); the driver's feedback is not in here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from aarb_env.physics import roads
from aarb_env.physics.vehicle import WHEELS, VehicleParams, check_range


@dataclass(frozen=True)
class Curve:
    """A lane that turns: straight, a clothoid (curvature linear in distance) over ``ramp_m``, then an
    arc of ``radius_m`` (thesis 5.3: large-radius steady-state cornering; fig. 5.32a's steering ramp)."""

    radius_m: float = 500.0
    """Radius of the arc [m]."""
    start_m: float = 30.0
    """Distance travelled by the CoG before the clothoid starts [m]."""
    ramp_m: float = 55.0
    """Clothoid length [m] (2 s at 100 km/h)."""
    direction: str = "left"
    """Turning direction: "left" (positive curvature) or "right"."""

    def __post_init__(self) -> None:
        check_range("Curve", "radius_m", self.radius_m, 10.0, 1e5)
        check_range("Curve", "start_m", self.start_m, 0.0, 1e5, low_open=False)
        check_range("Curve", "ramp_m", self.ramp_m, 0.0, 1e4)
        if self.direction not in roads.SIDES:
            raise ValueError(f"Curve.direction = {self.direction!r}; allowed: {list(roads.SIDES)}")

    def curvature(self, x_m: np.ndarray) -> np.ndarray:
        """Lane curvature [1/m] at the CoG's travelled distance x_m, positive to the left."""
        sign = 1.0 if self.direction == "left" else -1.0
        ramp = np.clip((np.asarray(x_m, dtype=float) - self.start_m) / self.ramp_m, 0.0, 1.0)
        return sign * ramp / self.radius_m


@dataclass(frozen=True)
class HandTorque:
    """A prescribed hand torque for the driver-out-of-the-loop corner: the thesis applies a constant
    1 N m (fig. 5.32b); here it rises along a half cosine over ``ramp_s`` from ``start_s``."""

    torque_nm: float = 1.0
    """Final hand torque [N m], positive steers left."""
    start_s: float = 1.0
    """Time at which the torque starts to rise [s]."""
    ramp_s: float = 0.5
    """Rise time [s]."""

    def __post_init__(self) -> None:
        check_range("HandTorque", "torque_nm", self.torque_nm, -20.0, 20.0, low_open=False)
        check_range("HandTorque", "start_s", self.start_s, 0.0, 1e4, low_open=False)
        check_range("HandTorque", "ramp_s", self.ramp_s, 0.0, 100.0)

    def torque(self, t_s: np.ndarray) -> np.ndarray:
        s = np.clip((np.asarray(t_s, dtype=float) - self.start_s) / self.ramp_s, 0.0, 1.0)
        return self.torque_nm * 0.5 * (1.0 - np.cos(np.pi * s))


@dataclass(frozen=True)
class FadeIn:
    """A road profile faded in over its first ``length_m`` (a random road does not start at zero
    height; the fade lets the car start at rest without a jump). Slopes stay exact."""

    inner: object
    """The road profile to fade in."""
    length_m: float = 10.0
    """Distance over which the height rises from zero to the full profile (half cosine) [m]."""

    def profile(self, x_m: np.ndarray, track_m: float):
        """(z_left_m, z_right_m, dz_left_dx, dz_right_dx) at travelled distances x_m [m]."""
        x = np.asarray(x_m, dtype=float)
        zl, zr, sl, sr = self.inner.profile(x, track_m)
        inside = (x > 0.0) & (x < self.length_m)
        s = np.clip(x / self.length_m, 0.0, 1.0)
        w = 0.5 * (1.0 - np.cos(np.pi * s))
        dw = np.where(inside, 0.5 * np.pi / self.length_m * np.sin(np.pi * s), 0.0)
        return w * zl, w * zr, w * sl + dw * zl, w * sr + dw * zr


@dataclass(frozen=True)
class Scenario:
    """A test drive: road, wind, lane, prescribed hand torque and duration (SI units)."""

    name: str
    road: object = field(default_factory=roads.Flat)
    """Road profile (``aarb_env.physics.roads``)."""
    duration_s: float = 8.0
    """Episode length [s]."""
    gust: roads.Gust | None = None
    """Side-wind gust, if any."""
    curve: Curve | None = None
    """The lane's curve for a driver in the loop, if any (else a straight lane)."""
    hand_torque: HandTorque | None = None
    """Hand torque applied when the driver is out of the loop, if any. With it, the lane (and the
    yaw-rate reference) is the path the passive car takes under that torque on the same fidelity, its
    yaw rate times ``yaw_rate_scale`` (``Simulator``)."""
    yaw_rate_scale: float = 1.0
    """Scaling of the yaw-rate reference in corners (thesis fig. 5.33): > 1 asks the bar to add yaw."""

    def __post_init__(self) -> None:
        check_range("Scenario", "duration_s", self.duration_s, 0.0, 3600.0)
        check_range("Scenario", "yaw_rate_scale", self.yaw_rate_scale, 0.0, 5.0, low_open=False)

    def lane_curvature(self, x_cog_m: np.ndarray) -> np.ndarray:
        """Curvature of a driver-in-the-loop lane [1/m] at the CoG's travelled distance."""
        if self.curve is None:
            return np.zeros_like(np.asarray(x_cog_m, dtype=float))
        return self.curve.curvature(x_cog_m)


def exogenous_signals(scenario: Scenario, params: VehicleParams, speed_mps: float, t_s: np.ndarray) -> dict:
    """The scenario's exogenous signals at times t_s [s], as named arrays of shape (len(t_s),):
    ``road_<wheel>`` [m], ``road_rate_<wheel>`` [m/s], ``lateral_gravity`` [m/s^2], ``wind_force`` [N],
    ``wind_yaw_moment`` [N m] and ``prescribed_hand_torque`` [N m]. The front axle starts at x = 0."""
    x_front = speed_mps * np.asarray(t_s, dtype=float)
    heights, rates = roads.wheel_road(scenario.road, x_front, speed_mps, params.wheelbase_m, params.track_m)
    signals = {f"road_{w}": heights[:, i] for i, w in enumerate(WHEELS)}
    signals.update({f"road_rate_{w}": rates[:, i] for i, w in enumerate(WHEELS)})
    signals["lateral_gravity"] = roads.lateral_gravity(heights, params.track_m)
    if scenario.gust is not None:
        signals["wind_force"], signals["wind_yaw_moment"] = scenario.gust.forces(t_s)
    else:
        signals["wind_force"] = signals["wind_yaw_moment"] = np.zeros_like(x_front)
    signals["prescribed_hand_torque"] = (scenario.hand_torque.torque(t_s) if scenario.hand_torque is not None
                                         else np.zeros_like(x_front))
    return signals


# --- the named registry ---------------------------------------------------------------------------------

def _bump(rng: np.random.Generator | None) -> Scenario:
    return Scenario("bump", road=roads.Bump(), duration_s=6.0)


def _double_bump(rng) -> Scenario:
    return Scenario("double_bump", road=roads.DoubleBump(), duration_s=7.0)


def _bank(rng) -> Scenario:
    return Scenario("bank", road=roads.Bank(), duration_s=10.0)


def _crown(rng) -> Scenario:
    return Scenario("crown", road=roads.Crown(), duration_s=10.0)


def _rough_road(rng) -> Scenario:
    seed = 0 if rng is None else int(rng.integers(2**31))
    return Scenario("rough_road", road=FadeIn(roads.RoughRoad(road_class="C", seed=seed, length_m=400.0)),
                    duration_s=10.0)


def _gust(rng) -> Scenario:
    return Scenario("gust", road=roads.Flat(), gust=roads.Gust(), duration_s=7.0)


def _corner(rng) -> Scenario:
    # Yaw-rate scale 1.1 (thesis fig. 5.33 scales the reference "by a constant" chosen "considering the
    # AARB actuator limits", 5.3.2, and prints no number): hands off, the bar's steady authority at full
    # torque is 2-5x the passive car's yaw rate under 1 N m, so 10 % more is well within reach.
    return Scenario("corner", road=roads.Flat(), curve=Curve(), hand_torque=HandTorque(), yaw_rate_scale=1.1,
                    duration_s=10.0)


def _corner_entry(rng) -> Scenario:
    # Not in the thesis: its corner enters the 500 m arc over a 55 m clothoid (2 s at 100 km/h), so slowly that in
    # the loop the bar barely matters (passive / floor 1.29 on the design model, below the protocol's 1.3 cut-off).
    # The same arc entered over 10 m (0.36 s: a lane's abrupt turn-in) is a transient the bar can shape; hands
    # off, the 1 N m hand torque rises in 0.15 s to match.
    return Scenario("corner_entry", road=roads.Flat(), curve=Curve(ramp_m=10.0), hand_torque=HandTorque(ramp_s=0.15),
                    yaw_rate_scale=1.1, duration_s=10.0)


@dataclass(frozen=True)
class Uniform:
    """A parameter drawn uniformly from [low, high] in its unit."""

    low: float
    high: float
    unit: str

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))

    def __str__(self) -> str:
        return f"uniform [{self.low:g}, {self.high:g}] {self.unit}".rstrip()


@dataclass(frozen=True)
class Choice:
    """A parameter drawn with equal chances from its options."""

    options: tuple

    def draw(self, rng: np.random.Generator):
        return str(rng.choice(self.options))

    def __str__(self) -> str:
        return "one of " + ", ".join(self.options)


@dataclass(frozen=True)
class Seed:
    """A random road's seed, uniform over [0, 2^31)."""

    def draw(self, rng: np.random.Generator) -> int:
        return int(rng.integers(2**31))

    def __str__(self) -> str:
        return "random seed"


@dataclass(frozen=True)
class MixedKind:
    """One kind of ``mixed`` episode: its parameters (drawn in this order) and the scenario they build."""

    parameters: dict
    build: Callable[[dict], Scenario]


def _signed_corner(p: dict) -> Scenario:
    sign = 1.0 if p["direction"] == "left" else -1.0
    return Scenario("mixed/corner", curve=Curve(radius_m=p["radius_m"], direction=p["direction"]),
                    hand_torque=HandTorque(torque_nm=sign * p["hand_torque_nm"]), yaw_rate_scale=p["yaw_rate_scale"],
                    duration_s=10.0)


_SIDE = Choice(roads.SIDES)
_BANK = {"slope": Uniform(0.01, 0.06, ""), "start_m": Uniform(20.0, 80.0, "m"),
         "transition_m": Uniform(10.0, 40.0, "m"), "high_side": _SIDE}

MIXED_KINDS: dict[str, MixedKind] = {
    "bump": MixedKind(
        {"height_m": Uniform(0.02, 0.08, "m"), "length_m": Uniform(0.5, 3.0, "m"),
         "position_m": Uniform(15.0, 60.0, "m"), "side": _SIDE},
        lambda p: Scenario("mixed/bump", road=roads.Bump(**p), duration_s=6.0)),
    "double_bump": MixedKind(
        {"height_m": Uniform(0.02, 0.08, "m"), "first_position_m": Uniform(15.0, 40.0, "m"),
         "spacing_m": Uniform(10.0, 60.0, "m"), "first_side": _SIDE},
        lambda p: Scenario("mixed/double_bump", road=roads.DoubleBump(**p), duration_s=7.0)),
    "bank": MixedKind(_BANK, lambda p: Scenario("mixed/bank", road=roads.Bank(**p), duration_s=10.0)),
    "crown": MixedKind(_BANK, lambda p: Scenario("mixed/crown", road=roads.Crown(**p), duration_s=10.0)),
    "rough_road": MixedKind(
        {"road_class": Choice(("A", "B", "C", "D")), "seed": Seed()},
        lambda p: Scenario("mixed/rough_road", road=FadeIn(roads.RoughRoad(**p, length_m=400.0)), duration_s=10.0)),
    "gust": MixedKind(
        {"peak_force_n": Uniform(500.0, 2500.0, "N"), "start_s": Uniform(1.0, 3.0, "s"),
         "duration_s": Uniform(0.5, 2.0, "s"), "direction": _SIDE},
        lambda p: Scenario("mixed/gust", gust=roads.Gust(**p), duration_s=7.0)),
    "corner": MixedKind(
        {"direction": _SIDE, "radius_m": Uniform(300.0, 1500.0, "m"), "hand_torque_nm": Uniform(0.5, 1.5, "N m"),
         "yaw_rate_scale": Uniform(1.0, 1.2, "")},
        _signed_corner),
}
"""The training distribution ``mixed``: a kind with equal chances, then its parameters. A crown has the
mechanics of a bank (``roads._CrossSlope``) and draws from the bank's ranges, so cross slopes of either side
make up 2/7 of the episodes. A corner's hand torque (hands off) turns the car into the curve's direction."""


def _mixed(rng: np.random.Generator | None) -> Scenario:
    """One of the other scenarios with random parameters (``MIXED_KINDS``): the training distribution."""
    rng = np.random.default_rng(0) if rng is None else rng
    kind = MIXED_KINDS[str(rng.choice(list(MIXED_KINDS)))]
    return kind.build({name: parameter.draw(rng) for name, parameter in kind.parameters.items()})


def describe(scenario: Scenario) -> str:
    """One line: what the scenario holds (its road, wind, curve and hand torque) and its duration."""
    parts = [repr(scenario.road)]
    for what in (scenario.gust, scenario.curve, scenario.hand_torque):
        if what is not None:
            parts.append(repr(what))
    if scenario.yaw_rate_scale != 1.0:
        parts.append(f"yaw_rate_scale={scenario.yaw_rate_scale:g}")
    return f"{scenario.duration_s:g} s: " + ", ".join(parts)


def mixed_table() -> str:
    """``MIXED_KINDS`` as a text table: kind, parameter, distribution."""
    lines = [f"{'kind':<12} {'parameter':<18} distribution"]
    for kind, spec in MIXED_KINDS.items():
        for i, (name, parameter) in enumerate(spec.parameters.items()):
            lines.append(f"{kind if i == 0 else '':<12} {name:<18} {parameter}")
    return "\n".join(lines)


SCENARIOS: dict[str, Callable[[np.random.Generator | None], Scenario]] = {
    "bump": _bump, "double_bump": _double_bump, "bank": _bank, "crown": _crown,
    "rough_road": _rough_road, "gust": _gust, "corner": _corner, "corner_entry": _corner_entry, "mixed": _mixed,
}
"""Named scenarios: each a function of the episode's random generator (None: the default episode)."""


def make_scenario(name: str, rng: np.random.Generator | None = None) -> Scenario:
    """The named scenario for one episode; random parts are drawn from ``rng``."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; known: {list(SCENARIOS)}")
    return SCENARIOS[name](rng)
