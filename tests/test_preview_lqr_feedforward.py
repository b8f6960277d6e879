"""Preview LQR's road feedforward: against the infinite-horizon series it truncates and holds, as the road
coefficients on the road ahead, on the full-state LQR's weights."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
from baselines.lqr import LQR
from baselines.preview_lqr import PreviewLQR, discretise


@pytest.mark.parametrize("env_id", ["AARB/Bump-v2", "AARB/DoubleBump-v2"])
def test_a_road_held_level_for_ever_gets_the_infinite_horizon_feedforward(env_id):
    """Summed over the horizon and its held tail, the road coefficients price a road height kept for ever:
    (R + B'PB)^-1 B' (I - A_c')^-1 P E_heights, the sum of the geometric series of the preview gains (the chord
    rates' -z[j]/dt and +z[j+1]/dt cancel on a level road)."""
    policy = PreviewLQR(gym.make(env_id, preview_s=1.0))
    A, B, E, P, K = policy.A, policy.B, policy.E, policy.P, policy.gain
    Ac = A - B @ K
    series = np.linalg.solve(policy.R + B.T @ P @ B, B.T @ np.linalg.solve(np.eye(len(A)) - Ac.T, P @ E[:, :4]))
    coefficients = policy.road_coefficients()
    assert coefficients.shape == (4, policy.horizon + 1)
    np.testing.assert_allclose(coefficients.sum(axis=1), series[0], rtol=1e-9, atol=1e-12 * np.abs(series).max())


@pytest.mark.parametrize("env_id", ["AARB/Bump-v2", "AARB/Bank-v2"])
def test_the_torque_is_the_feedback_plus_the_road_coefficients_on_the_road_ahead(env_id):
    """The compiled filter over the stored previews is the road coefficients applied to the interpolated road
    under each wheel: torque = -K x - sum_wheel,m c[wheel, m] z_wheel[m], at every step of the transient and
    after (the memory filling up, then full)."""
    env = gym.make(env_id, preview_s=1.0)
    policy = PreviewLQR(env)
    obs, _ = env.reset(seed=0)
    coefficients = policy.road_coefficients()
    acted = 0.0
    for _ in range(250):
        v = dict(zip(policy.observation_names, np.asarray(obs, dtype=np.float64) * policy.observation_scales))
        x = policy.lqr.feedback_state({name: np.atleast_1d(value) for name, value in v.items()})[0]
        action, _ = policy.predict(obs)
        expected_nm = -(policy.gain @ x)[0] - np.sum(coefficients * policy.road_ahead(0))
        assert action[0] == pytest.approx(np.clip(expected_nm / policy.max_torque_nm, -1, 1), rel=1e-5, abs=1e-7)
        acted = max(acted, abs(action[0]))
        obs, *_ = env.step(action)
    assert acted > 1e-3


def test_its_weights_are_lqrs_on_the_reward_and_on_the_thesiss_tables():
    """Q and R are the full-state LQR's (the same tuning, weighting and torque scale); the road hold of the
    discretisation is named when it is not one of the two."""
    env = gym.make("AARB/Bump-v2", preview_s=1.0, driver="in_loop")
    for kwargs in ({}, {"tuning": "thesis"}, {"tuning": "thesis", "weighting": "yaw_rate"},
                   {"torque_weight_scale": 3.0}):
        policy, lqr = PreviewLQR(env, **kwargs), LQR(env, **kwargs)
        np.testing.assert_array_equal(policy.Q, lqr.Q)
        np.testing.assert_array_equal(policy.R, lqr.R)
    A, B, E = policy.A, policy.B, policy.E
    with pytest.raises(ValueError, match=r"road_hold='cubic'; allowed: \['ramp', 'zoh'\]"):
        discretise(A, B, E[:, :4], E[:, 4:], 0.01, "cubic")


def test_the_road_ahead_is_car_0s_by_default():
    env = gym.make("AARB/Bump-v2", preview_s=1.0)
    policy = PreviewLQR(env)
    obs, _ = env.reset(seed=0)
    for _ in range(100):  # the bump 2 m ahead
        action, _ = policy.predict(obs)
        obs, *_ = env.step(action)
    np.testing.assert_array_equal(policy.road_ahead(), policy.road_ahead(0))
    assert np.abs(policy.road_ahead()).max() > 0.01
