"""Gymnasium IDs of the AARB environments, registered on ``import aarb_env`` (idempotently).

An ID's version names its dynamics: a change that moves any number a policy scores is a new version, and the
former one is no longer registered, so that ``gymnasium.make`` of it raises Gymnasium's ``DeprecatedEnv`` error
naming the current version. ``VERSION_HISTORY`` says what each version is (also at the end of ``AARBEnv``'s
docstring); a number quoted with an ID means one thing."""

from __future__ import annotations

import gymnasium

VERSION = 2
"""The current version of every AARB env ID."""

SCENARIO_IDS: dict[str, dict] = {
    "Bump": {"scenario": "bump", "driver": "hands_off"},
    "DoubleBump": {"scenario": "double_bump", "driver": "in_loop"},
    "Bank": {"scenario": "bank", "driver": "in_loop"},
    "Crown": {"scenario": "crown", "driver": "in_loop"},
    "Corner": {"scenario": "corner", "driver": "in_loop"},
    "RoughRoad": {"scenario": "rough_road", "driver": "in_loop"},
    "Gust": {"scenario": "gust", "driver": "in_loop"},
    "Mixed": {"scenario": "mixed", "driver": "in_loop"},
}

DESCRIPTIONS: dict[str, tuple[str, str | None]] = {
    "Bump": ("a 5 cm bump under the right wheels; the driver hands off", "5.1.2"),
    "DoubleBump": ("a bump under the right wheels, then one under the left", "5.1.1"),
    "Bank": ("a 4 % bank after 50 m", "5.2"),
    "Crown": ("a 2 % crown (the road falls to the right)", None),
    "Corner": ("a 500 m corner; hands off, the lane is the passive car's path under 1 N m of hand torque", "5.3"),
    "RoughRoad": ("an ISO 8608 class C road", None),
    "Gust": ("a 1500 N side-wind gust", None),
    "Mixed": ("one of the other kinds with random parameters (the training distribution); rewards divided by the "
              "passive car's cost of the same episode", None),
}
"""Each ID's scenario in a sentence and the thesis section it comes from (None: a scenario of the benchmark's)."""

ENV_IDS: dict[str, dict] = {f"AARB/{name}-v{VERSION}": kwargs for name, kwargs in SCENARIO_IDS.items()}
"""Each ID's default keyword arguments (any of them can be overridden in gymnasium.make)."""

VERSION_HISTORY: dict[int, str] = {
    0: "aarb-gym 0.1: the thesis's roll-yaw plant at three fidelities with the steering system; within v0 the rack "
       "friction and the hands-off lanes were added, each moving every number (runs of 0.1 still load; their "
       "models drive v1 when evaluated).",
    1: "aarb-gym 0.2: physics, second pass: camber to the road (each wheel leans with the body), the slip force at "
       "its pneumatic trail and the tyres' aligning moments, the rack friction's describing function hands off on "
       "the linear fidelities, a body-fixed accelerometer for the production IMU, the preset named large_suv "
       "(formerly sedan) with its CoG at 0.67 m; vehicle= takes presets, files and mappings. Moves every score.",
    2: "aarb-gym 0.3: the production sensors gain the front lane camera (lateral offset and heading to the lane, "
       "15 frames/s, 100 ms late): sensors='production' observes 17 entries (v1: 15) and LQG keeps the lane hands "
       "off. Full-state envs are unchanged (their numbers are v1's); runs of v1 load and drive v2. In aarb-gym 0.4 "
       "the nonlinear fidelity's default integrator became the exponential one (within 1.2 % of RK4 at 0.1 ms on "
       "every scenario's cost, as RK4 at 1 ms is within 1.4 %; integrator='rk4' gives 0.3's numbers); the linear "
       "fidelities are unchanged.",
}
"""What each version of the IDs is, and what it moved."""


def former_id(env_id: str) -> str | None:
    """The current ID of a former version's ``env_id`` (``AARB/Bump-v1`` -> ``AARB/Bump-v2``), None otherwise."""
    base, sep, version = env_id.rpartition("-v")
    if not sep or not version.isdigit() or int(version) >= VERSION:
        return None
    current = f"{base}-v{VERSION}"
    return current if current in ENV_IDS else None


def env_id_of(scenario: str) -> str:
    """The ID whose defaults are ``scenario`` (``AARB/Mixed-v2`` for the held-out episodes of the mixed
    distribution)."""
    for env_id, kwargs in ENV_IDS.items():
        if kwargs["scenario"] == scenario:
            return env_id
    raise ValueError(f"no env ID has scenario {scenario!r}; IDs: {sorted(ENV_IDS)}")


def register_envs() -> None:
    for env_id, kwargs in ENV_IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point="aarb_env.envs.env:AARBEnv",
                           vector_entry_point="aarb_env.envs.vector:AARBVectorEnv", kwargs=dict(kwargs))
