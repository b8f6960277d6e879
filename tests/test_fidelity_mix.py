"""Training on a distribution of plants: ``env.fidelity_mix`` drives a fleet per fidelity side by side."""

import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecMonitor

from agents.config.experiment import ConfigError, load, parse
from agents.config.shipped import shipped_dir
from agents.training.vec_env import FleetVecEnv, fidelity_cars


def _config(**env):
    return {"env": {"id": "AARB/Mixed-v2", **env}, "algo": {"name": "ppo"}, "num_envs": 8}


def test_the_mix_splits_the_cars_and_each_fleet_steps_its_own_plant():
    config = parse(_config(kwargs={"randomize": {"mass_scale": [0.9, 1.1]}},
                           fidelity_mix={"full": 0.75, "nonlinear": 0.25}))
    assert config.fidelity_mix == {"full": 0.75, "nonlinear": 0.25}
    assert config.to_dict()["env"]["fidelity_mix"] == {"full": 0.75, "nonlinear": 0.25}
    venv = VecMonitor(FleetVecEnv(config.env, config.num_envs, seed=3, fidelity_mix=config.fidelity_mix))
    parts = venv.venv.parts
    assert [(fleet.config.fidelity, fleet.num_cars) for fleet, _ in parts] == [("full", 6), ("nonlinear", 2)]
    obs = venv.reset()
    assert obs.shape == (8, venv.observation_space.shape[0])
    for _ in range(5):
        obs, reward, done, infos = venv.step(np.full((8, 1), 0.3, dtype=np.float32))
    assert obs.shape == (8, venv.observation_space.shape[0]) and reward.shape == done.shape == (8,)
    # car 6 (the first nonlinear one) is seeded with seed + 6: the same episode as a fleet of its own
    alone = FleetVecEnv(config.env.__class__(**{**config.env.__dict__, "fidelity": "nonlinear"}), 2, seed=9)
    alone.reset()
    assert alone.fleet.scenarios[0] == parts[1][0].scenarios[0]


def test_fidelity_cars_rounds_the_shares_and_keeps_every_car():
    assert fidelity_cars(64, None, "design") == [("design", 64)]
    assert fidelity_cars(64, {"full": 0.75, "nonlinear": 0.25}, "design") == [("full", 48), ("nonlinear", 16)]
    assert sum(n for _, n in fidelity_cars(10, {"design": 0.33, "full": 0.33, "nonlinear": 0.34}, "x")) == 10


@pytest.mark.parametrize("mix, message", [
    ({"full": 0.5, "nonlinear": 0.4}, r"env.fidelity_mix: .* the shares sum to 0.9; allowed: shares summing to 1"),
    ({"cartoon": 1.0}, r"env.fidelity_mix.cartoon: .*allowed.*design"),
    ({"full": 0.99, "nonlinear": 0.01}, r"env.fidelity_mix.nonlinear: 0.01 of num_envs=8 is no car"),
    ({}, r"env.fidelity_mix: is empty"),
])
def test_a_bad_mix_is_refused_naming_it(mix, message):
    with pytest.raises(ConfigError, match=message):
        parse(_config(fidelity_mix=mix))


@pytest.mark.parametrize("name", ["ppo_robust_hands_off", "ppo_robust_in_loop"])
def test_the_robust_configs_train_on_a_mix_of_randomised_plants(name):
    config = load(shipped_dir() / f"{name}.yaml")
    assert config.fidelity_mix == {"full": 0.75, "nonlinear": 0.25} and config.env.fidelity == "nonlinear"
    assert {"mass_scale", "speed_kmh", "bump_steer_scale", "actuator_bandwidth_hz"} <= set(config.env.randomize)


def test_the_benchmark_report_names_a_mix_as_what_an_agent_trained_on():
    from agents.bench.benchmark import AgentTraining

    mixed = AgentTraining("ppo_robust", "x", _config(fidelity_mix={"full": 0.75, "nonlinear": 0.25}), "<test>", 0)
    plain = AgentTraining("ppo", "y", _config(kwargs={"fidelity": "full"}), "<test>", 0)
    assert mixed.trained_on == "75% full + 25% nonlinear" and plain.trained_on == "full"
