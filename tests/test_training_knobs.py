"""The training knobs of the learners: a capped termination price on normalised rewards, a linear actor beside a
deeper critic, RecurrentPPO from a config (its memory carried per car), and the training-stability statistic."""

import numpy as np
import pytest

from agents.config.experiment import ConfigError, load
from agents.protocol.statistics import training_stability
from agents.training.policy import AgentPolicy
from agents.training.train import make_model, train
from agents.training.vec_env import FleetVecEnv

TINY = ["total_timesteps=256", "num_envs=4", "algo.n_steps=64", "algo.batch_size=128", "algo.n_epochs=1",
        "eval.every_steps=256", "eval.scenarios=[bump]", "eval.baselines=[passive]", "checkpoint_every_steps=256",
        "eval.validation_episodes=2"]


def _ending_rewards(cap):
    """(reward, the env's normalised termination price) of every car that ends early under full torque."""
    config = load("configs/ppo_mixed_hands_off.yaml", [] if cap is None else [f"termination_cap={cap}"])
    venv = FleetVecEnv(config.env, 32, seed=3, termination_cap=config.termination_cap)
    venv.reset()
    out = []
    for _ in range(1500):
        fleet = venv.fleet
        price = fleet.termination_penalty / fleet.reference_cost.copy()
        venv.step_async(np.ones((32, 1)))
        _, reward, done, infos = venv.step_wait()
        out += [(reward[i], price[i]) for i in np.flatnonzero(done) if not infos[i]["TimeLimit.truncated"]]
        if len(out) >= 5:
            break
    return out


def test_the_termination_cap_bounds_an_ending_and_leaves_the_other_steps():
    plain, capped = _ending_rewards(None), _ending_rewards(10.0)
    assert len(plain) >= 5 and len(plain) == len(capped)
    for (r_plain, price), (r_capped, _) in zip(plain, capped):
        running = r_plain - price  # the step's own (normalised) cost, the same in both (float32: to 1e-7 of price)
        np.testing.assert_allclose(r_capped, running + max(price, -10.0), rtol=1e-6, atol=1e-6 * abs(price))
    assert min(p for _, p in plain) < -10.0  # the cap binds on some ending
    with pytest.raises(ConfigError, match=r"termination_cap: 10 with rewards that are not normalised"):
        load("configs/ppo_bump.yaml", ["termination_cap=10"])


def test_a_linear_actor_beside_a_deeper_critic():
    config = load("configs/ppo_mixed_hands_off.yaml", TINY + ["policy.actor_net_arch=[]"])
    model = make_model(config, FleetVecEnv(config.env, 4))
    assert len(model.policy.mlp_extractor.policy_net) == 0 and len(model.policy.mlp_extractor.value_net) == 4
    assert model.policy.action_net.bias is None  # still the odd, bias-free actor
    assert config.to_dict()["policy"]["actor_net_arch"] == []
    with pytest.raises(ConfigError, match=r"policy\.actor_net_arch\[0\]: 0 is out of range"):
        load("configs/ppo_mixed_hands_off.yaml", ["policy.actor_net_arch=[0]"])


@pytest.mark.slow
def test_recurrent_ppo_trains_from_a_config_and_drives_with_its_memory(tmp_path):
    config = load("configs/ppo_production_hands_off.yaml",
                  TINY + ["algo.name=recurrent_ppo", "algo.lstm_hidden_size=8", "policy.actor_bias=true",
                          f"output_dir={tmp_path}"])
    run_dir = train(config, progress_bar=False, log=lambda line: None)
    agent = AgentPolicy.load(run_dir)
    assert type(agent.model).__name__ == "RecurrentPPO" and agent.model.policy.lstm_actor.hidden_size == 8
    obs = np.zeros((2, agent.model.observation_space.shape[0]), dtype=np.float32)
    _, state = agent.predict(obs, episode_start=np.ones(2, dtype=bool))
    assert state[0].shape == (1, 2, 8)  # one memory per car
    with pytest.raises(ConfigError, match=r"policy\.actor_bias: false with algo recurrent_ppo"):
        load("configs/ppo_production_hands_off.yaml", ["algo.name=recurrent_ppo"])


def test_training_stability_counts_the_seeds_that_keep_their_best():
    rising = [{"step": s, "iqm": v} for s, v in zip((0, 1, 2), (0.1, 0.5, 0.9))]
    dipping = [{"step": s, "iqm": v} for s, v in zip((0, 1, 2, 3), (0.2, 0.8, 0.75, 0.79))]
    falling = [{"step": s, "iqm": v} for s, v in zip((0, 1, 2), (0.3, 0.6, -5.0))]
    diverged = [{"step": 0, "iqm": 0.4}, {"step": 1, "iqm": None}]
    entry = training_stability({"ppo": [rising, dipping, falling, diverged]})["ppo"]
    assert [round(r["fall"], 6) for r in entry["seeds"]] == [0.0, 0.05, 5.6, float("inf")]
    assert entry["stable"] == 2 and entry["seeds_count"] == 4
    assert entry["seeds"][1] == {"best": 0.8, "best_step": 1, "final": 0.79, "fall": pytest.approx(0.05)}


def test_a_linearly_decaying_learning_rate_the_rl_zoo3_way():
    config = load("configs/ppo_mixed_hands_off.yaml", TINY + ["algo.learning_rate=lin_1e-3"])
    assert config.algo.params["learning_rate"] == "lin_1e-3"  # kept as written in the run's config.yaml
    model = make_model(config, FleetVecEnv(config.env, 4))
    assert model.lr_schedule(1.0) == pytest.approx(1e-3) and model.lr_schedule(0.5) == pytest.approx(5e-4)
    assert model.lr_schedule(0.0) == 0.0
    for bad in ("lin_fast", "lin_2"):
        with pytest.raises(ConfigError, match=r"algo\.learning_rate: '.*'; allowed: a number in \[1e-07, 1\] or 'lin_"):
            load("configs/ppo_mixed_hands_off.yaml", [f"algo.learning_rate={bad}"])
    with pytest.raises(ConfigError, match=r"algo\.learning_rate: must be int or float, got str 'exp_1e-3'"):
        load("configs/ppo_mixed_hands_off.yaml", ["algo.learning_rate=exp_1e-3"])
