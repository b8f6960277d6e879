"""The bias-free actors are odd: pi(-s) = -pi(s), and pi(0) = 0 (a composition of bias-free linear maps
and odd units, tanh, is odd); with biases, or with relu units, it is not."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.sac.policies import SACPolicy
from torch import nn

from agents.training.features import ObservationSubset, OddActorCriticPolicy, OddSACPolicy

OBSERVATION = gym.spaces.Box(-np.inf, np.inf, (6,), np.float32)
ACTION = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)


def _policy(cls, seed: int = 0, **kwargs):
    """A policy on the small spaces with every parameter drawn at random (SB3 initialises biases to 0,
    which would make any actor odd at the start)."""
    torch.manual_seed(seed)
    kwargs.setdefault("net_arch", [16, 16])
    kwargs.setdefault("activation_fn", nn.Tanh)
    policy = cls(OBSERVATION, ACTION, lambda _: 3e-4, **kwargs)
    with torch.no_grad():
        for parameter in policy.parameters():
            parameter.normal_(0.0, 0.3)
    return policy


def _states(n: int = 64, seed: int = 1) -> np.ndarray:
    return np.random.default_rng(seed).normal(0.0, 1.0, (n, OBSERVATION.shape[0])).astype(np.float32)


def _act(policy, states: np.ndarray) -> np.ndarray:
    return policy.predict(states, deterministic=True)[0]


def _odd_gap(policy, states: np.ndarray) -> float:
    """max |pi(s) + pi(-s)| over the states."""
    return float(np.max(np.abs(_act(policy, states) + _act(policy, -states))))


@pytest.mark.parametrize("cls", [OddActorCriticPolicy, OddSACPolicy])
def test_bias_free_actor_is_odd(cls):
    policy = _policy(cls)
    s = _states()
    actions = _act(policy, s)
    assert np.mean(np.abs(actions) < 0.99) > 0.5  # mostly unclipped: oddness is not the clip's
    assert np.max(np.abs(actions)) > 1e-3
    assert _odd_gap(policy, s) < 1e-6
    np.testing.assert_array_equal(_act(policy, np.zeros((1, 6), np.float32)), 0.0)


@pytest.mark.parametrize("cls", [ActorCriticPolicy, SACPolicy])
def test_with_biases_the_actor_is_not_odd(cls):
    """The check can fail: the same construction with SB3's own policies (actor biases kept)."""
    policy = _policy(cls)
    assert _odd_gap(policy, _states()) > 1e-2


def test_relu_units_break_the_odd_sac_actor():
    """relu is not odd (SAC's default units), so the bias-free SAC actor needs tanh, as the configs set."""
    assert _odd_gap(_policy(OddSACPolicy, activation_fn=nn.ReLU), _states()) > 1e-2


def test_critics_keep_their_biases_and_actors_have_none():
    ppo = _policy(OddActorCriticPolicy)
    assert ppo.value_net.bias is not None
    assert all(not name.endswith("bias") for name, _ in ppo.mlp_extractor.policy_net.named_parameters())
    assert ppo.action_net.bias is None
    sac = _policy(OddSACPolicy)
    assert any(name.endswith("bias") for name, _ in sac.critic.named_parameters())
    assert all(not name.endswith("bias") for name, _ in sac.actor.latent_pi.named_parameters())
    assert sac.actor.mu.bias is None


@pytest.mark.parametrize("cls", [OddActorCriticPolicy, OddSACPolicy])
def test_observation_subset_keeps_the_actor_odd_and_ignores_the_other_entries(cls):
    policy = _policy(cls, features_extractor_class=ObservationSubset,
                     features_extractor_kwargs={"indices": [4, 0, 2]})
    s = _states()
    assert _odd_gap(policy, s) < 1e-6
    other = s.copy()
    other[:, [1, 3, 5]] = _states(seed=2)[:, [1, 3, 5]]
    np.testing.assert_array_equal(_act(policy, other), _act(policy, s))
    with pytest.raises(ValueError, match=r"indices \[6\] must be a non-empty list within \[0, 6\)"):
        ObservationSubset(OBSERVATION, [6])
