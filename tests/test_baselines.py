"""Classical baselines: designs against their textbook solutions, stability, and the clairvoyant floor."""


import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg

import aarb_env
import baselines
from aarb_env.envs.metrics import run_episode


def test_lqr_gain_is_the_riccati_solution():
    env = gym.make("AARB/Bump-v2", driver="hands_off")
    policy = baselines.make("lqr", env)
    from baselines.base import design_model, with_lane
    A, B = with_lane(*design_model(policy), policy.params.speed_mps)
    P = scipy.linalg.solve_continuous_are(A, B, policy.Q, policy.R)
    np.testing.assert_allclose(policy.gain, np.linalg.solve(policy.R, B.T @ P), rtol=1e-6, atol=1e-9)



THESIS_LQI_Q = {  # thesis 3.3, tables 3.3.1-3.3.6: the LQI's Q on (z, z', pitch, pitch', roll, roll', v_y, r, int r)
    ("in_loop", "setup1", "roll"): {4: 5e7, 8: 1.0}, ("in_loop", "setup1", "yaw_rate"): {7: 2e6, 8: 2e4},
    ("in_loop", "setup2", "roll"): {4: 5e7, 8: 1.0}, ("in_loop", "setup2", "yaw_rate"): {7: 2e6, 8: 2e4},
    ("hands_off", "setup1", "yaw_rate"): {7: 5e4, 8: 5e6}, ("hands_off", "setup2", "yaw_rate"): {7: 5e4, 8: 5e4},
}


def _augmented(A, B):
    """The design model with the integral of the yaw-rate error appended (thesis eqs. 3.5-3.7)."""
    A_aug = np.zeros((9, 9))
    A_aug[:8, :8], A_aug[8, 7] = A, 1.0  # yaw_rate is the 8th state
    return A_aug, np.vstack([B, [[0.0]]])


@pytest.mark.parametrize("driver,setup,weighting", sorted(THESIS_LQI_Q))
def test_thesis_lqi_gain_is_the_riccati_solution_on_the_tables_weights(driver, setup, weighting):
    from baselines.base import design_model
    env = gym.make("AARB/Bump-v2", driver=driver, setup=setup)
    policy = baselines.make("lqi", env, tuning="thesis", weighting=weighting, torque_weight_scale=2.0)
    q = np.ones(9)
    for i, value in THESIS_LQI_Q[(driver, setup, weighting)].items():
        q[i] = value
    np.testing.assert_array_equal(np.diag(policy.Q), q)
    np.testing.assert_array_equal(policy.R, [[2.0 * 0.001]])  # R = 0.001 (3.3), times the scale
    A, B = _augmented(*design_model(policy))
    P = scipy.linalg.solve_continuous_are(A, B, np.diag(q), policy.R)
    np.testing.assert_allclose(policy.gain, np.linalg.solve(policy.R, B.T @ P), rtol=1e-6, atol=1e-9)
    assert np.all(np.linalg.eigvals(A - B @ policy.gain).real < 0)


@pytest.mark.parametrize("driver", ["hands_off", "in_loop"])
def test_reward_lqi_weights_are_the_rewards_and_its_torque_acts_on_the_yaw_rate_error(driver):
    """Q from the reward's roll, yaw-rate-error and heading weights (the heading on the integral of the yaw-rate
    error); a reward without yaw terms takes the thesis's ratios 2e6/0.001 and 2e4/0.001 times its R. The torque
    is -K [x with the yaw rate minus its reference; the env's integral]."""
    from aarb_env.episode.rewards import quadratic_weights
    from baselines.base import design_model
    env = gym.make("AARB/Bump-v2", driver=driver)
    policy = baselines.make("lqi", env)
    w = quadratic_weights(policy.config.weights)
    R = w["roll_torque"]
    expected = np.zeros(9)
    expected[4], expected[7], expected[8] = w.get("roll", 0.0), w.get("yaw_rate_error", 0.0), w.get("heading", 0.0)
    if expected[7] == expected[8] == 0.0:
        expected[7], expected[8] = 2e6 / 0.001 * R, 2e4 / 0.001 * R
    assert expected[7] > 0 and expected[8] > 0
    np.testing.assert_allclose(np.diag(policy.Q), expected, rtol=1e-12)
    A, B = _augmented(*design_model(policy))
    P = scipy.linalg.solve_continuous_are(A, B, policy.Q, policy.R)
    np.testing.assert_allclose(policy.gain, np.linalg.solve(policy.R, B.T @ P), rtol=1e-6, atol=1e-9)
    obs, _ = env.reset(seed=0)
    for _ in range(120):
        action, _ = policy.predict(obs)
        v = dict(zip(policy.observation_names, obs * policy.observation_scales))
        x = np.array([v[n] for n in policy.state_names])
        x[7] -= v["yaw_rate_ref"]
        np.testing.assert_allclose(action[0], np.clip(-(policy.gain @ x) / policy.max_torque_nm, -1, 1), rtol=1e-5,
                                   atol=1e-7)
        obs, *_ = env.step(action)
    assert abs(float(action[0])) > 1e-4

@pytest.mark.slow
@pytest.mark.parametrize("speed_kmh", [60, 100, 140])
@pytest.mark.parametrize("setup", ["setup1", "setup2"])
def test_every_baseline_closes_a_stable_loop(setup, speed_kmh):
    """After a bump the car settles (design fidelity, both drivers): no growing oscillation. Not with setup 2
    hands off (``test_setup2_hands_off_runs_away_on_its_locked_wheel_design_model``)."""
    for driver in ("hands_off", "in_loop") if setup == "setup1" else ("in_loop",):
        env = gym.make("AARB/Bump-v2", driver=driver, setup=setup, speed_kmh=speed_kmh)
        for name, options in (("lqr", {}), ("lqi", {}), ("lqr", {"tuning": "thesis"}), ("lqi", {"tuning": "thesis"}),
                              ("clairvoyant", {})):
            policy = baselines.make(name, env, **options)
            assert np.all(np.real(getattr(policy, "closed_loop_poles", [-1.0])) < 0)
            obs, _ = env.reset(seed=0)
            policy.reset()
            rates = []
            while True:
                action, _ = policy.predict(obs)
                obs, _, terminated, truncated, info = env.step(action)
                rates.append([info["signals"]["roll_rate"], info["signals"]["yaw_rate"]])
                if terminated or truncated:
                    break
            assert not terminated, (name, options, driver)
            rates = np.abs(np.array(rates))
            assert np.all(rates[-50:].max(axis=0) < 0.2 * rates.max(axis=0) + 1e-6), (name, options, driver)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="a known limitation: the baselines' design model holds the steering wheel")
def test_setup2_hands_off_runs_away_on_its_locked_wheel_design_model():
    """Hands off with setup 2 the wheel yields to the bar's kingpin moment (the rack friction's describing
    function) and the lean's yaw outweighs the reversed roll steer, so the car yaws with the torque, while the
    8-state design model (thesis eq. 2.44, steering wheel held) says against it: LQR's feedback has the wrong
    sign, and its torque runs to the 2000 N m limit after the bump (roll -5.2 deg, yaw rate 3.3e-3 rad/s). A
    design model with the steering states would close this loop; until then this test fails, as it should."""
    env = gym.make("AARB/Bump-v2", driver="hands_off", setup="setup2")
    policy = baselines.make("lqr", env)
    obs, _ = env.reset(seed=0)
    torques = []
    while True:
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        torques.append(abs(info["signals"]["roll_torque"]))
        if terminated or truncated:
            break
    assert max(torques[-50:]) < 1000.0  # N m, half the limit


NON_TERMINATING = [("AARB/Bump-v2", "hands_off"), ("AARB/Bump-v2", "in_loop"), ("AARB/DoubleBump-v2", "in_loop"),
                   ("AARB/DoubleBump-v2", "hands_off"), ("AARB/Bank-v2", "in_loop"), ("AARB/Crown-v2", "in_loop"),
                   ("AARB/Corner-v2", "in_loop"), ("AARB/Corner-v2", "hands_off"), ("AARB/Gust-v2", "in_loop"),
                   ("AARB/RoughRoad-v2", "in_loop"), ("AARB/RoughRoad-v2", "hands_off")]


@pytest.mark.slow
@pytest.mark.parametrize("env_id, driver", NON_TERMINATING)
def test_clairvoyant_cost_is_the_floor(env_id, driver):
    env = gym.make(env_id, driver=driver)
    results = {name: run_episode(env, baselines.make(name, env), seed=1) for name in ("passive", "lqr", "lqi")}
    clairvoyant = baselines.make("clairvoyant", env)
    floor = run_episode(env, clairvoyant, seed=1)
    assert not floor["terminated"]
    assert floor["cost"] == pytest.approx(clairvoyant.predicted_cost(), rel=1e-6)
    for name, result in results.items():
        if not result["terminated"]:
            assert floor["cost"] <= result["cost"] * (1 + 1e-9), name


def test_another_observation_set_works_or_fails_clearly():
    shuffled = list(reversed(aarb_env.episode.config.DEFAULT_OBSERVATION))
    a = gym.make("AARB/Bank-v2")
    b = gym.make("AARB/Bank-v2", observation=shuffled)
    pa, pb = baselines.make("lqi", a), baselines.make("lqi", b)
    obs_a, _ = a.reset(seed=0)
    obs_b, _ = b.reset(seed=0)
    for _ in range(300):
        act_a, _ = pa.predict(obs_a)
        act_b, _ = pb.predict(obs_b)
        np.testing.assert_allclose(act_a, act_b, rtol=1e-6, atol=1e-7)
        obs_a, *_ = a.step(act_a)
        obs_b, *_ = b.step(act_b)
    narrow = gym.make("AARB/Bank-v2", observation=["roll", "yaw_rate"])
    with pytest.raises(ValueError, match=r"lqr needs the observation entries \['z', 'z_dot'"):
        baselines.make("lqr", narrow)


def test_make_rejects_unknown_names_and_options():
    env = gym.make("AARB/Bump-v2")
    with pytest.raises(ValueError, match=r"unknown baseline 'pid'; known: \['passive', 'lqr'"):
        baselines.make("pid", env)
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['gain'\] for 'lqr'; "
                                         r"allowed: \['tuning', 'weighting', 'torque_weight_scale'\]"):
        baselines.make("lqr", env, gain=3)
    with pytest.raises(ValueError, match=r"tuning='magic'; allowed: \['reward', 'thesis'\]"):
        baselines.make("lqr", env, tuning="magic")


def test_batched_predict_matches_single():
    env = gym.make("AARB/Bank-v2")
    policy = baselines.make("lqr", env)
    obs = np.random.default_rng(0).normal(size=(5, env.observation_space.shape[0])).astype(np.float32)
    batch, _ = policy.predict(obs)
    assert batch.shape == (5, 1)
    for i in range(5):
        np.testing.assert_allclose(policy.predict(obs[i])[0], batch[i], rtol=1e-6)


@pytest.mark.long
@pytest.mark.slow
def test_nonlinear_clairvoyant_improves_on_its_linear_twin_and_predicts_its_cost():
    """On the nonlinear plant the twin's linear law costs more than the passive car in the loop (the rack
    friction sticks where the twin's linearised friction relaxes); iterative LQR on the nonlinear plant
    brings the floor below both, and its predicted cost is the env's realised one."""
    env = gym.make("AARB/Bump-v2", driver="in_loop", setup="setup2", fidelity="nonlinear")
    passive = run_episode(env, baselines.make("passive", env), seed=0)["cost"]
    clairvoyant = baselines.make("clairvoyant", env)
    floor = run_episode(env, clairvoyant, seed=0)
    law = clairvoyant.plan(0)
    assert law.iterations >= 1 and not law.ended
    assert law.twin_cost > passive
    assert floor["cost"] == pytest.approx(clairvoyant.predicted_cost(), rel=1e-9)
    assert floor["cost"] < passive / 1.3


def test_the_clairvoyant_reads_through_the_wrappers_and_defaults_to_car_0():
    """Made on gym.make's wrapped env it finds the oracle under the wrappers, and drives the episode the native
    vector env's car 0 drives at the same cost; the planner's and the state's car default to 0."""
    from aarb_env.envs.vector import AARBVectorEnv
    from aarb_env.optimal.lq import EpisodeLQ, augmented_state

    env = gym.make("AARB/Mixed-v2", driver="hands_off")
    wrapped = run_episode(env, baselines.make("clairvoyant", env), seed=3)["cost"]
    venv = AARBVectorEnv(num_envs=2, scenario="mixed", driver="hands_off")
    policy = baselines.make("clairvoyant", venv)
    venv.reset(seed=[3, 4])
    fleet = venv.fleet
    assert EpisodeLQ(fleet).cost_from_rest == EpisodeLQ(fleet, 0).cost_from_rest == policy.predicted_cost()
    assert policy.predicted_cost() != policy.predicted_cost(1)
    assert wrapped == pytest.approx(policy.predicted_cost(), rel=1e-6)
    for _ in range(150):  # the two cars' episodes part
        venv.step(np.zeros((2, 1), dtype=np.float32))
    np.testing.assert_array_equal(augmented_state(fleet), augmented_state(fleet, 0))
    assert not np.array_equal(augmented_state(fleet), augmented_state(fleet, 1))
