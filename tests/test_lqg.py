"""LQG and the speed-scheduled LQR: the Kalman filter against independent solutions, the estimate's
convergence, the closed loops on production sensors, the full-state limit and bad options."""

import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env.envs.metrics import run_episode, run_episodes
from aarb_env.physics.plant import REDUCED_STATES
from aarb_env.physics.units import KMH
from baselines.kalman import DesignModel, discretise
from baselines.lpv_lqr import DESIGN_SPEEDS_KMH


def test_kalman_gain_is_the_discrete_riccati_solution():
    """P from scipy's DARE solver, M = P H' (H P H' + R)^-1, python-control's predictor gain L = F M; the
    process noise's Van Loan integral against a quadrature."""
    env = gym.make("AARB/Bump-v2", sensors="production")
    kf = baselines.make("lqg", env).filter
    P = scipy.linalg.solve_discrete_are(kf.F.T, kf.H.T, kf.Q, kf.R)
    np.testing.assert_allclose(kf.P, P, rtol=1e-6, atol=1e-9 * np.abs(P).max())
    M = P @ kf.H.T @ np.linalg.inv(kf.H @ P @ kf.H.T + kf.R)
    np.testing.assert_allclose(kf.gain, M, rtol=1e-5, atol=1e-8 * np.abs(M).max())
    np.testing.assert_allclose(kf.predictor_gain, kf.F @ M, rtol=1e-5, atol=1e-8 * np.abs(M).max())
    assert np.all(np.abs(kf.poles) < 1)
    model, dt = kf.model, env.unwrapped.dt
    _, _, Qd = discretise(model, dt)
    s = np.linspace(0.0, dt, 401)
    integrand = [scipy.linalg.expm(model.A * t) @ model.G @ model.Q @ model.G.T @ scipy.linalg.expm(model.A.T * t)
                 for t in s]
    np.testing.assert_allclose(Qd, scipy.integrate.simpson(np.array(integrand), x=s, axis=0), rtol=1e-6,
                               atol=1e-9 * np.abs(Qd).max())


def test_ride_heights_are_the_models_suspension_extensions():
    """z - l_i pitch + y_i roll - z_road,i (a, b, w of the vehicle) equals the plant's extension output."""
    env = gym.make("AARB/Bump-v2")
    model = DesignModel(env.unwrapped.design_spec.params, env.unwrapped.design_spec.params.speed_mps)
    for wheel in ("fl", "fr", "rl", "rr"):
        row, feedthrough = model.output(f"extension_{wheel}")
        np.testing.assert_allclose(model.ride_height(wheel), row, atol=1e-12)
        np.testing.assert_array_equal(feedthrough, 0.0)


def test_the_estimate_converges_to_the_design_models_states():
    """Noise-free, latency-free production sensors on the design fidelity: after the bump has passed, the
    filter's estimate of every design-model state is within 3 % of the state's peak, and still shrinking."""
    env = gym.make("AARB/Bump-v2", sensors="production_ideal", fidelity="design")
    policy = baselines.make("lqg", env)
    obs, _ = env.reset(seed=0)
    policy.reset()
    errors, states = [], []
    while True:
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        truth = np.array([info["signals"][name] for name in REDUCED_STATES])
        errors.append(np.abs(policy.estimate()[0, :len(REDUCED_STATES)] - truth))
        states.append(np.abs(truth))
        if terminated or truncated:
            break
    errors, peak = np.array(errors), np.max(states, axis=0)
    assert np.all(errors[-100:].max(axis=0) < 0.03 * peak), errors[-100:].max(axis=0) / peak
    assert np.all(errors[-100:].max(axis=0) < errors[150:250].max(axis=0))


def _ratios(env, name: str, seeds, **options) -> np.ndarray:
    passive = np.array([run_episode(env, baselines.make("passive", env), seed=s)["cost"] for s in seeds])
    cost = np.array([run_episode(env, baselines.make(name, env, **options), seed=s)["cost"] for s in seeds])
    return cost / passive


@pytest.mark.slow
@pytest.mark.parametrize("name", ["lqg", "lpv_lqr"])
def test_production_sensors_beat_the_passive_car_on_a_bump(name):
    """Driver in the loop, the torque's weight x10 (the default reward's R makes even the full-state LQR 1.10x
    the passive car here; the benchmark's tuned baselines take R x30-100): every seed below the passive car."""
    env = gym.make("AARB/Bump-v2", driver="in_loop", sensors="production")
    ratios = _ratios(env, name, range(3), torque_weight_scale=10.0)
    assert np.all(ratios < 1.0), ratios


@pytest.mark.slow
def test_the_lane_camera_keeps_the_hands_off_lqg_in_its_lane():
    """Hands off, the passive car leaves its lane on the bank and pays 300 times LQG's cost in the corner; LQG
    reads the lane from the production camera (15 frames/s, 100 ms late, with its noise and offsets) and keeps
    the car within 0.2 m of the centre on every seed."""
    for scenario in ("bank", "corner"):
        kwargs = dict(scenario=scenario, driver="hands_off", sensors="production")
        # the three seeds as one fleet, car i driving seed i's episode (test_a_batch_drives_as_the_scalar_env)
        venv = gym.make_vec("AARB/Bump-v2", num_envs=3, vectorization_mode="vector_entry_point", **kwargs)
        lqg = run_episodes(venv, baselines.make("lqg", venv), seeds=[0, 1, 2])
        env = gym.make("AARB/Bump-v2", **kwargs)
        passive = run_episode(env, baselines.make("passive", env), seed=0)
        assert all(k["terminated"] == 0 and k["peak_lateral_deviation_m"] < 0.2 for k in lqg), (scenario, lqg)
        assert passive["penalised_cost"] > 30 * max(k["penalised_cost"] for k in lqg), (scenario, passive, lqg)


@pytest.mark.slow
def test_on_full_state_envs_lqg_is_lqr_without_noise_and_filters_the_noise():
    env = gym.make("AARB/Bump-v2", driver="hands_off")
    lqg, lqr = baselines.make("lqg", env), baselines.make("lqr", env)
    assert lqg.filter is None
    np.testing.assert_array_equal(lqg.gain, lqr.gain)
    obs, _ = env.reset(seed=0)
    for _ in range(300):
        action, _ = lqg.predict(obs)
        np.testing.assert_array_equal(action, lqr.predict(obs)[0])
        obs, *_ = env.step(action)
    noisy = gym.make("AARB/Bump-v2", driver="in_loop", sensor_noise=0.01)
    assert baselines.make("lqg", noisy).filter is not None
    cost = {name: np.mean([run_episode(noisy, baselines.make(name, noisy), seed=s)["cost"] for s in range(3)])
            for name in ("lqr", "lqg")}
    assert cost["lqg"] <= cost["lqr"], cost


def test_speed_scheduled_gains_equal_each_speeds_lqr():
    for driver in ("hands_off", "in_loop"):
        lpv = baselines.make("lpv_lqr", gym.make("AARB/Bump-v2", driver=driver))
        for i, kmh in enumerate(DESIGN_SPEEDS_KMH):
            lqr = baselines.make("lqr", gym.make("AARB/Bump-v2", driver=driver, speed_kmh=kmh))
            np.testing.assert_allclose(lpv.gains[i], lqr.gain, rtol=1e-12, atol=0)
            np.testing.assert_allclose(lpv.gain_at(np.array([kmh * KMH]))[0], lqr.gain[0], rtol=1e-12)
        speeds = lpv.design_speeds_mps
        middle = lpv.gain_at(np.array([(speeds[0] + speeds[1]) / 2, 10.0, 60.0]))
        np.testing.assert_allclose(middle[0], (lpv.gains[0, 0] + lpv.gains[1, 0]) / 2, rtol=1e-12)
        np.testing.assert_allclose(middle[1:], lpv.gains[[0, -1], 0], rtol=1e-12)  # held beyond the grid


def test_production_lpv_reads_its_speed_from_the_wheels():
    env = gym.make("AARB/Bump-v2", sensors="production", speed_kmh=80.0)
    lpv = baselines.make("lpv_lqr", env)
    obs, _ = env.reset(seed=0)
    values = dict(zip(env.unwrapped.observation_names, obs * env.unwrapped.observation_scales))
    speed = lpv.measured_speed({k: np.atleast_1d(v) for k, v in values.items()})
    np.testing.assert_allclose(speed, 80.0 * KMH, atol=0.05)
    lqr80 = baselines.make("lqg", env).gain
    np.testing.assert_allclose(lpv.gain_at(np.array([80.0 * KMH]))[0], lqr80[0], rtol=1e-12)


def test_a_batch_drives_as_the_scalar_env():
    venv = gym.make_vec("AARB/Bump-v2", num_envs=2, vectorization_mode="vector_entry_point", sensors="production")
    env = gym.make("AARB/Bump-v2", sensors="production")
    batch = run_episodes(venv, baselines.make("lqg", venv), seeds=[0, 1])
    for seed, kpis in zip((0, 1), batch):
        assert kpis["cost"] == pytest.approx(run_episode(env, baselines.make("lqg", env), seed=seed)["cost"], rel=1e-9)


def test_bad_options_raise_naming_them():
    env = gym.make("AARB/Bump-v2", sensors="production")
    cases = (({"integral": "yes"}, r"integral='yes'"), ({"process_noise_scale": 0.0}, "process_noise_scale=0.0"),
             ({"calibration_s": 3.0}, r"calibration_s=3.0; allowed: a number of seconds in \[0, 2.0\]"),
             ({"calibration_s": True}, "calibration_s=True"), ({"tuning": "fast"}, "tuning='fast'"),
             ({"torque_weight_scale": -1}, "torque_weight_scale=-1"),
             ({"bogus": 1}, r"unknown option\(s\) \['bogus'\]"))
    for options, match in cases:
        with pytest.raises(ValueError, match=match):
            baselines.make("lqg", env, **options)
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['integral'\] for 'lpv_lqr'"):
        baselines.make("lpv_lqr", env, integral=True)
    with pytest.raises(ValueError, match="use a state estimate: 'lqg' or 'lpv_lqr'"):
        baselines.make("lqr", env)
    partial = gym.make("AARB/Bump-v2", observation=["roll", "roll_rate", "v_y", "yaw_rate", "yaw_rate_ref"])
    assert run_episode(partial, baselines.make("lqg", partial), seed=0)["cost"] < 0.5 * run_episode(
        partial, baselines.make("passive", partial), seed=0)["cost"]
    with pytest.raises(ValueError, match="needs some of the design model's states"):
        baselines.make("lqg", gym.make("AARB/Bump-v2", observation=["yaw_rate_ref", "roll_torque"]))


def test_between_design_speeds_the_torque_is_the_neighbours_mean():
    """At 90 km/h, halfway between the design speeds 80 and 100 km/h, the scheduled gain is the two LQR gains'
    mean, and the torque, linear in the gain on the same measured state, the mean of the two LQRs' torques."""
    env = gym.make("AARB/Bump-v2", driver="in_loop", speed_kmh=90.0)
    lpv = baselines.make("lpv_lqr", env)
    neighbours = [baselines.make("lqr", gym.make("AARB/Bump-v2", driver="in_loop", speed_kmh=kmh)) for kmh in (80, 100)]
    obs, _ = env.reset(seed=0)
    torques = []
    for _ in range(150):
        action, _ = lpv.predict(obs)
        expected = np.mean([policy.predict(obs)[0] for policy in neighbours], axis=0)
        np.testing.assert_allclose(action, expected, rtol=1e-5, atol=1e-7)
        torques.append(abs(float(action[0])))
        obs, *_ = env.step(action)
    assert max(torques) > 0.01  # the bump was met


@pytest.mark.parametrize("name", ["lqg", "lpv_lqr"])
def test_an_episode_start_restarts_only_its_own_car(name):
    """Two cars on production sensors: after 120 periods car 0's episode starts again. Its filter, offsets,
    calibration and torque history restart (it acts as a new controller would on the same readings); car 1
    goes on as if nothing happened."""
    venv = gym.make_vec("AARB/Bump-v2", num_envs=2, vectorization_mode="vector_entry_point", sensors="production")
    restarted, fresh, untouched = (baselines.make(name, venv) for _ in range(3))
    obs, _ = venv.reset(seed=0)
    for k in range(200):
        starts = np.array([k == 120, False])
        action, _ = restarted.predict(obs, episode_start=starts)
        if k >= 120:
            np.testing.assert_array_equal(action[0], fresh.predict(obs)[0][0])
        np.testing.assert_array_equal(action[1], untouched.predict(obs)[0][1])
        obs, *_ = venv.step(action)
    assert np.abs(action).max() > 0.0
