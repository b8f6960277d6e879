"""Any stable-baselines3 / sb3-contrib model evaluates: PPO, A2C, SAC, TD3, DDPG, TQC and RecurrentPPO, each
recognised from its file; the env from the command line's options or an rl-zoo3 run folder; a recurrent policy's
state kept per car; bad files and options named. The models are tiny and untrained (a network of 4 units): what
is tested is the plumbing, not the driving."""

import base64
import json
import os
import subprocess
import sys
import zipfile
from collections import OrderedDict
from pathlib import Path

import numpy as np
import pytest
import yaml
from sb3_contrib import TQC, RecurrentPPO
from stable_baselines3 import A2C, DDPG, PPO, SAC, TD3
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
from threadpoolctl import threadpool_limits

from aarb_env.envs.env import AARBEnv
from aarb_env.envs.metrics import run_episode, run_episodes
from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.registration import ENV_IDS
from agents.evaluation.evaluate import evaluate_cell
from agents.evaluation.policy_specs import parse_policy
from agents.evaluation.suite import parse_suite
from agents.model_files import MODEL_KINDS, model_kind, zoo_run
from agents.training.policy import AgentPolicy, model_files

REPO_ROOT = Path(__file__).resolve().parents[1]
BUMP = next(env_id for env_id, kwargs in ENV_IDS.items() if kwargs["scenario"] == "bump")
"""The hands-off bump's ID (``AARB/Bump-v2``)."""
ALGORITHMS = {"ppo": (PPO, {"n_steps": 8, "batch_size": 8}), "a2c": (A2C, {"n_steps": 8}),
              "sac": (SAC, {"buffer_size": 64}), "td3": (TD3, {"buffer_size": 64}),
              "ddpg": (DDPG, {"buffer_size": 64}), "tqc": (TQC, {"buffer_size": 64}),
              "ppo_lstm": (RecurrentPPO, {"n_steps": 8, "batch_size": 8})}
"""Each algorithm's class and the settings that keep it small (rl-zoo3's names)."""
SUITE = {"scenarios": ["bump"], "setups": ["setup1"], "drivers": ["hands_off"], "fidelities": ["design"],
         "seeds": 2, "env": {}, "policies": ["passive"]}


@pytest.fixture(scope="module", autouse=True)
def _one_thread():
    """One thread for torch and BLAS, as aarb eval's cells run (``evaluate_cell_task``): torch's default pool
    makes a small LSTM's step ten times slower on two busy cores."""
    with threadpool_limits(limits=1):
        yield


def _make(name: str, env, **policy_kwargs):
    model_class, settings = ALGORITHMS[name]
    policy = "MlpLstmPolicy" if model_class is RecurrentPPO else "MlpPolicy"
    extra = {"lstm_hidden_size": 4} if model_class is RecurrentPPO else {}
    return model_class(policy, env, seed=0, device="cpu", policy_kwargs={"net_arch": [4], **extra, **policy_kwargs},
                       **settings)


@pytest.fixture(scope="module")
def models(tmp_path_factory) -> dict[str, Path]:
    """One model file per algorithm, created on the bump (untrained: ``learn`` is not what is tested)."""
    folder = tmp_path_factory.mktemp("models")
    env = AARBEnv(**ENV_IDS[BUMP])
    paths = {}
    for name in ALGORITHMS:
        paths[name] = folder / f"{name}.zip"
        _make(name, env).save(paths[name])
    return paths


def _write_zoo_run(logs: Path, model_file: Path, env_kwargs: dict, seed: int = 7) -> Path:
    """An rl-zoo3 run folder as rl_zoo3.train writes it (exp_manager.py: the model, ``<ENV_NAME>/args.yml`` and
    ``config.yml`` dumped from ordered dicts, ``vecnormalize.pkl``), plus ``env_kwargs.yml`` as its Hub import
    adds; the statistics are of 16 observations of the env."""
    env_name = BUMP.replace("/", "-")
    run = logs / "ppo" / f"{env_name}_1"
    params = run / env_name
    params.mkdir(parents=True)
    (run / f"{env_name}.zip").write_bytes(model_file.read_bytes())
    args = OrderedDict(sorted({"algo": "ppo", "env": BUMP, "env_kwargs": None, "seed": seed, "n_timesteps": 16,
                               "gym_packages": ["aarb_env"], "conf_file": "hyperparams/ppo.yml"}.items()))
    config = OrderedDict(sorted({"env_kwargs": env_kwargs, "gamma": 0.995, "n_envs": 1, "n_timesteps": 16,
                                 "normalize": True, "policy": "MlpPolicy"}.items()))
    (params / "args.yml").write_text(yaml.dump(args))
    (params / "config.yml").write_text(yaml.dump(config))
    (params / "env_kwargs.yml").write_text(yaml.dump(env_kwargs))
    venv = VecNormalize(DummyVecEnv([lambda: AARBEnv(**{**ENV_IDS[BUMP], **env_kwargs})]), norm_reward=False)
    venv.seed(0)
    venv.reset()
    for _ in range(16):
        venv.step(np.array([[0.5]], dtype=np.float32))
    venv.save(str(params / "vecnormalize.pkl"))
    return run


@pytest.fixture(scope="module")
def zoo_folder(models, tmp_path_factory) -> Path:
    return _write_zoo_run(tmp_path_factory.mktemp("zoo") / "logs", models["ppo"], {"gamma": 0.995, "speed_kmh": 90.0})


def test_the_table_knows_the_seven_algorithms():
    assert sorted(k.name for k in MODEL_KINDS) == sorted(ALGORITHMS)
    assert {k.model_class() for k in MODEL_KINDS} == {c for c, _ in ALGORITHMS.values()}


@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_each_algorithm_is_recognised_from_its_file_and_loads_as_it(models, name):
    assert model_kind(models[name]).name == name
    policy = AgentPolicy.load(models[name])
    assert type(policy.model) is ALGORITHMS[name][0] and policy.normalizer is None
    if ALGORITHMS[name][0] in (SAC, TD3, DDPG, TQC):
        assert policy.model.replay_buffer.buffer_size == 1  # loaded without room for training


def test_every_algorithm_evaluates_in_a_cell_with_the_env_of_its_options(models, zoo_folder):
    suite = parse_suite(SUITE)
    [cell] = suite.cells()
    specs = [parse_policy(f"{name}={path}?env_id={BUMP}") for name, path in models.items()]
    specs.append(parse_policy(f"zoo={zoo_folder}"))
    assert [s.runs[0].algorithm for s in specs] == [c.__name__ for c, _ in ALGORITHMS.values()] + ["PPO"]
    rows, series = evaluate_cell(suite, cell, specs)
    assert len(rows) == 2 * len(specs)
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows if r["status"] != "ok"]
    assert set(series) == {s.label for s in specs}
    again, _ = evaluate_cell(suite, cell, specs[-1:])  # the same model and seeds: the same numbers, bit for bit
    assert again == [r for r in rows if r["policy"] == "zoo"]


def test_an_rl_zoo3_run_folder_gives_the_env_the_seed_and_the_statistics(zoo_folder):
    env_name = BUMP.replace("/", "-")
    zoo = zoo_run(zoo_folder)
    assert zoo.env_id == BUMP and zoo.seed == 7 and zoo.env_kwargs == {"gamma": 0.995, "speed_kmh": 90.0}
    stats = zoo_folder / env_name / "vecnormalize.pkl"
    for path in (zoo_folder, zoo_folder / f"{env_name}.zip"):  # the folder or the zip in it
        [run] = parse_policy(f"zoo={path}").runs
        assert run.env.speed_kmh == 90.0 and run.env.driver == "hands_off" and run.seed == 7 and run.source == "rl-zoo3"
        assert model_files(path) == [zoo_folder / f"{env_name}.zip", stats]
    [run] = parse_policy(f"zoo={zoo_folder}?speed_kmh=80&driver=in_loop").runs  # the options override the folder's
    assert run.env.speed_kmh == 80 and run.env.driver == "in_loop"
    policy = AgentPolicy.load(zoo_folder)
    assert policy.normalizer is not None and not policy.normalizer.training
    obs = np.ones((2, 15), dtype=np.float32)
    raw, _ = policy.model.predict(obs, deterministic=True)
    normalised, _ = policy.predict(obs)
    expected, _ = policy.model.predict(policy.normalizer.normalize_obs(obs), deterministic=True)
    np.testing.assert_array_equal(normalised, expected)
    assert not np.array_equal(raw, normalised)


def test_vecnormalize_option_gives_a_model_its_statistics(models, zoo_folder):
    stats = zoo_folder / BUMP.replace("/", "-") / "vecnormalize.pkl"
    [run] = parse_policy(f"ppo={models['ppo']}?env_id={BUMP}&vecnormalize={stats}").runs
    assert run.vecnormalize == stats
    assert model_files(run.path, run.vecnormalize) == [models["ppo"], stats]
    assert AgentPolicy.load(run.path, vecnormalize=run.vecnormalize).normalizer is not None


def test_model_files_of_a_run_directory(models, tmp_path):
    (tmp_path / "best").mkdir()
    (tmp_path / "best" / "model.zip").write_bytes(models["sac"].read_bytes())
    assert model_files(tmp_path) == [tmp_path / "best" / "model.zip"]
    (tmp_path / "best" / "vecnormalize.pkl").write_bytes(b"")
    assert model_files(tmp_path) == model_files(tmp_path / "best" / "model.zip") == [
        tmp_path / "best" / "model.zip", tmp_path / "best" / "vecnormalize.pkl"]


def _rewrite_data(source: Path, target: Path, change) -> Path:
    """A copy of the model file ``source`` with its saved data changed by ``change(data)``."""
    with zipfile.ZipFile(source) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(entries["data"])
    change(data)
    entries["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(target, "w") as archive:
        for name, content in entries.items():
            archive.writestr(name, content)
    return target


def test_what_only_training_needs_is_not_unpickled(models, tmp_path):
    def poison(data):  # pickles that raise when loaded: the schedules and the buffer class must not be
        for key in ("lr_schedule", "clip_range", "rollout_buffer_class"):
            data[key][":serialized:"] = base64.b64encode(b"not a pickle").decode()

    poisoned = _rewrite_data(models["ppo"], tmp_path / "poisoned.zip", poison)
    obs = np.zeros((1, 15), dtype=np.float32)
    np.testing.assert_array_equal(AgentPolicy.load(poisoned).predict(obs)[0],
                                  AgentPolicy.load(models["ppo"]).predict(obs)[0])


def _bad_inputs(models, tmp_path) -> list[tuple[str, str]]:
    unknown = _rewrite_data(models["ppo"], tmp_path / "dqn.zip",
                            lambda d: d["policy_class"].update({"__module__": "stable_baselines3.dqn.policies"}))
    corrupt = tmp_path / "corrupt.zip"
    corrupt.write_bytes(b"not a model archive")
    preview = tmp_path / "preview.zip"
    _make("ppo", AARBEnv(**ENV_IDS[BUMP], preview_s=1.0)).save(preview)
    return [
        (f"x={unknown}?env_id={BUMP}", r"dqn\.zip: cannot be loaded: .*algorithm that does not evaluate .*"
                                       r"stable_baselines3\.dqn\.policies.*known: PPO, A2C, SAC"),
        (f"x={corrupt}?env_id={BUMP}", r"corrupt\.zip: cannot be loaded: .*not a zip archive"),
        (f"x={models['sac']}", r"sac\.zip has no config\.yaml .* no rl-zoo3 run folder.*give env_id="),
        (f"x={models['sac']}?env_id=AARB/Nowhere-v2", r"option env_id='AARB/Nowhere-v2' is not a registered env ID"),
        (f"x={preview}?env_id={BUMP}", r"preview\.zip: the model's observation space has shape \(35,\).*\(15,\)"),
        (f"x={models['ppo']}?env_id={BUMP}&preview_s=1.0", r"ppo\.zip: the model's observation space has shape \(15,\)"
                                                         r".*\(35,\)"),
        (f"x={models['ppo']}?env_id={BUMP}&colour=red", r"unknown option\(s\) \['colour'\].*allowed: \['env_id'"),
        (f"x={models['ppo']}?env_id={BUMP}&vecnormalize=missing.pkl", r"vecnormalize='missing\.pkl' is not a file"),
        (f"x={models['ppo']}?env_id={BUMP}&vecnormalize={corrupt}", r"ppo\.zip: cannot be loaded: .*corrupt\.zip: not "
                                                                   r"VecNormalize statistics"),
    ]


def test_bad_models_and_options_are_named(models, tmp_path):
    for policy, message in _bad_inputs(models, tmp_path):
        with pytest.raises(ValueError, match=message):
            parse_policy(policy)


def test_an_rl_zoo3_folder_with_a_wrapper_or_without_its_env_is_named(models, tmp_path):
    run = _write_zoo_run(tmp_path / "logs", models["ppo"], {})
    params = run / BUMP.replace("/", "-")
    config = yaml.load((params / "config.yml").read_text(), Loader=yaml.UnsafeLoader)
    (params / "config.yml").write_text(yaml.dump(OrderedDict({**config, "frame_stack": 4})))
    with pytest.raises(ValueError, match=r"config\.yml: frame_stack=4: the model observed through it"):
        parse_policy(f"zoo={run}")
    (params / "config.yml").write_text("!!python/object/apply:os.system ['true']\n")
    with pytest.raises(ValueError, match=r"config\.yml: not an rl-zoo3 YAML file .*no other Python object"):
        parse_policy(f"zoo={run}")


class _Recording:
    """A policy with its actions kept, one array per step."""

    def __init__(self, policy):
        self.policy, self.actions = policy, []

    def reset(self):
        self.policy.reset()

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        action, state = self.policy.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        self.actions.append(np.asarray(action, dtype=np.float64).reshape(-1))
        return action, state


def test_a_recurrent_policy_keeps_its_state_per_car(models):
    """A RecurrentPPO's actions in a batch of three cars are those of each car driven alone (in a vector env of one
    car, and in a scalar env): each car's LSTM state is its own; and the state matters (with it dropped at every
    step, the actions differ)."""
    policy = AgentPolicy.load(models["ppo_lstm"])
    policy.model.policy.action_net.weight.data *= 30.0  # actions of a visible size (an untrained net's: ~1e-3)
    kwargs = {**ENV_IDS[BUMP], "sensor_noise": 0.05, "control_hz": 50.0}  # noise: each car sees its own
    seeds = [0, 1, 2]
    batch = _Recording(policy)
    run_episodes(AARBVectorEnv(num_envs=3, **kwargs), batch, seeds)
    together = np.array(batch.actions)  # (steps, cars)
    for car, seed in enumerate(seeds):
        alone = _Recording(policy)
        run_episodes(AARBVectorEnv(num_envs=1, **kwargs), alone, [seed])
        # float32 arithmetic: a batch of 3 and a batch of 1 round apart (~1e-8 here), and the closed loop carries it
        np.testing.assert_allclose(together[:, car], np.array(alone.actions)[:, 0], rtol=0, atol=1e-6)
    scalar = _Recording(policy)  # and a scalar env's episode (run_episode) is the vector env's car
    run_episode(AARBEnv(**kwargs), scalar, seeds[0])
    np.testing.assert_allclose(together[:, 0], np.array(scalar.actions)[:, 0], rtol=0, atol=1e-6)

    class Forgetful(_Recording):
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return super().predict(obs, None, np.ones(len(obs), dtype=bool), deterministic)

    forgetful = Forgetful(policy)
    run_episodes(AARBVectorEnv(num_envs=3, **kwargs), forgetful, seeds)
    assert np.abs(np.array(forgetful.actions) - together).max() > 1e-2
    assert np.abs(together).max() > 3e-2


def _zoo_train(args: list[str], cwd: Path) -> None:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1",
           "PYTHONPATH": os.pathsep.join([str(REPO_ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    process = subprocess.run([sys.executable, "-m", "rl_zoo3.train", *args], cwd=cwd, env=env, capture_output=True,
                             text=True, timeout=300)
    assert process.returncode == 0, f"rl_zoo3.train exited {process.returncode}:\n{process.stderr[-3000:]}"


@pytest.mark.slow
@pytest.mark.integration
@pytest.mark.long
def test_a_model_trained_by_rl_zoo3_evaluates_from_its_folder(tmp_path):
    pytest.importorskip("rl_zoo3", reason="rl-zoo3 is not installed (the optional extra: pip install -e '.[zoo]')")
    hyperparams = tmp_path / "ppo.yml"
    hyperparams.write_text(yaml.safe_dump({BUMP: {
        "n_envs": 2, "n_timesteps": 512, "policy": "MlpPolicy", "normalize": True, "n_steps": 128, "batch_size": 64,
        "n_epochs": 1, "gamma": 0.995, "policy_kwargs": "dict(net_arch=[16])",
        "env_kwargs": {"gamma": 0.995, "speed_kmh": 90.0}}}))
    logs = tmp_path / "logs"
    _zoo_train(["--algo", "ppo", "--env", BUMP, "--gym-packages", "aarb_env", "--conf-file", str(hyperparams),
                "-n", "512", "-f", str(logs), "--seed", "3", "--num-threads", "1", "--eval-freq", "256",
                "--eval-episodes", "1"], REPO_ROOT)
    run = logs / "ppo" / f"{BUMP.replace('/', '-')}_1"
    [spec] = [parse_policy(f"zoo={run}")]
    [agent] = spec.runs
    assert agent.env.speed_kmh == 90.0 and agent.seed == 3 and agent.algorithm == "PPO"
    assert [f.name for f in model_files(run)] == [f"{BUMP.replace('/', '-')}.zip", "vecnormalize.pkl"]
    suite = parse_suite(SUITE)
    rows, _ = evaluate_cell(suite, suite.cells()[0], [spec, parse_policy(f"best={run / 'best_model.zip'}")])
    assert [r["status"] for r in rows] == ["ok"] * 4, rows
