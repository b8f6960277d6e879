"""What every controller inherits from baselines.base: how Policy finds the env's design spec, when predict
restarts a controller, the thesis tuning it looks up, the advice of a missing observation."""

from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from baselines.base import Policy, thesis_tuning
from baselines.lqr import THESIS_TUNING


class CountsRestarts(Policy):
    """The smallest stateful controller: zero torque, and a count of its restarts."""

    name = "counts_restarts"

    def __init__(self, env):
        super().__init__(env)
        self.restarts = 0

    def reset(self) -> None:
        self.restarts += 1

    def torque(self, physical):
        return np.zeros(len(next(iter(physical.values()))))


def test_predict_restarts_the_controller_exactly_when_episode_start_is_set():
    env = gym.make("AARB/Bump-v2")
    policy = CountsRestarts(env)
    obs, _ = env.reset(seed=0)
    for episode_start in (None, np.array([False]), None):
        policy.predict(obs, episode_start=episode_start)
    assert policy.restarts == 0
    policy.predict(obs, episode_start=np.array([True]))
    policy.predict(np.stack([obs, obs]), episode_start=np.array([False, True]))
    assert policy.restarts == 2


def test_an_object_that_only_carries_a_design_spec_is_accepted():
    """Policy(env) reads env.unwrapped.design_spec, and the object's own design_spec when it has no wrapper chain."""
    env = gym.make("AARB/Bump-v2")
    carrier = SimpleNamespace(design_spec=env.unwrapped.design_spec)
    policy = baselines.make("lqr", carrier)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(policy.predict(obs)[0], baselines.make("lqr", env).predict(obs)[0])
    with pytest.raises(TypeError, match="lqr: expected an AARB env or a DesignSpec, got SimpleNamespace"):
        baselines.make("lqr", SimpleNamespace())


@pytest.mark.parametrize("setup", ["setup1", "setup2"])
@pytest.mark.parametrize("weighting", ["roll", "yaw_rate"])
def test_hands_off_the_thesis_tunes_for_the_yaw_rate_whatever_the_weighting(setup, weighting):
    """Thesis 3.3: driver out of the loop there is one tuning per setup, on the yaw rate; in the loop, one per
    weighting."""
    assert thesis_tuning(THESIS_TUNING, "hands_off", setup, weighting, "LQR/LQI") is \
        THESIS_TUNING[("hands_off", setup, "yaw_rate")]
    assert thesis_tuning(THESIS_TUNING, "in_loop", setup, weighting, "LQR/LQI") is \
        THESIS_TUNING[("in_loop", setup, weighting)]


def test_a_tuning_the_thesis_does_not_have_is_named_with_the_ones_it_has():
    with pytest.raises(ValueError, match=r"the thesis has no LQR/LQI tuning for \('in_loop', 'setup3', 'roll'\); "
                                         r"known: \[\('hands_off', 'setup1', 'yaw_rate'\), "):
        thesis_tuning(THESIS_TUNING, "in_loop", "setup3", "roll", "LQR/LQI")


@pytest.mark.parametrize("sensors, advice", [
    ("full_state", "(pass observation=... with them)"),
    ("production", "(with production sensors, use a state estimate: 'lqg' or 'lpv_lqr')"),
])
def test_a_missing_observation_entry_comes_with_the_advice_for_the_env_s_sensors(sensors, advice):
    env = gym.make("AARB/Bump-v2", sensors=sensors)
    policy = CountsRestarts(env)
    with pytest.raises(ValueError, match="counts_restarts needs the observation entries") as error:
        policy.require(("no_such_signal",))
    assert str(error.value).endswith(advice)
