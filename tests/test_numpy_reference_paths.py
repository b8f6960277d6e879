"""The numpy stepping path (``backend="numpy"``, the compiled kernel's reference) where the other tests do not take
it: a fleet of two different vehicles with a driver who reacts at once or one control period late, a torque of the
wrong shape, and a car whose state runs away (reported as diverged, for good, and not warned about)."""

import warnings

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.physics.simulator import DIVERGENCE_BOUND, SimulationError


def _run(backend: str, delay_s: float, steps: int = 500) -> np.ndarray:
    envs = gym.make_vec("AARB/Bump-v2", num_envs=2, vectorization_mode="vector_entry_point", backend=backend,
                        driver="in_loop", driver_delay_s=delay_s, randomize={"mass_scale": [0.8, 1.2]})
    obs, _ = envs.reset(seed=3, options={"scenario": ["corner", "bump"]})
    rng = np.random.default_rng(1)
    rows = []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = envs.step(rng.uniform(-1, 1, (2, 1)).astype(np.float32))
        rows.append(np.concatenate([obs.ravel(), reward, info["signals"]["steering_wheel_torque"]]))
    return np.array(rows)


@pytest.mark.parametrize("delay_s", [0.0, 0.01])
def test_two_vehicles_with_a_prompt_or_one_period_late_driver_step_as_the_kernel_does(delay_s):
    compiled, reference = _run("numba", delay_s), _run("numpy", delay_s)
    scale = np.maximum(np.abs(reference).max(axis=0), 1e-5)
    np.testing.assert_array_less(np.abs(compiled - reference) / scale, 1e-10)
    assert np.abs(reference[:, -1]).max() > 0.1  # the driver steers (N m at the wheel)


def _simulator(num_envs: int = 2):
    envs = gym.make_vec("AARB/Bump-v2", num_envs=num_envs, vectorization_mode="vector_entry_point", backend="numpy")
    envs.reset(seed=0)
    return envs.unwrapped.fleet.sim


def test_a_torque_of_the_wrong_shape_is_named_with_both_shapes():
    sim = _simulator()
    with pytest.raises(SimulationError, match=r"^roll_torque_nm must have shape \(2,\), got \(3,\)$"):
        sim.step(np.zeros(3))
    with pytest.raises(SimulationError, match=r"^roll_torque_nm must be finite, got \[0\.0, nan\]$"):
        sim.step(np.array([0.0, np.nan]))


def test_a_runaway_state_is_diverged_for_good_and_not_warned_about():
    sim = _simulator()
    sim.state[0] = 1e308 * np.where(np.arange(sim.state.shape[1]) % 2, 1.0, -1.0)  # overflows: inf, inf - inf
    sim.state[1, 0] = 2 * DIVERGENCE_BOUND  # finite, beyond the bound
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim.step(np.zeros(2))
        assert sim.diverged.tolist() == [True, True]
        sim.state[:] = 0.0  # even back at rest the episode stays diverged
        sim.step(np.zeros(2))
    assert sim.diverged.tolist() == [True, True]


def test_a_simulator_stepped_past_its_episode_s_end_holds_the_last_inputs():
    """The env truncates at the end; a simulator driven on reads the episode's last row of inputs."""
    sim = _simulator(num_envs=1)
    for _ in range(int(sim.capacity) + 3):
        sim.step(np.zeros(1))
    assert int(sim.step_index[0]) == int(sim.capacity) + 3 and not sim.diverged[0]
