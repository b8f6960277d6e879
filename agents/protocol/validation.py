"""A policy's score on a frozen split of ``mixed`` episodes (``agents.protocol.splits``): what selects a checkpoint,
stops a training early and tunes a classical baseline, never the test split.

All episodes of the split drive side by side in one native vector env of the given env (its driver, setup,
fidelity, gamma and observation; rewards unnormalised, so the costs are the thesis's quadratic cost). Episode
k is reset with seed ``SEED + k`` (its sensor noise). The references - the passive car's and the clairvoyant
floor's penalised cost per episode - are computed once (on the nonlinear fidelity the floor is an iterative LQR
of about 3 s per episode) and kept in ``cache_dir`` when one is given. The score of an episode is the
normalised score s = (J_passive - J) / (J_passive - J_floor) (``agents.protocol.aggregates``); episodes whose gap is too
small (passive < ``MIN_GAP_RATIO`` x floor) are left out; the split's score is the IQM over the others.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import pickle
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from aarb_env.envs.metrics import run_episodes
from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.episode.config import EnvConfig
from agents.controllers import baselines
from agents.envspec import env_kwargs, env_mapping
from agents.io import read_sealed, write_sealed
from agents.pool import spawn_map
from agents.protocol.aggregates import MIN_GAP_RATIO, gap_ok, iqm, normalised_score
from agents.protocol.splits import Split

SEED = 20_000
"""Episode k of a split is reset with seed SEED + k (the sensor noise; the scenario is the split's)."""
REFERENCES = ("passive", "clairvoyant")


def episode_env(env: EnvConfig) -> EnvConfig:
    """The env the split's episodes drive: ``env`` on ``mixed`` (each car's scenario is set at reset), raw costs."""
    return dataclasses.replace(env, scenario="mixed", normalize=False, info_signals=True)


def penalised_costs(env: EnvConfig, make_policy, scenarios: list, episodes=None) -> np.ndarray:
    """The penalised cost of each scenario under ``make_policy(venv)``, all cars side by side; ``episodes``: the
    split's numbers of the scenarios (default 0, 1, ...), episode k reset with seed SEED + k."""
    episodes = range(len(scenarios)) if episodes is None else episodes
    venv = AARBVectorEnv(num_envs=len(scenarios), **env_kwargs(episode_env(env)))
    kpis = run_episodes(venv, make_policy(venv), [SEED + k for k in episodes], scenarios=scenarios)
    return np.array([k["penalised_cost"] for k in kpis], dtype=float)


def reference_key(env: EnvConfig, split: Split) -> str:
    """What the references depend on: the episode env and the split's episodes."""
    text = json.dumps({"env": env_mapping(episode_env(env)), "split": split.sha256, "seed": SEED,
                       "episode_seeds": "SEED + k"}, sort_keys=True)  # 0.4: a chunk's episode k, not its 0th
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def reference_costs(env: EnvConfig, split: Split, indices=None) -> dict[str, np.ndarray]:
    """The passive and clairvoyant penalised costs of the split's episodes ``indices`` (default: all)."""
    scenarios = split.scenarios()
    indices = range(len(scenarios)) if indices is None else indices
    chosen = [scenarios[k] for k in indices]
    return {name: penalised_costs(env, lambda venv, n=name: baselines.make(n, venv), chosen, indices)
            for name in REFERENCES}


def load_references(env: EnvConfig, split: Split, cache_dir: str | Path | None = None) -> dict[str, np.ndarray]:
    """``reference_costs`` of the whole split, from ``cache_dir`` when it holds them (written there otherwise)."""
    path = None if cache_dir is None else Path(cache_dir) / f"{reference_key(env, split)}.pkl"
    data = None if path is None else read_sealed(path)
    if data is not None:
        try:
            return pickle.loads(data)
        except (pickle.UnpicklingError, EOFError, AttributeError, ValueError):
            pass  # a file of another format: compute again
    references = reference_costs(env, split)
    if path is not None:
        write_sealed(path, pickle.dumps(references))
    return references


@dataclasses.dataclass
class ValidationSet:
    """The split's episodes on ``env`` with their references; ``score(make_policy)`` scores a policy."""

    env: EnvConfig
    split: Split
    references: dict

    @classmethod
    def build(cls, env: EnvConfig, split: Split, cache_dir=None) -> ValidationSet:
        references = load_references(env, split, cache_dir)
        valid = gap_ok(references["passive"], references["clairvoyant"], MIN_GAP_RATIO)
        if not np.any(valid):
            raise ValueError(f"no episode of the {split.name} split ({split.count} episodes) has a passive cost "
                             f">= {MIN_GAP_RATIO} x the floor on this env: nothing to score; use a larger split")
        return cls(env, split, references)

    @property
    def valid(self) -> np.ndarray:
        """Which episodes are scored (the gap is large enough)."""
        return gap_ok(self.references["passive"], self.references["clairvoyant"], MIN_GAP_RATIO)

    def scores(self, costs: np.ndarray) -> np.ndarray:
        """Normalised score per episode (NaN where the gap is too small)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            s = normalised_score(costs, self.references["passive"], self.references["clairvoyant"])
        return np.where(self.valid, s, np.nan)

    def score(self, make_policy) -> tuple[float, np.ndarray, np.ndarray]:
        """(IQM of the scored episodes, score per episode, penalised cost per episode) of ``make_policy(venv)``."""
        costs = penalised_costs(self.env, make_policy, self.split.scenarios())
        scores = self.scores(costs)
        return iqm(scores[self.valid]), scores, costs


def _references_task(args):
    env, split, indices = args
    with threadpool_limits(limits=1):
        return reference_costs(env, split, indices)


def prepare_references(envs: list[EnvConfig], split: Split, cache_dir: str | Path, workers: int = 1, log=print) -> None:
    """The references of ``split`` on every env of ``envs`` in ``cache_dir``, computed in ``workers`` processes
    before the trainings that need them start (each nonlinear episode its own task: its floor is an iterative
    LQR)."""
    envs = list({reference_key(e, split): e for e in envs}.items())
    missing = [(key, env) for key, env in envs if read_sealed(Path(cache_dir) / f"{key}.pkl") is None]
    if not missing:
        return
    start = time.perf_counter()
    tasks = []
    for key, env in missing:
        chunks = [[k] for k in range(split.count)] if env.fidelity == "nonlinear" else [list(range(split.count))]
        tasks += [(key, (env, split, chunk)) for chunk in chunks]
    results = spawn_map(_references_task, [t for _, t in tasks], workers)
    for key, _env in missing:
        parts = [r for (k, _), r in zip(tasks, results) if k == key]
        merged = {name: np.concatenate([p[name] for p in parts]) for name in REFERENCES}
        write_sealed(Path(cache_dir) / f"{key}.pkl", pickle.dumps(merged))
    log(f"validation references: {len(missing)} env(s), {len(tasks)} task(s) in {time.perf_counter() - start:.0f} s")
