"""The policy interface every baseline shares (baselines.base.Policy.predict): actions saturate at +-1, a wrong
observation size is named, and episode_start restarts a stateful controller only when it is set."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines


def test_actions_saturate_at_plus_and_minus_one():
    env = gym.make("AARB/Bump-v2")
    policy = baselines.make("lqr", env)
    obs, _ = env.reset(seed=0)
    roll = policy.observation_names.index("roll")
    big = np.zeros((3, len(obs)), dtype=np.float32)
    big[:, roll] = [1e3, -1e3, 1e-3]  # far beyond the torque limit both ways, and a small roll
    action, _ = policy.predict(big)
    assert action.dtype == np.float32 and action.shape == (3, 1)
    assert action[0, 0] in (-1.0, 1.0) and action[1, 0] == -action[0, 0]
    assert 0 < abs(action[2, 0]) < 1


def test_a_wrong_observation_size_is_named():
    env = gym.make("AARB/Bump-v2")
    policy = baselines.make("lqr", env)
    n = len(policy.observation_names)
    with pytest.raises(ValueError, match=rf"lqr: observation has {n + 1} entries, the env's observation_names "
                                         rf"have {n}"):
        policy.predict(np.zeros((2, n + 1), dtype=np.float32))


def test_episode_start_restarts_a_stateful_controller_only_when_set():
    """H-infinity carries its controller's state: episode_start all False changes nothing; True at step 120 (on
    the bump) makes it act as a fresh controller would on the same observations."""
    env = gym.make("AARB/Bump-v2")
    flagged, plain, fresh = (baselines.make("hinf", env) for _ in range(3))
    obs, _ = env.reset(seed=0)
    for k in range(220):
        action, _ = flagged.predict(obs, episode_start=np.array([k == 120]))
        np.testing.assert_array_equal(action, (plain if k < 120 else fresh).predict(obs)[0])
        if k == 120:  # the controller's state matters: going on without the restart acts otherwise
            assert not np.array_equal(plain.predict(obs)[0], action)
        obs, *_ = env.step(action)


@pytest.mark.parametrize("name, kwargs", [("lqr", {}), ("lqg", {}), ("preview_lqr", {"preview_s": 0.5})])
def test_predict_hands_back_the_state_it_is_given(name, kwargs):
    """Stable-Baselines3's predict contract: (action, state), the state as given (None for these policies)."""
    env = gym.make("AARB/Bump-v2", **kwargs)
    policy = baselines.make(name, env)
    obs, _ = env.reset(seed=0)
    marker = object()
    assert policy.predict(obs, state=marker, episode_start=np.array([False]))[1] is marker
    assert policy.predict(obs)[1] is None
