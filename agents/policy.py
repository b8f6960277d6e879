"""A trained stable-baselines3 agent behind the baselines' policy interface (predict / reset)."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import VecNormalize

from agents.io import CHECKPOINTS, MANIFEST, read_checkpoint


class AgentPolicy:
    """``predict(obs, state, episode_start, deterministic) -> (action, state)`` of a trained model, with
    its observation normalisation (if it trained with one) applied to raw env observations."""

    name = "agent"

    def __init__(self, model, normalizer: VecNormalize | None = None, name: str = "agent"):
        self.model, self.normalizer, self.name = model, normalizer, name

    @classmethod
    def load(cls, path: "str | Path") -> "AgentPolicy":
        """From a run directory (its best model, else final, else newest checkpoint) or a model .zip."""
        path = Path(path)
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
        model = None
        errors = []
        for cls_ in (PPO, SAC):
            try:
                model = cls_.load(str(path), device="cpu")
                break
            except Exception as error:  # noqa: BLE001 - try the other algorithm, report both
                errors.append(f"{cls_.__name__}: {error}")
        if model is None:
            raise ValueError(f"{path}: not a loadable PPO or SAC model ({'; '.join(errors)})")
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
