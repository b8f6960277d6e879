"""Gymnasium IDs of the AARB environments, registered on ``import aarb_env`` (idempotently)."""

from __future__ import annotations

import gymnasium

ENV_IDS: dict[str, dict] = {
    "AARB/Bump-v0": {"scenario": "bump", "driver": "hands_off"},  # thesis 5.1.2: one bump, hands off
    "AARB/DoubleBump-v0": {"scenario": "double_bump", "driver": "in_loop"},  # thesis 5.1.1
    "AARB/Bank-v0": {"scenario": "bank", "driver": "in_loop"},  # thesis 5.2
    "AARB/Crown-v0": {"scenario": "crown", "driver": "in_loop"},
    "AARB/Corner-v0": {"scenario": "corner", "driver": "in_loop"},  # thesis 5.3
    "AARB/RoughRoad-v0": {"scenario": "rough_road", "driver": "in_loop"},
    "AARB/Gust-v0": {"scenario": "gust", "driver": "in_loop"},
    "AARB/Mixed-v0": {"scenario": "mixed", "driver": "in_loop"},
}
"""Each ID's default keyword arguments (any of them can be overridden in gymnasium.make)."""


def register_envs() -> None:
    for env_id, kwargs in ENV_IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point="aarb_env.envs.env:AARBEnv",
                           vector_entry_point="aarb_env.envs.vector:AARBVectorEnv", kwargs=dict(kwargs))
