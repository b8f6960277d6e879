"""LQG at its limits: on a noise-free full-state env it is the full-state law (LQR, or LQI with the integral);
on production sensors it first calibrates each channel's offset at the start, then subtracts it."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env.physics.plant import REDUCED_STATES


@pytest.mark.parametrize("tuning", ["reward", "thesis"])
@pytest.mark.parametrize("integral, law, env_id, driver", [(False, "lqr", "AARB/Bump-v2", "in_loop"),
                                                         (True, "lqi", "AARB/Corner-v2", "in_loop")])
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
    env = gym.make("AARB/Bump-v2", driver="in_loop", sensors="production")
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


def test_with_sensor_noise_on_full_state_lqg_acts_on_its_filtered_estimate():
    """Full-state observation with 1 % noise: the filter runs (no calibration, no relative states), the torque is
    -K x_hat with the yaw-rate error, and the estimate of roll and yaw rate is nearer the true signals than the
    noisy measurement is."""
    env = gym.make("AARB/Bump-v2", driver="in_loop", sensor_noise=0.01)
    policy = baselines.make("lqg", env)
    assert policy.filter is not None and not policy.relative and policy.calibration_steps == 0
    yaw, roll = REDUCED_STATES.index("yaw_rate"), REDUCED_STATES.index("roll")
    obs, _ = env.reset(seed=0)
    truth, estimate_error, measurement_error = None, [], []
    for _ in range(250):
        v = dict(zip(policy.observation_names, np.asarray(obs, dtype=np.float64) * policy.observation_scales))
        action, _ = policy.predict(obs)
        x_hat = policy.estimate()[0, :len(REDUCED_STATES)].copy()
        if truth is not None:  # the true roll and yaw rate this observation measured
            estimate_error.append(np.abs(x_hat[[roll, yaw]] - truth))
            measurement_error.append(np.abs(np.array([v["roll"], v["yaw_rate"]]) - truth))
        x_hat[yaw] -= v["yaw_rate_ref"]
        expected_nm = -(policy.gain @ x_hat)[0]
        assert action[0] == pytest.approx(np.clip(expected_nm / policy.max_torque_nm, -1, 1), rel=1e-5, abs=1e-7)
        obs, _, _, _, info = env.step(action)
        truth = np.array([info["signals"]["roll"], info["signals"]["yaw_rate"]])
    assert np.all(np.mean(estimate_error, axis=0) < np.mean(measurement_error, axis=0))
