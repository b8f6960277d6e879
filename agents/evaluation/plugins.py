"""Policies from outside aarb-gym: plug-ins by import path and names registered by installed packages.

The contract (public, versioned as ``CONTRACT_VERSION``) is the one the classical baselines follow:
``Factory(design_spec, **options)`` - ``design_spec`` is the env's ``aarb_env.envs.design.DesignSpec`` (vehicle
parameters, control period, torque limit, cost weights, observation names and scales, design model) - returns an
object with ``reset()`` and stable-baselines3's ``predict(observation, state=None, episode_start=None,
deterministic=True) -> (action, state)``. ``observation`` is a batch (N, d) of the env's normalised observations (one
row per car); the action is the normalised bar torque in [-1, 1], shape (N, 1) (or (N,)); ``episode_start`` (N,)
marks the cars whose episode begins at this step: a stateful controller restarts those cars' state (``reset()`` is
also called before every batch of episodes). A package registers names in the entry-point group
``aarb_gym.policies`` (``name = "package.module:Factory"`` in its ``pyproject.toml``); ``aarb policies`` lists every
name with where it comes from.
"""

from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass
from functools import lru_cache
from importlib import metadata

import numpy as np

from aarb_env.envs.design import spec_of
from agents.controllers import baselines

ENTRY_POINT_GROUP = "aarb_gym.policies"
CONTRACT_VERSION = 1
"""The version of the policy contract above; a change that breaks a plug-in is a new version."""


@dataclass(frozen=True)
class PolicyEntry:
    """A registered policy name."""

    name: str
    target: str
    """Its factory as ``package.module:Factory``."""
    distribution: str
    """The installed distribution that registers it (``aarb-gym`` for the baselines)."""
    version: str | None


@lru_cache(maxsize=1)
def registered() -> dict[str, PolicyEntry]:
    """Every policy name: the baselines, then the entry points of group ``aarb_gym.policies``. ValueError naming
    both when an installed package registers a name that is already taken."""
    own = metadata.version("aarb-gym") if _installed("aarb-gym") else None
    names = {name: PolicyEntry(name, f"{cls.__module__}:{cls.__qualname__}", "aarb-gym", own)
             for name, cls in baselines.POLICIES.items()}
    for point in metadata.entry_points(group=ENTRY_POINT_GROUP):
        dist = point.dist.name if point.dist is not None else None
        entry = PolicyEntry(point.name, point.value, dist or "?", point.dist.version if point.dist else None)
        if point.name in names and names[point.name].target != entry.target:
            other = names[point.name]
            raise ValueError(f"policy name {point.name!r} is registered twice: by {other.distribution} "
                             f"({other.target}) and by {entry.distribution} ({entry.target}); uninstall one")
        names[point.name] = entry
    return names


def _installed(distribution: str) -> bool:
    try:
        metadata.distribution(distribution)
        return True
    except metadata.PackageNotFoundError:
        return False


def load_factory(target: str, label: str):
    """The callable ``package.module:Factory`` names; ValueError naming the plug-in and what failed."""
    module_name, _, attribute = target.partition(":")
    try:
        value = importlib.import_module(module_name)
    except Exception as error:
        raise ValueError(f"plug-in {label!r}: cannot import {module_name!r} ({type(error).__name__}: {error}); "
                         "is the package installed in this environment?") from None
    for part in attribute.split("."):
        if not hasattr(value, part):
            raise ValueError(f"plug-in {label!r}: {module_name!r} has no attribute {attribute!r}")
        value = getattr(value, part)
    if not callable(value):
        raise ValueError(f"plug-in {label!r}: {target} is a {type(value).__name__}, not a callable factory")
    return value


def check_options(factory, options: dict, label: str) -> None:
    """ValueError naming the options ``factory(design_spec, **options)`` does not take."""
    try:
        signature = inspect.signature(factory)
    except (TypeError, ValueError):
        return  # a builtin without a signature: its own call will tell
    try:
        signature.bind(None, **options)
    except TypeError as error:
        allowed = [p for p in list(signature.parameters)[1:] if p not in ("self", "args", "kwargs")]
        raise ValueError(f"policy {label!r}: options {sorted(options)} do not fit {factory.__qualname__}"
                         f"{signature} ({error}); allowed: {allowed}") from None


class CheckedPolicy:
    """A plug-in's policy with its actions checked: shape (N, 1) for N observations and finite; a bad one raises a
    ValueError naming the plug-in. Actions are clipped to [-1, 1] (the env saturates them so too)."""

    def __init__(self, policy, label: str):
        for method in ("predict", "reset"):
            if not callable(getattr(policy, method, None)):
                raise ValueError(f"plug-in {label!r}: its factory returned a {type(policy).__name__} without a "
                                 f"{method}() method (the contract: agents.evaluation.plugins)")
        self.policy, self.label = policy, label

    def reset(self) -> None:
        self.policy.reset()

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs)
        result = self.policy.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        if not (isinstance(result, tuple) and len(result) == 2):
            raise ValueError(f"plug-in {self.label!r}: predict returned {type(result).__name__}; expected a tuple "
                             "(action, state)")
        action, state = result
        cars = 1 if obs.ndim == 1 else obs.shape[0]
        try:
            action = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"plug-in {self.label!r}: predict returned an action that is not numeric") from None
        if action.size != cars or action.ndim > 2:
            raise ValueError(f"plug-in {self.label!r}: predict returned an action of shape {action.shape} for "
                             f"{cars} observation(s); expected ({cars}, 1)")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"plug-in {self.label!r}: predict returned a non-finite action {action.ravel()[:4]}")
        action = np.clip(action.reshape(cars, 1), -1.0, 1.0).astype(np.float32)
        return (action[0] if obs.ndim == 1 else action), state


def build(target: str, env, options: dict, label: str) -> CheckedPolicy:
    """The plug-in ``target`` built for ``env`` (its design spec) with ``options``, its actions checked."""
    factory = load_factory(target, label)
    check_options(factory, options, label)
    try:
        policy = factory(spec_of(env), **options)
    except Exception as error:
        raise ValueError(f"plug-in {label!r}: {target}(design_spec, **{options}) failed: "
                         f"{type(error).__name__}: {_short(error)}") from None
    return CheckedPolicy(policy, label)


def check(target: str, label: str, options: dict) -> None:
    """Build the plug-in for the default env (``AARB/Bump-v2`` hands off) and drive one step of two cars: a
    plug-in that does not import, lacks ``predict`` or ``reset``, or returns a bad action fails now, naming it."""
    from aarb_env.envs.vector import AARBVectorEnv

    venv = AARBVectorEnv(num_envs=2, scenario="bump", driver="hands_off", info_signals=False)
    policy = build(target, venv, options, label)
    obs, _ = venv.reset(seed=[0, 1])
    policy.reset()
    try:
        policy.predict(obs, state=None, episode_start=np.ones(2, dtype=bool), deterministic=True)
    except ValueError:
        raise
    except Exception as error:
        raise ValueError(f"plug-in {label!r}: predict failed on the env's first observation: "
                         f"{type(error).__name__}: {_short(error)}") from None


def _short(error: Exception, limit: int = 300) -> str:
    """An error's message, cut to ``limit`` characters (a plug-in's error may print a whole object)."""
    text = str(error)
    return text if len(text) <= limit else text[:limit] + " ..."


def distribution_of(target: str) -> tuple[str | None, str | None]:
    """The installed distribution that provides the top-level package of ``target`` and its version, or
    (None, None) for a module that no distribution installs (a local file)."""
    top = target.partition(":")[0].split(".")[0]
    dists = metadata.packages_distributions().get(top, [])
    if not dists:
        return None, None
    return dists[0], metadata.version(dists[0])
