"""Policy structure: stable-baselines3 features extractors that pass the network a subset of the observation
(``ObservationSubset``) or encode its road preview (``PreviewEncoder``), and PPO/SAC policies whose actor has no
biases (an odd policy).

The env keeps its full observation (the classical baselines, and the reference lines of every run,
need the design model's states), while the network sees only the entries a config names
(``policy.observation``). Why: on ``mixed`` the torque cannot move heave and pitch (the bar is a pure
roll moment), yet a bump excites them and the fast roll rate; a network that sees them fits large gains
on them, which buy nothing and pay the torque-rate price on every bump. Trained on the slow entries
(roll, yaw, lane and steering signals), PPO beats the passive car on the bumps too.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.sac.policies import SACPolicy
from torch import nn

from aarb_env.episode.config import PREVIEW_POINTS, EnvConfig
from aarb_env.episode.observation import observation_names
from agents.config.experiment import PREVIEW_ENCODERS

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


"""How ``PreviewEncoder`` sees the road heights ahead: a fixed linear basis, or a learned 1-D convolution."""


def cosine_basis(points: int, size: int) -> np.ndarray:
    """The first ``size`` functions of the orthonormal DCT-II basis over ``points`` equally spaced samples,
    (points, size) (Ahmed, Natarajan & Rao, "Discrete cosine transform", IEEE Trans. Computers C-23, 1974):
    a previewed side's heights projected on it keep its smooth shape (its mean, slope, curvature, ...)."""
    j, k = np.arange(points)[:, None], np.arange(size)[None, :]
    basis = np.sqrt(2.0 / points) * np.cos(np.pi * (j + 0.5) * k / points)
    basis[:, 0] /= math.sqrt(2.0)
    return basis


class PreviewEncoder(BaseFeaturesExtractor):
    """The observation's signals at ``signals`` as they are, then each side's previewed heights (``preview``: the
    left side's PREVIEW_POINTS positions, then the right's) encoded with weights shared by both sides:

    - ``kind="basis"``: projected on the first ``size`` DCT-II functions (``cosine_basis``; fixed, no weights);
    - ``kind="conv"``: a 1-D convolution of ``size`` channels and width ``kernel`` along the distance ahead,
      tanh, flattened (no bias: with a bias-free actor the policy stays odd)."""

    def __init__(self, observation_space: gym.spaces.Box, signals: list[int], preview: list[int], kind: str,
                 size: int, kernel: int = 3):
        size_obs = observation_space.shape[0]
        signals, preview = [int(i) for i in signals], [int(i) for i in preview]
        if len(preview) != 2 * PREVIEW_POINTS or any(not 0 <= i < size_obs for i in signals + preview):
            raise ValueError(f"preview indices {preview} must be 2 x {PREVIEW_POINTS} positions within [0, {size_obs})")
        if kind not in PREVIEW_ENCODERS:
            raise ValueError(f"kind={kind!r}; allowed: {list(PREVIEW_ENCODERS)}")
        if kind == "basis" and not 1 <= size <= PREVIEW_POINTS:
            raise ValueError(f"size={size!r}; allowed for a basis: 1..{PREVIEW_POINTS}")
        if kind == "conv" and not (size >= 1 and 1 <= kernel <= PREVIEW_POINTS):
            raise ValueError(f"size={size!r}, kernel={kernel!r}; allowed: size >= 1, kernel in 1..{PREVIEW_POINTS}")
        per_side = size if kind == "basis" else size * (PREVIEW_POINTS - kernel + 1)
        super().__init__(observation_space, len(signals) + 2 * per_side)
        self.kind = kind
        self.register_buffer("_signals", torch.as_tensor(signals, dtype=torch.long), persistent=False)
        self.register_buffer("_preview", torch.as_tensor(preview, dtype=torch.long), persistent=False)
        if kind == "basis":
            self.register_buffer("_basis", torch.as_tensor(cosine_basis(PREVIEW_POINTS, size), dtype=torch.float32),
                                 persistent=False)
        else:
            self.conv = nn.Conv1d(1, size, kernel, bias=False)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        heights = observations.index_select(-1, self._preview).reshape(-1, 2, PREVIEW_POINTS)
        if self.kind == "basis":
            encoded = heights @ self._basis
        else:
            encoded = torch.tanh(self.conv(heights.reshape(-1, 1, PREVIEW_POINTS)))
        return torch.cat([observations.index_select(-1, self._signals), encoded.reshape(len(observations), -1)], -1)


def features_extractor(env: EnvConfig, wanted: list[str] | None, preview_encoder: dict | None):
    """(class, kwargs) of the features extractor for a policy that sees ``wanted`` of the env's observation
    (None: all of it) and encodes its preview with ``preview_encoder`` (None: raw); None when the network sees
    the whole raw observation."""
    if preview_encoder is None:
        indices = observation_indices(env, wanted)
        return None if indices is None else (ObservationSubset, {"indices": indices})
    names = observation_names(env)
    preview = [i for i, n in enumerate(names) if n.startswith("preview_")]
    if not preview:
        raise ValueError(f"a preview encoder needs the env's road preview (preview_s={env.preview_s})")
    chosen = observation_indices(env, wanted) or list(range(len(names)))
    signals = [i for i in chosen if i not in preview]
    return PreviewEncoder, {"signals": signals, "preview": preview, **preview_encoder}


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


def odd_policy(model_class) -> type:
    """The bias-free, odd policy class for a stable-baselines3 model class (PPO's or SAC's)."""
    from stable_baselines3 import PPO, SAC

    odd = {PPO: OddActorCriticPolicy, SAC: OddSACPolicy}
    if model_class not in odd:
        raise ValueError(f"no bias-free policy for {model_class.__name__}; allowed: {[c.__name__ for c in odd]}")
    return odd[model_class]
