"""LQR and LQI act on the yaw-rate error: their torque is -K x, x the design states with the yaw rate less its
reference (and, for LQI, the integral of that error), read from the observation in SI units."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env.episode.rewards import quadratic_weights


@pytest.mark.parametrize("name", ["lqr", "lqi"])
def test_the_torque_is_minus_the_gain_times_the_yaw_rate_error_state(name):
    """In a corner (a yaw-rate reference to follow), on a reward that prices the yaw-rate error (the default one
    does not, and LQR's yaw-rate gain is then ~1e-16)."""
    reward = {"roll_torque": 1.0, "roll": 1.0, "yaw_rate_error": 1.0, "steering_wheel_torque": 1.0}
    env = gym.make("AARB/Corner-v2", driver="in_loop", reward=reward)
    policy = baselines.make(name, env)
    assert abs(policy.gain[0, policy.state_names.index("yaw_rate")]) > 1.0  # N m per rad/s
    obs, _ = env.reset(seed=0)
    reference_seen = False
    for _ in range(200):
        v = dict(zip(policy.observation_names, np.asarray(obs, dtype=np.float64) * policy.observation_scales))
        x = np.array([v[state] for state in policy.state_names])
        x[policy.state_names.index("yaw_rate")] -= v["yaw_rate_ref"]
        torque_nm = -(policy.gain @ x)[0]
        action, _ = policy.predict(obs)
        assert action[0] == pytest.approx(np.clip(torque_nm / policy.max_torque_nm, -1, 1), rel=1e-5, abs=1e-7)
        reference_seen |= abs(v["yaw_rate_ref"]) > 1e-3
        obs, *_ = env.step(action)
    assert reference_seen


@pytest.mark.parametrize("reward, Q_diagonal", [
    ({"roll_torque": 1.0, "steering_wheel_torque": 1.0}, {}),
    ({"roll_torque": 1.0, "roll": 2.0, "lateral_deviation": 3.0}, {"roll": 2.0, "lateral_deviation": 3.0}),
    ({"roll_torque": 1.0, "heading": 0.5, "yaw_rate_error": 1.0}, {"heading": 0.5, "yaw_rate": 1.0}),
])
def test_lqr_prices_only_what_the_reward_prices(reward, Q_diagonal):
    """Q's diagonal is the reward's weights per squared SI signal (w / n^2), zero for the states it leaves out;
    the lane states join only where the reward prices one of them."""
    env = gym.make("AARB/Bump-v2", driver="in_loop", reward=reward,
                   observation=("z", "z_dot", "pitch", "pitch_rate", "roll", "roll_rate", "v_y", "yaw_rate",
                                "yaw_rate_ref", "lateral_deviation", "heading"))
    policy = baselines.make("lqr", env)
    scale = {n: quadratic_weights({n: 1.0})[n] for n in ("roll", "lateral_deviation", "heading", "yaw_rate_error")}
    scale["yaw_rate"] = scale.pop("yaw_rate_error")
    lane = any(n in reward for n in ("lateral_deviation", "heading"))
    assert policy.state_names[8:] == (("lateral_deviation", "heading") if lane else ())
    expected = [Q_diagonal.get(n, 0.0) * scale.get(n, 0.0) for n in policy.state_names]
    np.testing.assert_allclose(np.diag(policy.Q), expected, rtol=1e-12)
    assert policy.R[0, 0] == pytest.approx(quadratic_weights({"roll_torque": 1.0})["roll_torque"])


@pytest.mark.parametrize("reward", [{"roll": 1.0}, {"roll": 1.0, "roll_torque": 0.0}])
def test_a_reward_without_a_torque_price_cannot_tune_lqr(reward):
    env = gym.make("AARB/Bump-v2", reward=reward)
    with pytest.raises(ValueError, match="lqr: the reward has no roll_torque weight, so R = 0"):
        baselines.make("lqr", env)


def test_lqr_on_the_thesiss_table_takes_its_q_and_r():
    """Thesis 3.3.1 (driver in the loop, roll weighting, kinematic setup 1): Q = diag(1, 1, 1, 1, 5e7, 1, 1, 1),
    R = 0.001, typed in from the thesis."""
    env = gym.make("AARB/Bump-v2", driver="in_loop", setup="setup1")
    policy = baselines.make("lqr", env, tuning="thesis", weighting="roll")
    np.testing.assert_array_equal(np.diag(policy.Q), [1, 1, 1, 1, 5e7, 1, 1, 1])
    assert policy.R[0, 0] == pytest.approx(0.001)
