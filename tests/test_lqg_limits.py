"""LQG at its limits: on a noise-free full-state env it is the full-state law (LQR, or LQI with the integral);
on production sensors it first calibrates each channel's offset at the start, then subtracts it."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the IDs)
import baselines
from aarb_env.plant import REDUCED_STATES


@pytest.mark.parametrize("tuning", ["reward", "thesis"])
@pytest.mark.parametrize("integral, law, env_id, driver", [(False, "lqr", "AARB/Bump-v0", "in_loop"),
                                                         (True, "lqi", "AARB/Corner-v0", "in_loop")])
def test_on_noise_free_full_state_envs_lqg_is_lqr_and_with_the_integral_lqi(integral, law, env_id, driver, tuning):
    """No noise, every design state observed: the estimate is the measurement, so the gain, its states and every
    action are the full-state law's (LQI in a corner, where the yaw-rate reference and its integral act), on the
    reward's weights and on the thesis's tables (its default weighting: roll for LQR, yaw rate for LQI)."""
    env = gym.make(env_id, driver=driver)
    lqg = baselines.make("lqg", env, integral=integral, tuning=tuning)
    full_state = baselines.make(law, env, tuning=tuning)
    assert lqg.filter is None
    np.testing.assert_array_equal(lqg.gain, full_state.gain)
    obs, _ = env.reset(seed=0)
    for _ in range(300):
        action, _ = lqg.predict(obs)
        np.testing.assert_allclose(action, full_state.predict(obs)[0], rtol=1e-6, atol=1e-9)  # float32 actions
        v = dict(zip(lqg.observation_names, np.asarray(obs, dtype=np.float64) * lqg.observation_scales))
        np.testing.assert_allclose(lqg.estimate()[0], [v[name] for name in REDUCED_STATES], rtol=1e-12, atol=0)
        obs, *_ = env.step(action)
    assert np.abs(action).max() > 0.0


def test_the_calibration_averages_each_reading_then_subtracts_it():
    """Production sensors, in the loop, on the straight before the bump: for calibration_s the LQG commands no
    torque and averages each channel's reading and the steering angle's; its offsets are those averages."""
    env = gym.make("AARB/Bump-v0", driver="in_loop", sensors="production")
    policy = baselines.make("lqg", env, calibration_s=0.3)
    assert policy.calibration_steps == 30 and policy.relative
    obs, _ = env.reset(seed=3)
    readings, torques = [], []
    for _ in range(60):
        v = dict(zip(policy.observation_names, np.asarray(obs, dtype=np.float64) * policy.observation_scales))
        channels = [sum(w * v[e] for e, w in zip(c.entries, c.weights)) for c in policy.channels]
        readings.append(channels + [v["sas_steering_wheel_angle"] / policy.params.steering.ratio])
        action, _ = policy.predict(obs)
        torques.append(action[0])
        obs, *_ = env.step(action)
    torques = np.array(torques)
    assert np.all(torques[:30] == 0.0) and np.all(torques[30:] != 0.0)
    np.testing.assert_allclose(policy._offsets[0], np.mean(readings[:30], axis=0), rtol=1e-9, atol=1e-15)
    assert np.all(policy._offsets[0] != 0.0)
