"""Policy structure: a stable-baselines3 features extractor that passes the network a subset of the
observation, and PPO/SAC policies whose actor has no biases (an odd policy).

The env keeps its full observation (the classical baselines, and the reference lines of every run,
need the design model's states), while the network sees only the entries a config names
(``policy.observation``). Why: on ``mixed`` the torque cannot move heave and pitch (the bar is a pure
roll moment), yet a bump excites them and the fast roll rate; a network that sees them fits large gains
on them, which buy nothing and pay the torque-rate price on every bump. Trained on the slow entries
(roll, yaw, lane and steering signals), PPO beats the passive car on the bumps too.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.sac.policies import SACPolicy
from torch import nn

from aarb_env.config import EnvConfig
from aarb_env.observation import observation_names

PREVIEW = "preview"
"""The name that stands for every road-preview entry of the observation."""


def observation_indices(env: EnvConfig, wanted: list[str] | None) -> list[int] | None:
    """Positions in the observation of ``env`` of the entries ``wanted`` names, in that order ('preview':
    every road-preview entry); None (the whole observation) for None."""
    if wanted is None:
        return None
    names = observation_names(env)
    expanded = [n for name in wanted
                for n in ([m for m in names if m.startswith("preview_")] if name == PREVIEW else [name])]
    unknown = [n for n in expanded if n not in names]
    if unknown or not expanded:
        raise ValueError(f"observation entries {list(wanted)}: {unknown or 'none'} not in the env's observation; "
                         f"allowed: {list(names)} and {PREVIEW!r}")
    return [names.index(n) for n in expanded]


class ObservationSubset(BaseFeaturesExtractor):
    """The observation's entries at ``indices`` (in that order), as the features."""

    def __init__(self, observation_space: gym.spaces.Box, indices: list[int]):
        indices = [int(i) for i in indices]
        size = observation_space.shape[0]
        if not indices or any(not 0 <= i < size for i in indices):
            raise ValueError(f"indices {indices} must be a non-empty list within [0, {size})")
        super().__init__(observation_space, len(indices))
        self.indices = indices
        self.register_buffer("_index", torch.as_tensor(indices, dtype=torch.long), persistent=False)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return observations.index_select(-1, self._index)


def _strip_biases(modules) -> None:
    for module in modules:
        for layer in module.modules():
            if isinstance(layer, nn.Linear) and layer.bias is not None:
                layer.register_parameter("bias", None)


class OddActorCriticPolicy(ActorCriticPolicy):
    """PPO's ``MlpPolicy`` whose actor (hidden layers and action mean) has no biases: with tanh units
    the mean torque is an odd function of the observation, zero at the zero state.

    Why: at the design fidelity the plant, the driver and the cost are linear-quadratic and ``mixed``
    is mirror-symmetric, so the best causal policy is linear - odd. A learned bias (a steady torque that
    helps one side's corners) hands off drifts the car out of its lane on every straight road, which
    costs there hundreds of times the passive car's cost. The critic keeps its biases."""

    def _build(self, lr_schedule) -> None:
        super()._build(lr_schedule)
        _strip_biases([self.mlp_extractor.policy_net, self.action_net])
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)


class OddSACPolicy(SACPolicy):
    """SAC's ``MlpPolicy`` with a bias-free actor mean (see ``OddActorCriticPolicy``; use tanh units)."""

    def make_actor(self, features_extractor=None):
        actor = super().make_actor(features_extractor)
        _strip_biases([actor.latent_pi, actor.mu])
        return actor
