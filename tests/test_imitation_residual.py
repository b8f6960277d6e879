"""Imitation of the clairvoyant (DAgger), residual RL on the classical controllers, the preview encoder."""

import copy
import dataclasses
import json

import numpy as np
import pytest
import torch
import yaml
from gymnasium import spaces
from stable_baselines3 import PPO

import baselines
from aarb_env.envs.metrics import run_episodes
from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.envs.views import FleetView
from agents.config.experiment import ConfigError, load, parse
from agents.training.callbacks import CriticWarmup, actor_parameters
from agents.training.features import PreviewEncoder, cosine_basis, features_extractor
from agents.training.imitation import DATA, Teacher, actor_mean, fit
from agents.training.policy import AgentPolicy
from agents.training.residual import ResidualPolicy, ResidualVecEnv
from agents.training.train import make_env, make_model, resume, train
from agents.training.vec_env import FleetVecEnv

DAGGER = yaml.safe_load(open("configs/dagger_preview_hands_off.yaml"))
TINY_EVAL = {"every_steps": 200, "episodes": 1, "scenarios": ["bump"], "baselines": ["passive"],
             "figure_scenario": "bump", "validation_episodes": 2}


def _dagger(**changes) -> dict:
    data = copy.deepcopy(DAGGER)
    for key, value in changes.items():
        data[key] = value
    return data


# --- configs: what is allowed, and the errors --------------------------------------------------------------

def test_the_shipped_configs_parse_with_their_new_parts():
    dagger = load("configs/dagger_preview_hands_off.yaml")
    assert dagger.algo.name == "dagger" and dagger.algo.finetune is None and dagger.algo.params["gamma"] == 0.995
    assert dagger.policy.preview_encoder == {"kind": "basis", "size": 4}
    residual = load("configs/residual_ppo_in_loop.yaml")
    assert residual.policy.residual == "preview_lqr" and residual.env.driver == "in_loop"
    again = parse(yaml.safe_load(yaml.safe_dump(residual.to_dict())), "config.yaml")
    assert again.to_dict() == residual.to_dict()
    tuned = parse(_dagger(algo={**DAGGER["algo"], "finetune": {"total_timesteps": 1000, "n_steps": 64}}))
    assert tuned.algo.finetune_steps == 1000 and tuned.algo.model_params == {"n_steps": 64, "gamma": 0.995}
    assert parse(yaml.safe_load(yaml.safe_dump(tuned.to_dict()))).algo.finetune == tuned.algo.finetune


@pytest.mark.parametrize("policy, message", [
    ({"residual": "mpc"},
     r"policy\.residual: 'mpc' is not a residual base; allowed: \['lqr', 'lqi', 'hinf', 'preview_lqr'\]"),
    ({"residual": "clairvoyant"}, r"'clairvoyant' is not a residual base"),
    ({"preview_encoder": {"kind": "fourier"}},
     r"policy\.preview_encoder\.kind: 'fourier' is not allowed; allowed: \['basis', 'conv'\]"),
    ({"preview_encoder": {"kind": "basis", "size": 11}},
     r"policy\.preview_encoder\.size: 11 is out of range; allowed \[1, 10\]"),
    ({"preview_encoder": {"kind": "basis", "kernel": 3}}, r"policy\.preview_encoder\.kernel: unknown key"),
])
def test_bad_residuals_and_encoders_are_named(policy, message):
    data = yaml.safe_load(open("configs/ppo_mixed_hands_off_preview.yaml"))
    data.pop("base")
    data.update({"env": {"id": "AARB/Mixed-v2", "kwargs": {"driver": "hands_off", "preview_s": 1.0}},
                 "algo": {"name": "ppo"}, "policy": {**data["policy"], **policy}})
    with pytest.raises(ConfigError, match=message):
        parse(data)


def test_a_base_or_an_encoder_that_reads_the_preview_needs_an_env_with_one():
    plain = {"env": {"id": "AARB/Mixed-v2", "kwargs": {"driver": "hands_off"}}, "algo": {"name": "ppo"}}
    with pytest.raises(ConfigError, match=r"policy\.residual: 'preview_lqr' reads the road preview, and the env has "
                                          r"none \(preview_s=0\.0\).*\['lqr', 'lqi', 'hinf'\]"):
        parse({**plain, "policy": {"residual": "preview_lqr"}})
    with pytest.raises(ConfigError, match=r"policy\.preview_encoder: the env has no road preview"):
        parse({**plain, "policy": {"preview_encoder": {"kind": "conv", "size": 2}}})
    assert parse({**plain, "policy": {"residual": "lqi"}}).policy.residual == "lqi"


def test_dagger_settings_are_checked():
    with pytest.raises(ConfigError, match=r"policy\.residual: 'lqr' with algo dagger"):
        parse(_dagger(policy={**DAGGER["policy"], "residual": "lqr"}))
    with pytest.raises(ConfigError, match=r"vec_normalize\.observation: true with algo dagger"):
        parse(_dagger(vec_normalize={"observation": True}))
    with pytest.raises(ConfigError, match=r"algo\.finetune\.total_timesteps: missing \(required\)"):
        parse(_dagger(algo={**DAGGER["algo"], "finetune": {"n_steps": 64}}))
    with pytest.raises(ConfigError, match=r"algo\.finetune\.gamma: unknown key"):
        parse(_dagger(algo={**DAGGER["algo"], "finetune": {"total_timesteps": 10, "gamma": 0.9}}))
    with pytest.raises(ConfigError, match=r"algo\.beta_decay: 1\.5 is out of range; allowed \[0\.0, 1\.0\]"):
        parse(_dagger(algo={**DAGGER["algo"], "beta_decay": 1.5}))
    with pytest.raises(ConfigError, match=r"algo\.n_steps: unknown key"):
        parse(_dagger(algo={**DAGGER["algo"], "n_steps": 64}))


# --- the preview encoder -----------------------------------------------------------------------------------

def test_the_cosine_basis_is_orthonormal_and_starts_with_the_mean():
    basis = cosine_basis(10, 10)
    np.testing.assert_allclose(basis.T @ basis, np.eye(10), atol=1e-12)
    np.testing.assert_allclose(basis[:, 0], np.full(10, 1 / np.sqrt(10)))
    assert np.all(np.diff(basis[:, 1]) < 0)  # the second one is the slope along the distance ahead


def test_the_encoder_passes_the_signals_and_projects_each_side():
    env = load("configs/dagger_preview_hands_off.yaml").env
    cls, kwargs = features_extractor(env, ["roll", "yaw_rate", "preview"], {"kind": "basis", "size": 3})
    space = spaces.Box(-1e3, 1e3, (35,), np.float32)
    encoder = cls(space, **kwargs)
    obs = torch.randn(5, 35)
    out = encoder(obs)
    assert out.shape == (5, 2 + 6) and kwargs["signals"] == [4, 7]
    basis = torch.as_tensor(cosine_basis(10, 3), dtype=torch.float32)
    torch.testing.assert_close(out[:, :2], obs[:, [4, 7]])
    torch.testing.assert_close(out[:, 2:5], obs[:, 15:25] @ basis)  # left side
    torch.testing.assert_close(out[:, 5:], obs[:, 25:35] @ basis)  # right side
    conv = PreviewEncoder(space, kwargs["signals"], kwargs["preview"], "conv", size=2, kernel=4)
    assert conv(obs).shape == (5, 2 + 2 * 2 * 7)
    torch.testing.assert_close(conv(-obs), -conv(obs))  # bias-free and tanh: odd
    with pytest.raises(ValueError, match=r"preview indices \[0, 1\] must be 2 x 10 positions"):
        PreviewEncoder(space, [0], [0, 1], "basis", size=2)


# --- residual RL ---------------------------------------------------------------------------------------------

def test_the_residual_env_drives_the_base_plus_the_residual_clipped():
    env = load("configs/residual_ppo_hands_off.yaml").env
    venv = ResidualVecEnv(FleetVecEnv(env, 3, seed=4), "preview_lqr")
    twin = FleetVecEnv(env, 3, seed=4)  # the same cars, driven by hand: the base designed on it, plus the residual
    base = baselines.make("preview_lqr", FleetView(twin.fleet))
    residual = np.array([[0.0], [0.1], [5.0]])
    obs, twin_obs = venv.reset(), twin.reset()
    for _step in range(40):
        action = np.clip(base.predict(twin_obs.astype(np.float64))[0].astype(np.float64) + residual, -1.0, 1.0)
        assert np.array_equal(venv.residual_to_action(residual), action)
        assert action[2, 0] == 1.0
        venv.venv.step_async(action)
        obs, _, _, _ = venv.step_wait()
        twin_obs, _, _, _ = twin.step(action)
        np.testing.assert_array_equal(obs, twin_obs)
    assert np.abs(base.predict(twin_obs.astype(np.float64))[0]).max() > 0  # the base acts on this road


def test_a_residual_agent_starts_as_its_base_and_drives_it_in_evaluation(tmp_path):
    config = load("configs/residual_ppo_in_loop.yaml",
                  ["policy.residual=lqi", "num_envs=2", "env.kwargs.fidelity=design"])
    venv = make_env(config)
    assert isinstance(venv.venv, ResidualVecEnv) and venv.venv.base_name == "lqi"
    model = make_model(config, venv)
    obs = np.random.default_rng(0).normal(size=(6, venv.observation_space.shape[0])).astype(np.float32)
    assert np.array_equal(model.predict(obs, deterministic=True)[0], np.zeros((6, 1), np.float32))
    kwargs = {"scenario": "bump", "driver": "in_loop", "fidelity": "design", "preview_s": 1.0, "normalize": False}
    cells = []
    for make in (lambda e: baselines.make("lqi", e),
                 lambda e: ResidualPolicy(AgentPolicy(model), baselines.make("lqi", e))):
        cells.append(run_episodes(AARBVectorEnv(num_envs=2, **kwargs), make(AARBVectorEnv(num_envs=2, **kwargs)),
                                  [0, 1]))
    assert [k["cost"] for k in cells[0]] == [k["cost"] for k in cells[1]]


def test_the_residual_head_is_zeroed_for_sac_too():
    config = load("configs/residual_sac_hands_off.yaml", ["num_envs=2"])
    model = make_model(config, make_env(config))
    linear = [m for m in model.policy.actor.mu.modules() if isinstance(m, torch.nn.Linear)]
    assert len(linear) == 1 and torch.count_nonzero(linear[0].weight) == 0
    assert linear[0].bias is None  # its actor is odd (actor_bias: false)
    obs = np.ones((3, model.observation_space.shape[0]), np.float32)
    assert np.array_equal(model.predict(obs, deterministic=True)[0], np.zeros((3, 1), np.float32))


# --- DAgger --------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("config_file",
                         ["configs/dagger_preview_hands_off.yaml", "configs/dagger_preview_in_loop.yaml"])
def test_the_teacher_gives_the_clairvoyants_action_where_the_limit_does_not_bind(config_file):
    env = load(config_file, ["env.kwargs.fidelity=full"]).env
    fleet_venv = FleetVecEnv(dataclasses.replace(env, scenario="double_bump"), 2, seed=0)
    teacher = Teacher(fleet_venv)
    clairvoyant = baselines.make("clairvoyant", FleetView(fleet_venv.fleet))
    assert teacher.exact
    obs = fleet_venv.reset()
    for step in range(120):
        label = teacher.actions()
        expected, _ = clairvoyant.predict(obs.astype(np.float64))
        np.testing.assert_allclose(label, expected, rtol=1e-5, atol=1e-7)
        obs, _, _, _ = fleet_venv.step((label * np.array([[1.0], [0.5]])).astype(np.float32))
        if step == 60:  # off the optimal path (car 1 drove half the torque): still the law of the state reached
            clairvoyant = baselines.make("clairvoyant", FleetView(fleet_venv.fleet))
    assert np.abs(label).max() > 1e-3


def test_the_teacher_on_the_nonlinear_fidelity_is_not_exact():
    env = load("configs/dagger_preview_in_loop.yaml", ["env.kwargs.fidelity=nonlinear"]).env
    assert not Teacher(FleetVecEnv(env, 1)).exact
    assert Teacher(FleetVecEnv(dataclasses.replace(env, fidelity="design"), 1)).exact


def test_the_regression_fits_a_linear_teacher():
    config = load("configs/dagger_preview_hands_off.yaml", ["num_envs=2"])
    model = make_model(config, make_env(config))
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(2000, model.observation_space.shape[0])).astype(np.float32)
    # roll and the mean previewed height on the left (what the encoder's first cosine sees)
    labels = (0.1 * obs[:, [4]] - 0.1 * obs[:, 15:25].mean(axis=1, keepdims=True)).astype(np.float32)
    with torch.no_grad():
        before = float(torch.mean((actor_mean(model.policy, torch.as_tensor(obs)) - torch.as_tensor(labels)) ** 2))
    after = fit(model.policy, obs, labels, epochs=60, batch_size=256, learning_rate=3e-3, rng=rng)
    assert after < 0.02 * before and after < 1e-4


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_a_dagger_run_validates_each_iteration_resumes_and_fine_tunes(tmp_path):
    data = _dagger(num_envs=4, total_timesteps=400, output_dir=str(tmp_path), eval=TINY_EVAL,
                   checkpoint_every_steps=200,
                   algo={**DAGGER["algo"], "rollout_steps": 50, "epochs": 2,
                         "finetune": {"total_timesteps": 256, "n_steps": 32, "batch_size": 64, "n_epochs": 1}})
    config = parse(data)
    lines = []

    def stop_after_the_first_validation(line):  # Ctrl-C after DAgger's first iteration
        lines.append(line)
        if line.startswith("step 200:"):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train(config, run_dir=tmp_path / "run", progress_bar=False, log=stop_after_the_first_validation)
    run_dir = tmp_path / "run"
    assert [line.split(":")[0] for line in lines if line.startswith("dagger")] == ["dagger iteration 1/2"]
    lines = []
    resume(run_dir, progress_bar=False, log=lines.append)
    assert [line.split(":")[0] for line in lines if line.startswith("dagger")] == ["dagger iteration 2/2"]
    with np.load(run_dir / DATA) as saved:  # the first iteration's data kept, the second's added
        assert saved["observations"].shape == (400, 35) and saved["labels"].shape == (400, 1)
    history = json.loads((run_dir / "validation.json").read_text())["evaluations"]
    assert [e["step"] for e in history] == [200, 400, 600, 656]  # after each iteration, then PPO's fine-tuning
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["steps"] == 656 and not summary["stopped_early"] and "teacher" not in summary
    assert isinstance(AgentPolicy.load(run_dir).model, PPO)  # the selected model loads as a PPO agent


def test_the_critic_warmup_freezes_the_actor_and_then_lets_it_learn():
    # a constant learning rate: learn(128) is a whole training to SB3, whose linear schedule is 0 at its end
    config = load("configs/residual_ppo_hands_off.yaml", ["num_envs=4", "algo.n_steps=32", "algo.batch_size=64",
                                                           "algo.n_epochs=2", "critic_warmup_steps=200",
                                                           "algo.learning_rate=3e-4"])
    model = make_model(config, make_env(config))
    actor = [p.detach().clone() for p in actor_parameters(model)]
    critic = model.policy.value_net.weight.detach().clone()
    model.learn(128, callback=CriticWarmup(config.critic_warmup_steps))  # one rollout of 128 steps: frozen
    assert all(torch.equal(a, p) for a, p in zip(actor, actor_parameters(model)))
    assert not torch.equal(critic, model.policy.value_net.weight)
    model.learn(256, callback=CriticWarmup(config.critic_warmup_steps), reset_num_timesteps=False)
    assert not all(torch.equal(a, p) for a, p in zip(actor, actor_parameters(model)))
    with pytest.raises(ConfigError, match=r"critic_warmup_steps: -1 is out of range"):
        load("configs/residual_ppo_hands_off.yaml", ["critic_warmup_steps=-1"])
