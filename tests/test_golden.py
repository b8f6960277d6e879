"""Golden trajectories: the env's episodes pinned to files, so that a change of the physics or of a dependency that
moves them (numpy, scipy, numba, the compiled kernels) fails here.

Three episodes per fidelity (``SCENARIOS``): the thesis's bump hands off with passive bars, the double bump in the
loop under LQR (``baselines.make("lqr", env)``), and a seeded randomised ``mixed`` episode with sensor noise under
random actions. Each golden file (``tests/data/golden/<fidelity>.npz``) holds, per episode, every tenth step's
observation, reward, raw cost and nine physical signals of ``info["signals"]`` (SI units), with the episode's length
and how it ended. Regenerate them (after a deliberate change of the physics, saying why in the commit) with

    python tests/test_golden.py --regenerate

Tolerance (``TOLERANCE``): each column within 1e-8 of its largest magnitude over the episode. The compiled step and
the numpy reference (``backend="numpy"``: another order of the sums, no fused multiply-adds) differ by at most
1.4e-13 of that on these episodes, the kind of difference another CPU, BLAS or libm makes; a 0.1 % change of the
front cornering stiffness moves every episode by 3e-4 or more (a change of one part in a million by 4e-7). Both are
tested here. The episode's length and how it ended must be equal.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.physics.vehicle import preset

GOLDEN = Path(__file__).resolve().parent / "data" / "golden"
FIDELITIES = ("design", "full", "nonlinear")
TOLERANCE = 1e-8
"""Largest deviation of a column from its golden values, as a fraction of the column's largest magnitude."""
DECIMATION = 10
"""Every DECIMATION-th step is kept (and the last)."""
SIGNALS = ("roll", "yaw_rate", "lateral_deviation", "steering_wheel_angle", "steering_wheel_torque", "roll_torque",
           "wheel_load_fl", "lateral_force_fl", "slip_angle_fl")
"""The ``info["signals"]`` kept beside the observation: rad, rad/s, m, rad, N m, N m, N, N, rad."""
RANDOMIZE = {"mass_scale": [0.8, 1.2], "speed_kmh": [60.0, 140.0], "cornering_stiffness_scale": [0.8, 1.2],
             "steering_friction_nm": [1.0, 3.0], "actuator_bandwidth_hz": [5.0, 20.0]}
SCENARIOS = {
    "bump_passive": ("AARB/Bump-v2", {}, "passive", 0),
    "double_bump_lqr": ("AARB/DoubleBump-v2", {}, "lqr", 0),
    "mixed_random": ("AARB/Mixed-v2", {"randomize": RANDOMIZE, "sensor_noise": 0.05}, "random", 7),
}
"""name: (env ID, options, policy, seed)."""


def trajectory(fidelity: str, name: str, max_steps: int | None = None, **options) -> dict[str, np.ndarray]:
    """One episode of ``SCENARIOS[name]`` on ``fidelity`` (``options`` override the env's), or its first
    ``max_steps`` steps: the kept rows and how it ended."""
    env_id, kwargs, policy_name, seed = SCENARIOS[name]
    env = gym.make(env_id, fidelity=fidelity, **{**kwargs, **options})
    obs, _ = env.reset(seed=seed)
    policy = baselines.make("lqr", env) if policy_name == "lqr" else None
    rng = np.random.default_rng(seed)
    rows, steps = [], 0
    while True:
        if policy_name == "passive":
            action = np.zeros(1, dtype=np.float32)
        elif policy is not None:
            action = policy.predict(obs)[0]
        else:
            action = rng.uniform(-1.0, 1.0, 1).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        ended = terminated or truncated
        if steps % DECIMATION == 0 or ended:
            rows.append(np.concatenate([obs, [reward, info["cost"]], [info["signals"][s] for s in SIGNALS]]))
        if ended or steps == max_steps:
            env.close()
            return {"rows": np.array(rows), "steps": np.array(steps), "terminated": np.array(terminated)}


def deviation(golden: dict, run: dict, prefix: bool = False) -> float:
    """The largest deviation of ``run``'s rows from ``golden``'s, per column as a fraction of the golden column's
    largest magnitude (inf if the episodes' lengths or ends differ); ``prefix``: ``run`` is the episode's first
    steps, compared with as many golden rows."""
    rows = golden["rows"][:len(run["rows"])] if prefix else golden["rows"]
    same_end = int(run["steps"]) == int(golden["steps"]) and bool(run["terminated"]) == bool(golden["terminated"])
    if not (prefix or same_end):
        return np.inf
    scale = np.abs(golden["rows"]).max(axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return float((np.abs(run["rows"] - rows) / scale).max())


def load(fidelity: str, name: str) -> dict[str, np.ndarray]:
    with np.load(GOLDEN / f"{fidelity}.npz") as data:
        return {key: data[f"{name}/{key}"] for key in ("rows", "steps", "terminated")}


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_episode_matches_its_golden_file(fidelity, name):
    golden = load(fidelity, name)
    assert golden["rows"].shape[1] == 15 + 2 + len(SIGNALS)
    assert deviation(golden, trajectory(fidelity, name)) <= TOLERANCE


REFERENCE_STEPS = {"design": None, "full": None, "nonlinear": 100}
"""Steps of the numpy reference's ``mixed_random`` episode (None: all; the nonlinear reference takes 15 ms a step)."""


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_the_tolerance_admits_the_numpy_reference_and_refuses_a_stiffness_change(fidelity):
    steps = REFERENCE_STEPS[fidelity]
    reference = trajectory(fidelity, "mixed_random", max_steps=steps, backend="numpy")
    assert deviation(load(fidelity, "mixed_random"), reference, prefix=steps is not None) <= TOLERANCE
    golden = load(fidelity, "double_bump_lqr")
    stiffness = preset("large_suv").cornering_stiffness_front_n_per_rad
    stiffer = {"base": "large_suv", "cornering_stiffness_front_n_per_rad": 1.001 * stiffness}
    assert deviation(golden, trajectory(fidelity, "double_bump_lqr", vehicle=stiffer)) > 1000 * TOLERANCE


def _vector_run(fidelity: str) -> list[np.ndarray]:
    env = AARBVectorEnv(num_envs=2, scenario="mixed", fidelity=fidelity, randomize=RANDOMIZE, sensor_noise=0.05,
                        normalize=False)
    out = list(env.reset(seed=5)[:1])
    rng = np.random.default_rng(5)
    for _ in range(100):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, (2, 1)).astype(np.float32))
        out += [obs, reward, terminated, truncated, info["signals"]["roll"]]
    return out


@pytest.mark.parametrize("fidelity", ("full", "nonlinear"))
def test_vector_env_same_seed_same_numbers_bit_for_bit(fidelity):
    """The scalar env's determinism on design is ``test_env``'s; here the batched, randomised, noisy env on the
    other fidelities, in two fresh envs (the normaliser's determinism: ``mixed_random``'s golden rewards)."""
    first, second = _vector_run(fidelity), _vector_run(fidelity)
    assert all(np.array_equal(a, b) for a, b in zip(first, second))


def regenerate() -> None:
    """Write the golden files from this checkout and print each episode's deviation of the numpy reference."""
    GOLDEN.mkdir(parents=True, exist_ok=True)
    for fidelity in FIDELITIES:
        arrays = {}
        for name in SCENARIOS:
            run = trajectory(fidelity, name)
            arrays.update({f"{name}/{key}": value for key, value in run.items()})
            reference = deviation(run, trajectory(fidelity, name, backend="numpy"))
            print(f"{fidelity:10} {name:16} {int(run['steps']):5d} steps, {len(run['rows']):4d} rows; "
                  f"numpy reference within {reference:.1e}")
        np.savez_compressed(GOLDEN / f"{fidelity}.npz", **arrays)
        print(f"wrote {GOLDEN / f'{fidelity}.npz'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="Golden trajectories; --regenerate writes them.")
    parser.add_argument("--regenerate", action="store_true", help="write tests/data/golden/*.npz from this checkout")
    if parser.parse_args().regenerate:
        regenerate()
    else:
        sys.exit(pytest.main([__file__, "-q"]))
