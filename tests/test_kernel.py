"""The compiled step (``aarb_env.kernel.linear``) against the numpy reference: whole episodes, every fidelity, both
driver modes, every kind of scenario, scalar and batched, with randomised vehicles."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.physics.fidelities import FIDELITIES

SCENARIOS = ("bump", "double_bump", "bank", "crown", "rough_road", "gust", "corner")


def _close(compiled: np.ndarray, reference: np.ndarray, what: str) -> None:
    """Equal to 1e-10 relative, each column against its own magnitude over the episode (a signal that
    crosses zero is compared at its scale, not at the crossing)."""
    assert compiled.shape == reference.shape
    # roundoff around an exact zero: a column that stays below 1e-4 over the episode (e.g. the pitch of a
    # left-right symmetric event, ~1e-15 observation units after hundreds of steps of sums in a different order)
    # is compared at that floor
    scale = np.maximum(np.max(np.abs(reference), axis=0, keepdims=True), 1e-4)
    error = np.abs(compiled - reference) / (np.abs(reference) + scale + 1e-300)
    step, column = np.unravel_index(np.argmax(error), error.shape)
    assert error.max() <= 1e-10, (f"{what}: step {step}, column {column}: {compiled[step, column]!r} vs "
                                  f"{reference[step, column]!r} (relative {error.max():.2e})")


def _scalar_episode(backend: str, steps: int, **kwargs) -> np.ndarray:
    env = gym.make("AARB/Mixed-v2", backend=backend, **kwargs)
    obs, _ = env.reset(seed=7)
    rng = np.random.default_rng(3)
    rows = []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1.2, 1.2, 1).astype(np.float32))
        signals = info["signals"]
        rows.append([reward, info["cost"], terminated, truncated, *obs, *info["rewards"].values(),
                     signals["steering_wheel_torque"], signals["wheel_load_fl"], signals["yaw_rate_error"]])
        if terminated or truncated:
            env.reset()
    return np.array(rows, dtype=float)


LINEAR = [f for f in FIDELITIES if f != "nonlinear"]
EVERY_FIDELITY = LINEAR + [pytest.param("nonlinear", marks=pytest.mark.slow)]
STEPS = {"design": 3000, "full": 3000, "nonlinear": 800}


@pytest.mark.parametrize("fidelity", EVERY_FIDELITY)
@pytest.mark.parametrize("driver", ["in_loop", "hands_off"])
def test_scalar_episodes_equal_the_reference_with_randomised_vehicles(fidelity, driver):
    """Several ``mixed`` episodes (every kind of scenario shows up) with random vehicles and the road preview."""
    options = dict(fidelity=fidelity, driver=driver, preview_s=0.5, randomize={"mass_scale": [0.8, 1.2],
                   "speed_kmh": [70, 130], "steering_friction_nm": [1.0, 3.0]})
    steps = STEPS[fidelity]
    _close(_scalar_episode("numba", steps, **options), _scalar_episode("numpy", steps, **options),
           f"{fidelity}/{driver}")


def _batched_run(backend: str, fidelity: str, driver: str, steps: int) -> np.ndarray:
    envs = gym.make_vec("AARB/Bump-v2", num_envs=len(SCENARIOS), vectorization_mode="vector_entry_point",
                        backend=backend, fidelity=fidelity, driver=driver, sensor_noise=0.01)
    obs, _ = envs.reset(seed=0, options={"scenario": list(SCENARIOS)})
    rng = np.random.default_rng(5)
    rows = []
    for _ in range(steps):
        actions = rng.uniform(-1, 1, (len(SCENARIOS), 1)).astype(np.float32)
        obs, reward, terminated, truncated, info = envs.step(actions)
        rows.append(np.concatenate([reward, terminated, truncated, obs.ravel(), info["cost"],
                                    info["signals"]["kingpin_moment"], info["signals"]["roll_torque"]]))
    return np.array(rows, dtype=float)


@pytest.mark.parametrize("fidelity", EVERY_FIDELITY)
@pytest.mark.parametrize("driver", ["in_loop", "hands_off"])
def test_batched_cars_on_every_scenario_equal_the_reference(fidelity, driver):
    """One car per scenario kind, past their ends (autoresets), with sensor noise."""
    steps = 1100 if fidelity != "nonlinear" else 700
    _close(_batched_run("numba", fidelity, driver, steps), _batched_run("numpy", fidelity, driver, steps),
           f"{fidelity}/{driver}")


def test_a_bad_action_raises_and_steps_nothing():
    env = gym.make("AARB/Bump-v2")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan], dtype=np.float32))
    assert env.unwrapped.oracle.step_index(0) == 0
