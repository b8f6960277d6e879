"""LQR and LQI act on the yaw-rate error: their torque is -K x, x the design states with the yaw rate less its
reference (and, for LQI, the integral of that error), read from the observation in SI units."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the IDs)
import baselines


@pytest.mark.parametrize("name", ["lqr", "lqi"])
def test_the_torque_is_minus_the_gain_times_the_yaw_rate_error_state(name):
    env = gym.make("AARB/Corner-v0", driver="in_loop")  # a yaw-rate reference to follow
    policy = baselines.make(name, env)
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
