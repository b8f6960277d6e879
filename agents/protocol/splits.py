"""The evaluation protocol's episode splits: frozen sets of ``mixed`` episodes for validation (checkpoint
selection, early stopping, tuning the classical baselines) and for the held-out test, each with its hash.

Training draws its ``mixed`` episodes from the cars' generators: car i of a training run is seeded with
``seed + i`` (``agents.training.vec_env``), so every training episode comes from a ``numpy.random.SeedSequence`` whose
entropy is below ``TRAINING_ENTROPY_BOUND`` (seeds up to 2**31 - 1, up to 4096 cars). Episode k of a split is
drawn from ``SeedSequence(split entropy, spawn_key=(k,))`` with an entropy at or above that bound, distinct
per split: no training episode, validation episode and test episode come from the same generator.
The test split is the suite's fixed scenarios (the thesis's, never drawn in training) plus the held-out set.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aarb_env.physics.scenarios import Scenario, describe, make_scenario
from agents.io import write_atomic_text

TRAINING_ENTROPY_BOUND = 2**31 + 4096
"""Every training car's generator entropy is below this: seed <= 2**31 - 1 plus car index < 4096."""

SPLIT_ENTROPY = {"validation": 2**32 + 1, "test": 2**32 + 2}
"""The entropy of each split's episode generators (above every training entropy)."""

HELDOUT = "heldout"
"""The scenario name of a suite's held-out cells (the test split's mixed episodes)."""

MAX_EPISODES = 4096
"""The largest split (episodes are driven side by side in one vector env)."""


@dataclass(frozen=True)
class Split:
    """``count`` frozen ``mixed`` episodes of the split ``name``, drawn from generators of entropy ``seed``
    (default ``SPLIT_ENTROPY[name]``; at least ``TRAINING_ENTROPY_BOUND``, so that no training car draws them)."""

    name: str
    count: int
    seed: int | None = None

    def __post_init__(self) -> None:
        if self.name not in SPLIT_ENTROPY:
            raise ValueError(f"split {self.name!r}; allowed: {list(SPLIT_ENTROPY)}")
        if not isinstance(self.count, int) or isinstance(self.count, bool) or not 1 <= self.count <= MAX_EPISODES:
            raise ValueError(f"split {self.name!r}: count {self.count!r}; allowed: an integer in [1, {MAX_EPISODES}]")
        seed = self.entropy
        if not isinstance(seed, int) or isinstance(seed, bool) or not TRAINING_ENTROPY_BOUND <= seed < 2**64:
            raise ValueError(f"split {self.name!r}: seed {seed!r} clashes with the training seeds; allowed: an integer "
                             f"in [{TRAINING_ENTROPY_BOUND}, 2**64) (training cars draw from entropies below "
                             f"{TRAINING_ENTROPY_BOUND})")

    @property
    def entropy(self) -> int:
        return SPLIT_ENTROPY[self.name] if self.seed is None else self.seed

    def generator(self, k: int) -> np.random.Generator:
        """The generator episode k is drawn from."""
        return np.random.default_rng(np.random.SeedSequence(self.entropy, spawn_key=(k,)))

    def scenarios(self) -> list[Scenario]:
        """The split's episodes (the same on every call and machine)."""
        return _scenarios(self)

    def manifest(self) -> dict:
        """The split as written into run and benchmark directories: its episodes (one line each) and hash."""
        episodes = [describe(s) for s in self.scenarios()]
        body = {"name": self.name, "entropy": self.entropy, "count": self.count, "scenario": "mixed",
                "episodes": episodes}
        return {**body, "sha256": _hash(body)}

    @property
    def sha256(self) -> str:
        return self.manifest()["sha256"]


_CACHE: dict[tuple[int, int], list[Scenario]] = {}


def _scenarios(split: Split) -> list[Scenario]:
    key = (split.entropy, split.count)
    if key not in _CACHE:
        _CACHE[key] = [make_scenario("mixed", split.generator(k)) for k in range(split.count)]
    return list(_CACHE[key])


def _hash(body: dict) -> str:
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def fixed_manifest(scenarios) -> dict:
    """The suite's fixed (named, deterministic) test scenarios, with their hash."""
    body = {"name": "test_fixed", "episodes": [f"{name}: {describe(make_scenario(name))}" for name in scenarios]}
    return {**body, "sha256": _hash(body)}


def check_disjoint(validation: Split, test: Split, training_seeds=()) -> None:
    """ValueError naming the clash when the two splits draw from the same generators or share an episode, or
    a training seed is out of range (its cars' generators could reach the splits' entropies)."""
    if validation.name == test.name:
        raise ValueError(f"the validation and the test split are both {validation.name!r}: they must differ")
    if validation.entropy == test.entropy:
        raise ValueError(f"the validation split's seed {validation.entropy} is the test split's: the validation set "
                         f"would hold the first {min(validation.count, test.count)} test episodes; "
                         "give them distinct seeds")
    for seed in training_seeds:
        if not 0 <= int(seed) < TRAINING_ENTROPY_BOUND - 4096:
            raise ValueError(f"training seed {seed!r} is out of range [0, 2**31 - 1]: its generators could reach "
                             "the splits' entropies")
    shared = set(validation.manifest()["episodes"]) & set(test.manifest()["episodes"])
    if shared:
        raise ValueError(f"the validation and the test split share {len(shared)} episode(s), "
                         f"e.g. {sorted(shared)[0]!r}")


def write_manifests(directory: str | Path, manifests: dict) -> Path:
    """``splits.json`` (name -> manifest), written atomically."""
    path = Path(directory) / "splits.json"
    write_atomic_text(path, json.dumps(manifests, indent=1))
    return path
