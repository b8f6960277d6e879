"""The Gymnasium environments: the ecosystem's own checkers, determinism, errors and the reward's books."""

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import aarb_env
from aarb_env.envs.env import AARBEnv

IDS = sorted(aarb_env.ENV_IDS)


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.parametrize("fidelity", ["design", "full", "nonlinear"])
@pytest.mark.parametrize("driver", ["hands_off", "in_loop"])
@pytest.mark.parametrize("env_id", IDS)
def test_checkers_pass_on_every_id_driver_and_fidelity(env_id, driver, fidelity):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning left unexplained
        env = gym.make(env_id, driver=driver, fidelity=fidelity)
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)


def _episode(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append(np.append(obs, reward))
        if terminated or truncated:
            break
    return out


def test_same_seed_same_episode_bit_for_bit():
    actions = np.random.default_rng(0).uniform(-1, 1, size=(300, 1)).astype(np.float32)
    for env_id in ("AARB/Mixed-v2", "AARB/RoughRoad-v2"):
        env = gym.make(env_id, sensor_noise=0.05)
        a, b = _episode(env, 11, actions), _episode(env, 11, actions)
        assert all(np.array_equal(x, y) for x, y in zip(a, b))
        c = _episode(env, 12, actions)
        assert not all(np.array_equal(x, y) for x, y in zip(a, c))


def test_zero_torque_reward_is_the_sum_of_its_named_terms():
    env = gym.make("AARB/Bank-v2", driver="in_loop")
    env.reset(seed=0)
    total, terms = 0.0, 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
        total += reward
        terms += sum(info["rewards"].values()) + info["termination_penalty"]
        assert reward == pytest.approx(sum(info["rewards"].values()) + info["termination_penalty"], rel=1e-12)
        if terminated or truncated:
            break
    assert truncated and total == pytest.approx(terms) and total < 0
    assert set(info["rewards"]) == {"steering_wheel_torque", "roll", "roll_torque", "roll_torque_rate"}
    assert info["rewards"]["roll_torque"] == 0.0
    assert info["signals"]["steering_wheel_torque"] > 0.1  # N m, SI


def test_terminated_is_physical_and_truncated_is_time_up():
    env = gym.make("AARB/Bank-v2", driver="hands_off")  # the passive car leaves its lane
    env.reset(seed=0)
    steps = 0
    while True:
        _, reward, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
        steps += 1
        if terminated or truncated:
            break
    assert terminated and not truncated and abs(info["signals"]["lateral_deviation"]) > 1.5
    assert info["termination_penalty"] < 0 and reward < info["termination_penalty"] / 2  # r_min / (1 - gamma)
    assert steps * env.unwrapped.dt < 10.0


def test_observation_names_and_scales_give_physical_values():
    env = gym.make("AARB/Bank-v2")
    env.reset(seed=0)
    for _ in range(400):
        obs, *_, info = env.step(np.zeros(1, dtype=np.float32))
    names, scales = env.unwrapped.observation_names, env.unwrapped.observation_scales
    physical = obs * scales
    for name in ("roll", "yaw_rate", "lateral_deviation", "steering_wheel_torque"):
        assert physical[names.index(name)] == pytest.approx(info["signals"][name], rel=1e-5, abs=1e-9)


def test_actions_are_clipped_and_nan_is_rejected():
    env = gym.make("AARB/Bump-v2")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([5.0], dtype=np.float32))
    assert info["signals"]["roll_torque"] == pytest.approx(2000.0)
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.array([np.nan], dtype=np.float32))


def test_preview_adds_road_heights_ahead():
    env = gym.make("AARB/Bump-v2", preview_s=1.0)
    obs, _ = env.reset(seed=0)
    names = env.unwrapped.observation_names
    assert len(names) == 15 + 20 and names[-1] == "preview_right_9"
    right = obs[names.index("preview_right_0"):]
    assert right.max() == 0.0  # the bump at 30 m is beyond the 27.8 m preview at t = 0
    for _ in range(20):
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))
    right = obs[names.index("preview_right_0"):] * 0.05
    left = obs[names.index("preview_left_0"):names.index("preview_right_0")]
    assert right.max() > 0.01 and np.all(left == 0.0)  # m: the right-side bump is seen, not on the left


@pytest.mark.parametrize("kwargs, message", [
    ({"setup": "setup9"}, r"setup='setup9' is not allowed; allowed: \['setup1', 'setup2'\]"),
    ({"driver": "robot"}, r"driver='robot' is not allowed"),
    ({"fidelity": "cartoon"}, r"fidelity='cartoon' is not allowed"),
    ({"speed_kmh": -5}, r"speed_kmh=-5 is out of range; allowed \[20.0, 200.0\]"),
    ({"control_hz": 0}, r"control_hz=0 is out of range"),
    ({"reward": "fun"}, r"unknown reward preset 'fun'"),
    ({"reward": {"roll": -1.0}}, r"reward weight 'roll' = -1.0"),
    ({"observation": ["roll", "warp"]}, r"unknown or repeated names \['warp'\]"),
    ({"randomize": {"mass_scale": [0.1, 3.0]}}, r"randomize\['mass_scale'\]=\[0.1, 3.0\]"),
    ({"randomize": {"colour": [0, 1]}}, r"randomize key 'colour' is not allowed"),
    ({"preview_s": 9.0}, r"preview_s=9.0 is out of range"),
    ({"warp": 1}, r"unknown keyword argument\(s\) \['warp'\]; allowed:"),
])
def test_bad_kwargs_name_the_key_and_the_allowed_values(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("AARB/Bump-v2", **kwargs)


def test_domain_randomisation_draws_from_the_env_generator():
    env = gym.make("AARB/Bump-v2", randomize={"mass_scale": [0.8, 1.2], "speed_kmh": [80, 120]})
    speeds = set()
    for seed in (1, 2, 3):
        env.reset(seed=seed)
        speeds.add(round(env.unwrapped.fleet.vehicle(0).speed_mps, 6))
        assert env.unwrapped.design_spec.params.speed_mps == pytest.approx(100 / 3.6)  # designed on the nominal car
    env.reset(seed=1)
    again = round(env.unwrapped.fleet.vehicle(0).speed_mps, 6)
    assert len(speeds) == 3 and again in speeds
    assert all(80 / 3.6 <= s <= 120 / 3.6 for s in speeds)


def test_steering_friction_and_assist_can_be_randomised():
    env = gym.make("AARB/Bump-v2", driver="hands_off",
                   randomize={"steering_friction_nm": [1.0, 3.0], "eps_assist_gain": [1.0, 2.0]})
    drawn = set()
    for seed in (1, 2):
        env.reset(seed=seed)
        steering = env.unwrapped.fleet.vehicle(0).steering
        assert 1.0 <= steering.friction_torque_nm <= 3.0 and 1.0 <= steering.assist_gain <= 2.0
        drawn.add((steering.friction_torque_nm, steering.assist_gain))
        env.step(np.zeros(1))
    assert len(drawn) == 2
    with pytest.raises(ValueError, match=r"randomize\['steering_friction_nm'\]=\[0.0, 1.0\]"):
        gym.make("AARB/Bump-v2", randomize={"steering_friction_nm": [0.0, 1.0]})


def test_mixed_rewards_are_normalised_by_the_passive_episode():
    env = gym.make("AARB/Mixed-v2")
    _, info = env.reset(seed=5)
    total = 0.0
    while True:
        _, reward, terminated, truncated, step_info = env.step(np.zeros(1, dtype=np.float32))
        total += reward
        if terminated or truncated:
            break
    assert total == pytest.approx(-1.0, rel=1e-9)  # the passive car scores -1 by construction
    assert info["reference_cost"] > 0


def test_render_returns_an_rgb_frame():
    env = gym.make("AARB/Bump-v2", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(50):
        env.step(np.array([0.3], dtype=np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3


@pytest.mark.integration
def test_registration_works_in_a_spawned_subprocess(tmp_path):
    """SubprocVecEnv with spawn starts fresh interpreters: the 'module:ID' form must register on its own."""
    script = tmp_path / "spawned.py"
    script.write_text(
        "import multiprocessing as mp\n"
        "def make(_):\n"
        "    import gymnasium as gym\n"
        "    env = gym.make('aarb_env:AARB/Bump-v2')\n"
        "    return env.reset(seed=0)[0].shape\n"
        "if __name__ == '__main__':\n"
        "    with mp.get_context('spawn').Pool(1) as pool:\n"
        "        print(pool.map(make, [0])[0])\n")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(15,)"
    aarb_env.register_envs()  # idempotent
    assert isinstance(gym.make("AARB/Bump-v2").unwrapped, AARBEnv)


def test_normalize_floor_adds_a_budget_per_second_to_the_passive_cost():
    passive = gym.make("AARB/Mixed-v2", driver="in_loop")
    floored = gym.make("AARB/Mixed-v2", driver="in_loop", normalize_floor=0.001)
    _, info = passive.reset(seed=5)
    _, info_floored = floored.reset(seed=5)
    duration = info_floored["duration_s"]
    assert info_floored["reference_cost"] == pytest.approx(info["reference_cost"] + 0.001 * duration, rel=1e-12)
    action = np.array([0.2], dtype=np.float32)
    _, reward, _, _, step_info = passive.step(action)
    _, reward_floored, _, _, step_info_floored = floored.step(action)
    assert step_info_floored["cost"] == step_info["cost"]  # the env's cost is never normalised
    assert reward_floored == pytest.approx(-step_info["cost"] / info_floored["reference_cost"], rel=1e-9)
    with pytest.raises(ValueError, match=r"normalize_floor=-1 is out of range"):
        gym.make("AARB/Mixed-v2", normalize_floor=-1)


def test_reset_options_choose_the_scenario_as_its_own_id_would():
    chosen = gym.make("AARB/Crown-v2")  # driver in the loop, like Bank-v1
    own = gym.make("AARB/Bank-v2")
    obs, info = chosen.reset(seed=4, options={"scenario": "bank"})
    obs_own, info_own = own.reset(seed=4)
    assert info["scenario"] == info_own["scenario"] == "bank" and np.array_equal(obs, obs_own)
    action = np.array([0.3], dtype=np.float32)
    for _ in range(50):
        step, step_own = chosen.step(action), own.step(action)
        assert step[1] == step_own[1] and np.array_equal(step[0], step_own[0])
    assert chosen.reset(seed=4)[1]["scenario"] == "crown"  # the option holds for one episode
    with pytest.raises(ValueError, match=r"allowed keys: \['scenario'\]"):
        chosen.reset(options={"road": "bank"})
    with pytest.raises(ValueError, match=r"'scenario': 'banked'.*one of \['bump'"):
        chosen.reset(options={"scenario": "banked"})


def test_a_chosen_scenario_on_mixed_is_priced_and_leaves_the_later_episodes_alone():
    env = gym.make("AARB/Mixed-v2")
    _, first = env.reset(seed=2)
    _, second = env.reset()
    _, chosen = env.reset(seed=2, options={"scenario": "corner"})
    _, after = env.reset()
    passive = gym.make("AARB/Corner-v2", normalize=True)
    assert chosen["scenario"] == "corner"
    assert chosen["reference_cost"] == pytest.approx(passive.reset(seed=2)[1]["reference_cost"], rel=1e-12)
    assert (after["scenario"], after["reference_cost"]) == (second["scenario"], second["reference_cost"])
