"""The batched fleet as a stable-baselines3 VecEnv (SB3 does not consume Gymnasium vector envs).

SB3's convention is same-step autoreset: when an episode ends, the returned observation is the first
of the next episode and ``info["terminal_observation"]`` holds the last one; ``TimeLimit.truncated``
marks a time-up end so that SB3 bootstraps its value. One numpy call steps every car.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from aarb_env.episode.config import OBSERVATION_BOUND, EnvConfig
from aarb_env.episode.fleet import Fleet


def fidelity_cars(num_envs: int, fidelity_mix: dict | None, fidelity: str) -> list[tuple[str, int]]:
    """[(fidelity, cars)] of a training fleet: all ``fidelity`` without a mix, else each fidelity's share of
    ``num_envs`` (rounded, at least one car each; the last takes the rest)."""
    if not fidelity_mix:
        return [(fidelity, num_envs)]
    names = list(fidelity_mix)
    counts = [max(1, int(round(fidelity_mix[f] * num_envs))) for f in names[:-1]]
    return list(zip(names, counts + [num_envs - sum(counts)]))


class FleetVecEnv(VecEnv):
    """``num_envs`` cars of the env ``env`` (its info off: SB3 reads none of it); car i is seeded with seed + i
    (with ``randomize``, each car draws its own vehicle per episode). ``fidelity_mix`` ({fidelity: share})
    drives the cars in a fleet per fidelity, side by side: a training distribution over plants.

    ``termination_cap`` (normalised rewards only): an early termination's reward is at least -cap (in units of
    the episode's normaliser) instead of the env's r_min / (1 - gamma) / normaliser, which on an episode whose
    passive cost is small reaches -10^5: one such ending then dominates the value targets and, through the
    advantage normalisation, every other car's gradient."""

    def __init__(self, env: EnvConfig, num_envs: int, seed: int = 0, fidelity_mix: dict | None = None,
                 termination_cap: float | None = None):
        if not isinstance(env, EnvConfig):
            raise TypeError(f"env={env!r}; allowed: an aarb_env.episode.config.EnvConfig (agents.envspec.resolve_env)")
        config = dataclasses.replace(env, info_signals=False)
        self.config = config
        self.parts = []
        """[(fleet, its cars' indices in the VecEnv)]."""
        start = 0
        for fidelity, cars in fidelity_cars(num_envs, fidelity_mix, config.fidelity):
            if cars < 1:
                raise ValueError(f"fidelity_mix={fidelity_mix!r} leaves no car for {fidelity!r} with {num_envs} envs")
            self.parts.append((Fleet(dataclasses.replace(config, fidelity=fidelity), cars), slice(start, start + cars)))
            start += cars
        self.fleet = self.parts[0][0]
        size = len(self.fleet.observation_names)
        observation_space = spaces.Box(-OBSERVATION_BOUND, OBSERVATION_BOUND, (size,), np.float32)
        action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.render_mode = None
        super().__init__(num_envs, observation_space, action_space)
        self._base_seed = int(seed)
        self._rngs = [seeding.np_random(self._base_seed + i)[0] for i in range(num_envs)]
        self._actions = np.zeros((num_envs, 1))
        self.termination_cap = termination_cap

    def seed(self, seed: int | None = None):
        if seed is not None:
            self._base_seed = int(seed)
        self._rngs = [seeding.np_random(self._base_seed + i)[0] for i in range(self.num_envs)]
        return [self._base_seed + i for i in range(self.num_envs)]

    def reset(self) -> np.ndarray:
        out = []
        for fleet, cars in self.parts:
            rngs = self._rngs[cars]
            fleet.reset_cars(list(range(fleet.num_cars)), rngs)
            out.append(fleet.add_noise(fleet.observe(), rngs))
        return np.concatenate(out).astype(np.float32)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 1)

    def step_wait(self):
        parts = [self._step_fleet(fleet, cars) for fleet, cars in self.parts]
        obs, reward, done = (np.concatenate([p[i] for p in parts]) for i in range(3))
        infos = [info for p in parts for info in p[3]]
        return obs.astype(np.float32), reward.astype(np.float32), done, infos

    def _step_fleet(self, fleet: Fleet, cars: slice):
        rngs = self._rngs[cars]
        obs, reward, terminated, truncated, _ = fleet.step(self._actions[cars], info=False)
        if self.termination_cap is not None and terminated.any():
            price = fleet.termination_penalty / fleet.reference_cost  # <= 0, the env's normalised price
            reward = np.where(terminated, reward - price + np.maximum(price, -self.termination_cap), reward)
        obs = fleet.add_noise(obs, rngs)
        done = terminated | truncated
        infos = [{} for _ in range(fleet.num_cars)]
        if done.any():
            ended = np.flatnonzero(done).tolist()
            for i in ended:
                infos[i]["terminal_observation"] = obs[i].astype(np.float32)
                infos[i]["TimeLimit.truncated"] = bool(truncated[i])
            fleet.reset_cars(ended, [rngs[i] for i in ended])
            obs[ended] = fleet.add_noise(fleet.observe()[ended], [rngs[i] for i in ended], ended)
        return obs, reward, done, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices=None):
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *args, indices=None, **kwargs):
        raise AttributeError(f"FleetVecEnv has no per-env method {method_name!r}")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(self._indices(indices))

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)
