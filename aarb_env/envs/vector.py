"""AARBVectorEnv: N cars stepped in one numpy call, a native ``gymnasium.vector.VectorEnv``.

Modelled on Gymnasium's ``CartPoleVectorEnv``: next-step autoreset (the step after an episode ends
returns the first observation of the next one, with reward 0 and both flags False; its action is
ignored). Each car has its own generator, seeded like a scalar env (``reset(seed=s)`` seeds car i with
s + i, or give a list), and its own scenario episode, so that car i gives the same numbers as a scalar
``AARBEnv`` reset with the same seed. ``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")`` builds it.

Versions: those of ``AARBEnv`` (``aarb_env.envs.env``; ``aarb_env.registration.VERSION_HISTORY``): v0 aarb-gym 0.1,
v1 aarb-gym 0.2 (physics, second pass; every score moved), v2 aarb-gym 0.3 (the production sensors' lane camera;
in aarb-gym 0.4 the nonlinear fidelity's exponential integrator).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from aarb_env.envs.views import FleetViews
from aarb_env.episode.config import OBSERVATION_BOUND, make_config
from aarb_env.episode.episodes import scenario_option
from aarb_env.episode.fleet import Fleet


def _is_seed(value) -> bool:
    """Whether ``value`` is a seed numpy's generators take: an integer >= 0 (not a bool)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 0


class AARBVectorEnv(FleetViews, VectorEnv):
    """``num_envs`` cars; the options are those of ``AARBEnv`` (a randomised config draws each car's vehicle)."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, **kwargs):
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r}; allowed: an integer >= 1")
        if render_mode is not None:
            raise ValueError(f"render_mode={render_mode!r}: the native vector env does not render; "
                             "use AARBEnv (gymnasium.make) with render_mode='rgb_array'")
        self.config = make_config(**kwargs)
        self.num_envs = int(num_envs)
        self.render_mode = None
        self.fleet = Fleet(self.config, self.num_envs)
        size = len(self.fleet.observation_names)
        self.single_observation_space = spaces.Box(-OBSERVATION_BOUND, OBSERVATION_BOUND, (size,), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs: list[np.random.Generator] | None = None
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """``options={"scenario": name or Scenario, or a list of them, one per car}`` drives that scenario
        this episode; the episodes after an autoreset are the config's again."""
        scenario = scenario_option(options, self.num_envs)
        if seed is None or _is_seed(seed):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)) and all(s is None or _is_seed(s) for s in seed):
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset(seed=...) got {len(seeds)} seeds for {self.num_envs} envs")
        else:
            raise ValueError(f"reset(seed={seed!r}); allowed: None, an integer >= 0 (car i gets seed + i) or a list "
                             f"of {self.num_envs} integers >= 0 or None")
        self._rngs = [seeding.np_random(s)[0] for s in seeds]
        cars = list(range(self.num_envs))
        self.fleet.reset_cars(cars, self._rngs, scenario)
        self._autoreset[:] = False
        obs = self.fleet.add_noise(self.fleet.observe(), self._rngs)
        return obs.astype(np.float32), {"reference_cost": self.fleet.reference_cost.copy()}

    def step(self, actions):
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        obs, reward, terminated, truncated, info = self.fleet.step(actions, info=self.config.info_signals)
        restart = np.flatnonzero(self._autoreset).tolist()
        noisy = obs
        if self.config.sensor_noise > 0 or self.config.sensors != "full_state":
            running = np.flatnonzero(~self._autoreset)
            noisy = np.empty((self.num_envs, self.single_observation_space.shape[0]))
            noisy[running] = self.fleet.add_noise(obs[running], [self._rngs[i] for i in running], running)
        if restart:
            self.fleet.reset_cars(restart, [self._rngs[i] for i in restart])
            fresh = self.fleet.observe()[restart]
            noisy[restart] = self.fleet.add_noise(fresh, [self._rngs[i] for i in restart], restart)
            reward[restart] = 0.0
            terminated[restart] = truncated[restart] = False
        self._autoreset = terminated | truncated
        return noisy.astype(np.float32), reward, terminated, truncated, {} if info is None else info
