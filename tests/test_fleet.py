"""The fleet's books per step (both backends), the price of divergence and the actions it accepts."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.episode.rewards import TERM_BOUNDS, TERMS, CostModel


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_each_step_keeps_its_books_and_a_reset_clears_them(backend):
    """On the compiled step and on its numpy reference: the yaw-rate error is yaw rate - reference, its integral
    is the running sum times dt (in info and in the observation), the reward is -(cost) plus the termination
    penalty over the reference cost, the episode's cost is the sum of the steps' costs; a reset zeroes the books."""
    names = ("yaw_rate_error", "yaw_rate_error_integral", "previous_action")
    env = gym.make("AARB/Mixed-v2", driver="hands_off", backend=backend, observation=names)
    fleet, dt = env.unwrapped.fleet, env.unwrapped.dt
    scales = np.asarray(env.unwrapped.observation_scales)[:3]
    for _ in range(2):
        env.reset(seed=0, options={"scenario": "corner"})  # a yaw-rate reference; the car leaves its lane
        integral_rad, episode_cost = 0.0, 0.0
        while True:
            obs, reward, terminated, truncated, info = env.step(np.array([0.3], dtype=np.float32))
            signals = info["signals"]
            error_radps = signals["yaw_rate"] - signals["yaw_rate_ref"]
            integral_rad += error_radps * dt
            episode_cost += info["cost"]
            assert signals["yaw_rate_error"] == pytest.approx(error_radps, rel=1e-12, abs=1e-15)
            assert signals["yaw_rate_error_integral"] == pytest.approx(integral_rad, rel=1e-9, abs=1e-15)
            np.testing.assert_allclose(obs[:3] * scales, [error_radps, integral_rad, 0.3], rtol=1e-5, atol=1e-9)
            np.testing.assert_allclose(fleet.observe()[0], obs, rtol=1e-6, atol=1e-7)  # read again, as a reset does
            penalty = fleet.termination_penalty if terminated else 0.0
            assert reward == pytest.approx((penalty - info["cost"]) / info["reference_cost"], rel=1e-6)
            assert reward == pytest.approx(sum(info["rewards"].values()) + info["termination_penalty"], rel=1e-6)
            if terminated or truncated:
                break
        assert terminated and 0 < info["reference_cost"] != 1 and np.any(signals["yaw_rate_ref"] != 0)
        assert info["termination_penalty"] == pytest.approx(fleet.termination_penalty / info["reference_cost"])
        assert fleet.episode_cost[0] == pytest.approx(episode_cost, rel=1e-12)


def test_a_diverged_car_or_a_cost_that_is_not_finite_costs_r_min():
    """CostModel.step_cost: the simulator's divergence flag and a non-finite cost both end the car at -r_min;
    r_min is the step cost with every term at its bound, and the termination penalty r_min / (1 - gamma)."""
    weights = {"roll": 1.0, "steering_wheel_torque": 0.5}
    model = CostModel(weights, dt=0.01, max_torque_nm=2000.0, gamma=0.99)
    at_bounds = 0.01 * sum(w * (TERM_BOUNDS[n] / TERMS[n].scale) ** 2 for n, w in weights.items())
    assert model.r_min == pytest.approx(-at_bounds, rel=1e-12)
    assert model.termination_penalty == pytest.approx(-at_bounds / 0.01, rel=1e-12)
    values = {"roll": np.array([0.01, 0.01, np.nan]), "steering_wheel_torque": np.array([1.0, 1.0, 1.0])}
    cost, term_cost, diverged = model.step_cost(lambda s: values[s], np.array([True, False, False]))
    assert diverged.tolist() == [True, False, True]
    assert cost[0] == cost[2] == -model.r_min > 0
    assert cost[1] == pytest.approx(term_cost[1].sum()) and 0 < cost[1] < -model.r_min


def test_a_wrong_action_shape_raises_naming_both_shapes():
    envs = AARBVectorEnv(num_envs=2)
    envs.reset(seed=0)
    for shape in ((2, 2), (4,), (3, 1)):
        with pytest.raises(ValueError, match=rf"action must have shape \(2, 1\).*got \({shape[0]},"):
            envs.step(np.zeros(shape, dtype=np.float32))


def test_a_non_finite_action_raises_naming_it_and_what_is_allowed():
    envs = AARBVectorEnv(num_envs=2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be finite \(NaN/inf given\): \[0\.0, inf\]; allowed: "
                                         r"\[-1, 1\], out-of-range values are clipped"):
        envs.step(np.array([[0.0], [np.inf]], dtype=np.float32))
