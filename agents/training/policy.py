"""A trained stable-baselines3 agent behind the baselines' policy interface (predict / reset)."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
from stable_baselines3.common.vec_env import VecNormalize

from agents.algorithms import algorithm, model_classes
from agents.config.files import read_yaml
from agents.io import CHECKPOINTS, MANIFEST, read_checkpoint


def run_config_file(path: str | Path) -> Path | None:
    """The ``config.yaml`` of the run a model belongs to: in the run directory ``path``, or next to the model file
    or up to two levels above it (``best/model.zip``, ``checkpoints/model_N_steps.zip``); None where there is none."""
    path = Path(path)
    folder = path if path.is_dir() else path.parent
    return next((c / "config.yaml" for c in (folder, folder.parent, folder.parent.parent)
                 if (c / "config.yaml").is_file()), None)


def run_algorithm(path: str | Path) -> str | None:
    """The ``algo.name`` of the run a model belongs to (``run_config_file``), None where no config says it."""
    config = run_config_file(path)
    if config is None:
        return None
    algo = read_yaml(config).get("algo")
    return algo.get("name") if isinstance(algo, dict) else None


class AgentPolicy:
    """``predict(obs, state, episode_start, deterministic) -> (action, state)`` of a trained model, with
    its observation normalisation (if it trained with one) applied to raw env observations."""

    name = "agent"

    def __init__(self, model, normalizer: VecNormalize | None = None, name: str = "agent"):
        self.model, self.normalizer, self.name = model, normalizer, name

    @classmethod
    def load(cls, path: str | Path) -> AgentPolicy:
        """From a run directory (its best model, else final, else newest checkpoint) or a model .zip, as the
        model class of the run's own ``algo.name`` (its config.yaml); a model without a run config is tried as
        each class of ``agents.algorithms``."""
        path = Path(path)
        algo_name = run_algorithm(path)
        stats = None
        if path.is_dir():
            candidates = [path / "best" / "model.zip", path / "final" / "model.zip"]
            found = next((c for c in candidates if c.is_file()), None)
            if found is not None:
                stats = next((s for s in (found.parent / "vecnormalize.pkl", path / "final" / "vecnormalize.pkl")
                              if s.is_file()), None)
            elif (path / CHECKPOINTS / MANIFEST).is_file():
                checkpoint = read_checkpoint(path)  # ValueError naming the manifest when it is broken
                found, stats = checkpoint.model, checkpoint.vecnormalize
            else:
                looked = [str(c) for c in candidates] + [str(path / CHECKPOINTS / MANIFEST)]
                raise FileNotFoundError(f"{path}: no model found (looked for {looked})")
            name = path.name
            path = found
        else:
            if not path.is_file():
                raise FileNotFoundError(f"{path}: no such model file")
            name = path.stem
        classes = model_classes() if algo_name is None else [algorithm(algo_name).model_class()]
        model = None
        errors = []
        for model_class in classes:
            try:
                model = model_class.load(str(path), device="cpu")
                break
            except Exception as error:
                errors.append(f"{model_class.__name__}: {error}")
        if model is None:
            kinds = " or ".join(c.__name__ for c in classes)
            raise ValueError(f"{path}: not a loadable {kinds} model ({'; '.join(errors)})")
        normalizer = None
        if stats is not None:
            with open(stats, "rb") as handle:
                normalizer = pickle.load(handle)
            normalizer.training = False
        return cls(model, normalizer, name)

    def reset(self) -> None:
        pass

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float32)
        if self.normalizer is not None and self.normalizer.norm_obs:
            obs = self.normalizer.normalize_obs(obs)
        return self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
