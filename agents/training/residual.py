"""Residual RL: the learned action is added to a classical controller's, a = clip(a_base + a_theta, -1, 1)
(Johannink et al., "Residual reinforcement learning for robot control", ICRA 2019; Silver et al., "Residual
policy learning", arXiv:1812.06298, 2018).

The base is a baseline of ``baselines`` designed for the env (``policy.residual`` in a config). In training
``ResidualVecEnv`` sits between the fleet and the agent: it keeps the last raw observation, asks the base for
its action on it (restarting a stateful base's memory for the cars whose episode just began) and adds the
agent's action. The network's action head starts at zero (``zero_action_head``), so the first policy is the
base controller itself and exploration happens around it. In evaluation ``ResidualPolicy`` does the same
with the base designed for the evaluation's env.
"""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecEnvWrapper

from aarb_env.envs.views import FleetView
from agents.config.experiment import check_residual
from agents.controllers import baselines


def base_action(base, obs: np.ndarray, starts: np.ndarray | None = None) -> np.ndarray:
    """The base controller's normalised torque (N, 1) on raw observations; ``starts``: the cars whose episode
    begins with this observation (a stateful base forgets their past)."""
    action, _ = base.predict(np.asarray(obs, dtype=np.float64), episode_start=starts)
    return np.asarray(action, dtype=np.float64).reshape(len(obs), 1)


class ResidualVecEnv(VecEnvWrapper):
    """A ``FleetVecEnv`` whose action is the residual on ``base`` (one base designed per fleet of the VecEnv,
    i.e. per fidelity of a fidelity mix)."""

    def __init__(self, venv, base: str):
        super().__init__(venv)
        check_residual(base, venv.config)
        self.base_name = base
        self.bases = [(baselines.make(base, FleetView(fleet)), cars) for fleet, cars in venv.parts]
        self._obs = None
        self._starts = np.ones(self.num_envs, dtype=bool)

    def reset(self) -> np.ndarray:
        self._obs = self.venv.reset()
        for base, _ in self.bases:
            base.reset()
        self._starts[:] = True
        return self._obs

    def residual_to_action(self, residual: np.ndarray) -> np.ndarray:
        """The action the fleet drives for the agent's ``residual`` (N, 1), on the last observation."""
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        action = np.empty((self.num_envs, 1))
        for base, cars in self.bases:
            action[cars] = base_action(base, self._obs[cars], self._starts[cars])
        self._starts[:] = False
        return np.clip(action + np.asarray(residual, dtype=np.float64).reshape(self.num_envs, 1), -1.0, 1.0)

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(self.residual_to_action(actions))

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        self._obs, self._starts = obs, np.asarray(done, dtype=bool).copy()
        return obs, reward, done, infos


class ResidualPolicy:
    """An agent's residual on a base controller designed for the env it drives (the predict/reset interface)."""

    def __init__(self, agent, base):
        self.agent, self.base = agent, base
        self.name = getattr(agent, "name", "agent")

    def reset(self) -> None:
        self.base.reset()
        self.agent.reset()

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float32)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        starts = None if episode_start is None else np.atleast_1d(np.asarray(episode_start, dtype=bool))
        residual, state = self.agent.predict(batch, state=state, episode_start=episode_start,
                                             deterministic=deterministic)
        action = np.clip(base_action(self.base, batch, starts) + np.asarray(residual).reshape(len(batch), 1), -1.0, 1.0)
        action = action.astype(np.float32)
        return (action[0] if single else action), state


def on_base(agent, env, residual: str | None):
    """``agent`` as it drives ``env``: itself, or its residual on the base ``residual`` designed for ``env``."""
    return agent if residual is None else ResidualPolicy(agent, baselines.make(residual, env))


def zero_action_head(model) -> None:
    """Zero the weights and bias of the policy's action mean (PPO's ``action_net``, SAC's ``actor.mu``):
    the untrained residual is 0, so training starts from the base controller."""
    head = model.policy.actor.mu if hasattr(model.policy, "actor") else model.policy.action_net
    with torch.no_grad():  # SAC with gSDE: mu is (Linear, Hardtanh), and Hardtanh(0) = 0
        for layer in head.modules():
            if isinstance(layer, torch.nn.Linear):
                layer.weight.zero_()
                if layer.bias is not None:
                    layer.bias.zero_()
