"""Classical baselines behind one policy interface: ``baselines.make(name, env, **options)``."""

from __future__ import annotations

import inspect

from baselines.base import Policy
from baselines.clairvoyant import Clairvoyant
from baselines.hinf import HInf
from baselines.lpv_lqr import LPVLQR
from baselines.lqg import LQG
from baselines.lqi import LQI
from baselines.lqr import LQR
from baselines.passive import Passive
from baselines.preview_lqr import PreviewLQR

POLICIES: dict[str, type[Policy]] = {"passive": Passive, "lqr": LQR, "lqi": LQI, "hinf": HInf,
                                     "preview_lqr": PreviewLQR, "clairvoyant": Clairvoyant, "lqg": LQG,
                                     "lpv_lqr": LPVLQR}


def make(name: str, env, **options) -> Policy:
    """The named baseline designed for ``env`` (its parameters, speed, fidelity and reward weights)."""
    if name not in POLICIES:
        raise ValueError(f"unknown baseline {name!r}; known: {list(POLICIES)}")
    cls = POLICIES[name]
    allowed = [p for p in inspect.signature(cls.__init__).parameters if p not in ("self", "env")]
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} for {name!r}; allowed: {allowed}")
    return cls(env, **options)


__all__ = ["POLICIES", "Policy", "make"]
