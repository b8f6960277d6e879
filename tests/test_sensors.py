"""Production sensors (``aarb_env.episode.sensors``): the measurement model reproduced from its formula, its errors
measured statistically, the full-state observation unchanged, determinism and bad input."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils import seeding
from gymnasium.utils.env_checker import check_env

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.episode.config import DEFAULT_OBSERVATION, OBSERVATION_SCALES, make_config
from aarb_env.episode.sensors import (
    PRODUCTION,
    SIGNALS,
    Sensor,
    SensorLayer,
    latency_steps,
    lateral_positions,
    sample_steps,
)

NAMES = tuple(s.name for s in PRODUCTION)
SCALES = np.array([s.scale for s in PRODUCTION])


def _truth(signals: dict, speed: float, track: float) -> np.ndarray:
    """What each production sensor reads without errors, from the step's signals (SI)."""
    values = np.array([signals[s.signal] for s in PRODUCTION], dtype=float)
    lateral = lateral_positions(PRODUCTION) * track
    wheel = np.array([s.wheel is not None for s in PRODUCTION])
    values[wheel] = speed - values[wheel] * lateral[wheel]
    return values


def _drive(env, seed: int, steps: int, action_seed: int = 1):
    """(observations in SI, the sensors' true values) of one episode under random torques."""
    obs, _ = env.reset(seed=seed)
    fleet = env.unwrapped.fleet
    speed, track = fleet.params.speed_mps, fleet.params.track_m
    truth = [_truth(dict(zip(SIGNALS, fleet.sim.signals(SIGNALS)[0])), speed, track)]
    rows = [obs * env.unwrapped.observation_scales]
    rng = np.random.default_rng(action_seed)
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        rows.append(obs * env.unwrapped.observation_scales)
        truth.append(_truth(info["signals"], speed, track))
        if terminated or truncated:
            break
    return np.array(rows), np.array(truth)


def test_the_measurements_follow_their_formula():
    """m[k] = q round((s[k_s] + b + n[k_s]) / q), k_s = H floor(k / H) the sensor's last sample (H its sample
    period), observed L periods late; b then n drawn from the car's generator (the reset's first measurement
    draws the biases)."""
    env = gym.make("AARB/Bump-v2", sensors="production", backend="numpy")
    seed = 11
    observed, truth = _drive(env, seed, 150)
    rng = seeding.np_random(seed)[0]
    noise = np.array([s.noise_std for s in PRODUCTION])
    lsb = np.array([s.lsb for s in PRODUCTION])
    bias = np.array([s.bias_std for s in PRODUCTION]) * rng.standard_normal(len(PRODUCTION))
    draws = [noise * rng.standard_normal(len(PRODUCTION)) for _ in truth]
    measured = np.array([lsb * np.round((t + bias + n) / lsb) for t, n in zip(truth, draws)])
    latency = np.array([latency_steps(s, env.unwrapped.dt) for s in PRODUCTION])
    hold = np.array([sample_steps(s, env.unwrapped.dt) for s in PRODUCTION])
    assert sorted(set(latency)) == [1, 2, 10] and sorted(set(hold)) == [1, 7]  # the camera's 15 frames/s
    k = np.maximum(np.arange(len(truth))[:, None] - latency, 0)
    expected = measured[hold * (k // hold), np.arange(len(PRODUCTION))]
    np.testing.assert_allclose(observed, (expected / SCALES).astype(np.float32) * SCALES, rtol=1e-6, atol=1e-12)


def test_noise_bias_quantisation_and_latency_statistics():
    """Over 40 episodes: each sensor's error at its latency has the datasheet noise (with the quantisation's
    lsb^2/12) within 15 %, its per-episode mean spreads like the bias within 35 %, every reading is a
    multiple of its step, and the latency is the lag that fits best."""
    env = gym.make("AARB/Bump-v2", sensors="production")
    latency = np.array([latency_steps(s, env.unwrapped.dt) for s in PRODUCTION])
    lag_errors, means, stds = [], [], []
    for seed in range(40):
        observed, truth = _drive(env, seed, 120, action_seed=seed)
        lsb = np.array([s.lsb for s in PRODUCTION])
        steps = observed / lsb
        np.testing.assert_allclose(steps, np.round(steps), atol=2e-2)
        k = np.arange(15, len(truth))
        error = observed[k] - truth[k[:, None] - latency, np.arange(len(PRODUCTION))]
        means.append(error.mean(axis=0))
        stds.append(error.std(axis=0))
        lag_errors.append([np.var(observed[k] - truth[k - lag], axis=0) for lag in range(4)])
    expected_noise = np.sqrt([s.noise_std**2 + s.lsb**2 / 12 for s in PRODUCTION])
    np.testing.assert_allclose(np.mean(stds, axis=0), expected_noise, rtol=0.15)
    samples = 120 + 1 - 15
    spread = np.sqrt(np.array([s.bias_std for s in PRODUCTION])**2 + expected_noise**2 / samples)  # bias + mean noise
    biased = np.array([s.bias_std > 0 for s in PRODUCTION])
    np.testing.assert_allclose(np.std(means, axis=0)[biased], spread[biased], rtol=0.35)
    assert np.all(np.abs(np.mean(means, axis=0)[~biased]) < 4 * expected_noise[~biased] / np.sqrt(40 * samples))
    best_lag = np.argmin(np.mean(lag_errors, axis=0), axis=0)
    excited = [NAMES.index(n) for n in ("imu_yaw_rate", "imu_roll_rate", "imu_lateral_acceleration", "arb_roll_torque",
                                        "ride_height_fl", "ride_height_rr")]
    np.testing.assert_array_equal(best_lag[excited], latency[excited])


def test_the_full_state_observation_is_unchanged():
    """The default options observe DEFAULT_OBSERVATION divided by its scales, and sensor_noise adds
    sensor_noise * N(0, 1) per entry from the env's generator: bit for bit (numpy backend)."""
    config = make_config()
    assert config.sensors == "full_state" and config.observation == DEFAULT_OBSERVATION
    scales = np.array([OBSERVATION_SCALES[n] for n in DEFAULT_OBSERVATION])
    for noise in (0.0, 0.05):
        env = gym.make("AARB/Bank-v2", sensor_noise=noise, backend="numpy")
        assert env.unwrapped.observation_names == DEFAULT_OBSERVATION
        obs, _ = env.reset(seed=4)
        rng = seeding.np_random(4)[0]
        if noise:
            rng.standard_normal(len(scales))  # the reset's draw
        actions = np.random.default_rng(0).uniform(-1, 1, (80, 1)).astype(np.float32)
        for action in actions:
            obs, _, _, _, info = env.step(action)
            signals = {**info["signals"], "previous_action": float(np.clip(action[0], -1, 1))}
            clean = np.array([signals[n] for n in DEFAULT_OBSERVATION]) * (1.0 / scales)
            expected = clean + noise * rng.standard_normal(len(scales)) if noise else clean
            np.testing.assert_array_equal(obs, expected.astype(np.float32))


def test_production_names_preview_and_env_checker():
    env = gym.make("AARB/Bump-v2", sensors="production", preview_s=0.5)
    names = env.unwrapped.observation_names
    assert names[:len(NAMES)] == NAMES and all(n.startswith("preview_") for n in names[len(NAMES):])
    assert env.unwrapped.config.observation == SIGNALS
    np.testing.assert_array_equal(env.unwrapped.observation_scales[:len(NAMES)], SCALES)
    check_env(gym.make("AARB/Bump-v2", sensors="production").unwrapped)


def test_ideal_sensors_read_the_signals_and_wheel_speeds_follow_the_yaw_rate():
    """production_ideal: every reading is its signal; v_i = V - yaw_rate * y_i (y = +w/2 left, ISO 8855)."""
    env = gym.make("AARB/Corner-v2", sensors="production_ideal", backend="numpy")
    observed, truth = _drive(env, 0, 300)
    np.testing.assert_allclose(observed, truth, rtol=1e-6, atol=1e-9)
    names = env.unwrapped.observation_names
    yaw = observed[:, names.index("imu_yaw_rate")]
    assert np.abs(yaw).max() > 1e-3
    track = env.unwrapped.fleet.params.track_m
    np.testing.assert_allclose(observed[:, names.index("wheel_speed_fr")] - observed[:, names.index("wheel_speed_fl")],
                               track * yaw, rtol=1e-5, atol=1e-5)  # float32 steps of 28 m/s: 2e-6


def test_per_car_speeds_and_tracks():
    """The sensor layer takes the forward speed and track per car (arrays) or as one float."""
    layer = SensorLayer(PRODUCTION, SIGNALS, np.ones(len(SIGNALS)), num_cars=3, dt=0.01)
    layer.start([0, 1, 2], np.array([20.0, 30.0, 40.0]), np.array([1.5, 1.6, 1.7]))
    raw = np.zeros((3, len(SIGNALS)))
    raw[:, SIGNALS.index("yaw_rate")] = 0.1
    truth = layer.true_values(raw, np.arange(3))
    fl, rr = NAMES.index("wheel_speed_fl"), NAMES.index("wheel_speed_rr")
    np.testing.assert_allclose(truth[:, fl], [20.0 - 0.1 * 0.75, 30.0 - 0.1 * 0.8, 40.0 - 0.1 * 0.85])
    np.testing.assert_allclose(truth[:, rr], [20.0 + 0.1 * 0.75, 30.0 + 0.1 * 0.8, 40.0 + 0.1 * 0.85])
    layer.start([1], 25.0, 1.6)
    np.testing.assert_allclose(layer.true_values(raw, np.arange(3))[1, fl], 25.0 - 0.08)


def test_same_seed_same_observations_and_the_vector_env_matches_the_scalar_one():
    a = gym.make("AARB/Mixed-v2", sensors="production")
    b = gym.make("AARB/Mixed-v2", sensors="production")
    venv = gym.make_vec("AARB/Mixed-v2", num_envs=2, vectorization_mode="vector_entry_point", sensors="production")
    obs_v, _ = venv.reset(seed=[5, 9])
    for env, car in ((a, 0), (b, 0)):
        obs, _ = env.reset(seed=5)
        np.testing.assert_array_equal(obs, obs_v[car])
    actions = np.random.default_rng(2).uniform(-1, 1, (400, 1)).astype(np.float32)
    for action in actions:
        obs_a, *_ = a.step(action)
        obs_b, *_ = b.step(action)
        obs_v, *_ = venv.step(np.repeat(action[None], 2, axis=0))
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_allclose(obs_a, obs_v[0], rtol=1e-6, atol=1e-9)


def test_sensors_do_not_shift_the_episodes_drawn():
    """Sensor noise and biases come from the car's generator, the episodes from its spawned children: the
    same seed drives the same scenarios with full-state and with production sensors."""
    sequences = []
    for sensors in ("full_state", "production"):
        env = gym.make("AARB/Mixed-v2", sensors=sensors)
        env.reset(seed=3)
        drawn = []
        for _ in range(6):
            drawn.append(env.unwrapped.fleet.scenarios[0])
            for _ in range(5):
                env.step(np.zeros(1, np.float32))
            env.reset()
        sequences.append(drawn)
    assert sequences[0] == sequences[1]
    assert len({s.name for s in sequences[0]}) > 1


def test_compiled_and_numpy_steps_give_the_same_sensor_readings():
    """Three production cars on mixed episodes, past their ends (autoresets), both backends."""
    runs = []
    for backend in ("numba", "numpy"):
        venv = gym.make_vec("AARB/Mixed-v2", num_envs=3, vectorization_mode="vector_entry_point", backend=backend,
                            sensors="production", preview_s=0.5)
        obs, _ = venv.reset(seed=0)
        rng = np.random.default_rng(5)
        rows = [obs]
        for _ in range(750):
            obs, *_ = venv.step(rng.uniform(-1, 1, (3, 1)).astype(np.float32))
            rows.append(obs)
        runs.append(np.array(rows))
    np.testing.assert_allclose(runs[0], runs[1], rtol=1e-6, atol=1e-9)


def test_bad_sensor_options_raise_naming_them():
    with pytest.raises(ValueError, match=r"observation=.*sensors='production' are both given"):
        make_config(sensors="production", observation=["roll"])
    with pytest.raises(ValueError, match=r"sensor_noise=0.1 and sensors='production' are both given"):
        make_config(sensors="production", sensor_noise=0.1)
    with pytest.raises(ValueError, match=r"sensors='lidar' is not allowed; allowed: \['full_state', 'production'"):
        make_config(sensors="lidar")
    with pytest.raises(ValueError, match=r"sensors=.*allowed"):
        make_config(sensors=["production"])
    with pytest.raises(ValueError, match="noise_std=-1"):
        Sensor("x", "roll", "rad", 1.0, -1.0, 0.0, 0.0, 0.0, "test")
    with pytest.raises(ValueError, match="wheel='front'"):
        Sensor("x", "yaw_rate", "m/s", 1.0, 0.0, 0.0, 0.0, 0.0, "test", wheel="front")
    env = gym.make_vec("AARB/Bump-v2", num_envs=2, vectorization_mode="vector_entry_point", sensors="production")
    env.reset(seed=0)
    fleet = env.unwrapped.fleet if hasattr(env, "unwrapped") else env.fleet
    with pytest.raises(ValueError, match="name the cars"):
        fleet.add_noise(fleet.observe()[:1], [np.random.default_rng(0)])
    # the resolved config round-trips (every option passed back, as agents.envspec does)
    config = make_config(sensors="production")
    assert make_config(**{k: getattr(config, k) for k in config.__dataclass_fields__}) == config
