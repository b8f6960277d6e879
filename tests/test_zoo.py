"""rl-zoo3 support: hyperparams/ppo.yml and hyperparams/sac.yml, in rl-zoo3's hyperparameter format.

The unit tests read the two files as rl-zoo3 does and hold them to the configs they come from (configs/); the
slow test trains and replays an agent with rl-zoo3's own CLI (the optional extra `.[zoo]`)."""

import importlib
import inspect
import os
import subprocess
import sys
from pathlib import Path

import gymnasium
import pytest
import torch
import yaml
from stable_baselines3 import PPO, SAC

import aarb_env
from aarb_env.episode.config import make_config
from agents.config import experiment as experiment_config
from agents.training.features import ObservationSubset, observation_indices
from agents.training.train import ACTIVATION

REPO_ROOT = Path(__file__).resolve().parents[1]
ALGORITHMS = {"ppo": PPO, "sac": SAC}
ZOO_KEYS = {"n_envs", "n_timesteps", "normalize", "env_kwargs", "env_wrapper", "vec_env_wrapper", "frame_stack",
            "callback", "monitor_kwargs", "noise_type", "noise_std"}
"""Keys rl-zoo3 takes out of an entry before the rest goes to the algorithm's constructor (exp_manager.py)."""
SOURCES = {
    "ppo": {"AARB/Bump-v2": "ppo_bump.yaml", "AARB/DoubleBump-v2": "ppo_double_bump.yaml",
            "AARB/Bank-v2": "ppo_bank.yaml", "AARB/Crown-v2": "ppo_crown.yaml", "AARB/Corner-v2": "ppo_corner.yaml",
            "AARB/RoughRoad-v2": "ppo_rough_road.yaml", "AARB/Gust-v2": "ppo_gust.yaml",
            "AARB/Mixed-v2": "ppo_mixed_in_loop.yaml"},
    "sac": {"AARB/Mixed-v2": "sac_mixed_in_loop.yaml"},
}
"""The config each entry is translated from (env, algorithm and policy alike)."""
SAC_SETTINGS = "sac_mixed_in_loop.yaml"
"""Where the SAC entries without a config of their own take their algorithm and policy settings from."""


def hyperparams(algo: str) -> dict:
    with open(REPO_ROOT / "hyperparams" / f"{algo}.yml") as f:
        return yaml.safe_load(f)


def entries():
    return [(algo, env_id) for algo in ALGORITHMS for env_id in hyperparams(algo)]


def policy_kwargs(entry: dict) -> dict:
    """The entry's policy_kwargs as rl-zoo3 evaluates it (in exp_manager's namespace: nn, importlib)."""
    value = entry.get("policy_kwargs", {})
    return eval(value, {"nn": torch.nn, "importlib": importlib}) if isinstance(value, str) else value


def as_experiment(entry: dict) -> dict:
    """An entry in the terms of an experiment config (agents/config/experiment.py)."""
    normalize = entry.get("normalize", False)
    if isinstance(normalize, str):
        normalize = eval(normalize)
    if not isinstance(normalize, dict):
        normalize = {"norm_obs": bool(normalize), "norm_reward": bool(normalize)}
    kwargs = policy_kwargs(entry)
    extractor = kwargs.get("features_extractor_class")
    assert extractor in (None, ObservationSubset)
    return {
        "algo": {key: value for key, value in entry.items() if key not in ZOO_KEYS | {"policy", "policy_kwargs"}},
        "num_envs": entry["n_envs"], "total_timesteps": int(entry["n_timesteps"]),
        "vec_normalize": (normalize.get("norm_obs", True), normalize.get("norm_reward", True)),
        "actor_bias": entry["policy"] == "MlpPolicy",
        "net_arch": kwargs["net_arch"], "activation": kwargs["activation_fn"], "log_std_init": kwargs["log_std_init"],
        "indices": None if extractor is None else kwargs["features_extractor_kwargs"]["indices"],
    }


def from_config(cfg, env) -> dict:
    """A config in the terms of ``as_experiment`` (its observation indices in ``env``)."""
    return {
        "algo": cfg.algo.params, "num_envs": cfg.num_envs, "total_timesteps": cfg.total_timesteps,
        "vec_normalize": (cfg.vec_normalize_observation, cfg.vec_normalize_reward), "actor_bias": cfg.policy.actor_bias,
        "net_arch": cfg.policy.net_arch, "activation": ACTIVATION[cfg.policy.activation],
        "log_std_init": cfg.policy.log_std_init, "indices": observation_indices(env, cfg.policy.observation),
    }


def test_files_parse_and_name_registered_ids():
    for algo in ALGORITHMS:
        assert set(hyperparams(algo)) == set(aarb_env.ENV_IDS), algo


def test_env_gamma_is_the_algorithms():
    for algo, env_id in entries():
        entry = hyperparams(algo)[env_id]
        assert "gamma" in entry and entry["env_kwargs"]["gamma"] == entry["gamma"], (algo, env_id)


def test_hyperparameter_names_are_known():
    for algo, env_id in entries():
        accepted = set(inspect.signature(ALGORITHMS[algo].__init__).parameters) - {"self", "env"}
        unknown = set(hyperparams(algo)[env_id]) - accepted - ZOO_KEYS
        assert not unknown, (algo, env_id, unknown)
        assert {"n_envs", "n_timesteps", "policy"} <= set(hyperparams(algo)[env_id]), (algo, env_id)


@pytest.mark.parametrize("algo, env_id", entries())
def test_entry_is_its_config(algo, env_id):
    """Each entry trains what `aarb train` trains from its config: the same algorithm, policy and budget, and
    gymnasium.make(ID, **env_kwargs) builds the same env (its observation indices pick the same entries)."""
    entry = hyperparams(algo)[env_id]
    source = SOURCES[algo].get(env_id)
    cfg = experiment_config.load(REPO_ROOT / "configs" / (source or SAC_SETTINGS))
    assert cfg.algo.name == algo
    env = gymnasium.make(env_id, **entry["env_kwargs"]).unwrapped.config
    if source is None:  # the settings of SAC_SETTINGS, on the ID's own env
        assert env == make_config(**{**aarb_env.ENV_IDS[env_id], "gamma": cfg.env.gamma})
    else:
        assert cfg.env_id == env_id and cfg.fidelity_mix is None
        assert env == cfg.env
    assert as_experiment(entry) == from_config(cfg, env)
    assert entry["policy"] in ("MlpPolicy", {"ppo": "agents.training.features.OddActorCriticPolicy",
                                             "sac": "agents.training.features.OddSACPolicy"}[algo])


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1",
           "PYTHONPATH": os.pathsep.join([str(REPO_ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    process = subprocess.run([sys.executable, "-m", *args], cwd=cwd, env=env, capture_output=True, text=True,
                             timeout=300)
    assert process.returncode == 0, f"{' '.join(args)} exited {process.returncode}:\n{process.stdout[-3000:]}\n" \
                                    f"{process.stderr[-3000:]}"
    return process


@pytest.mark.slow
@pytest.mark.integration
@pytest.mark.long
@pytest.mark.parametrize("algo, budget", [("ppo", 2048), ("sac", 500)])
def test_rl_zoo3_trains_and_replays(algo, budget, tmp_path):
    pytest.importorskip("rl_zoo3", reason="rl-zoo3 is not installed (the optional extra: pip install -e '.[zoo]')")
    env_id, logs = "AARB/Bump-v2", tmp_path / "logs"
    # --num-threads 1: torch's default thread pool makes SAC's small updates several times slower on 2 busy cores
    _run(["rl_zoo3.train", "--algo", algo, "--env", env_id, "--gym-packages", "aarb_env",
          "--conf-file", f"hyperparams/{algo}.yml", "-n", str(budget), "-f", str(logs), "--seed", "0",
          "--num-threads", "1"], REPO_ROOT)
    # rl-zoo3's layout: LOGDIR/ALGO/ENV_1/ENV.zip, the ID's slash written as a dash
    name = env_id.replace("/", "-")
    run = logs / algo / f"{name}_1"
    model_file = run / f"{name}.zip"
    assert model_file.is_file(), sorted(p.name for p in logs.rglob("*"))
    entry = hyperparams(algo)[env_id]
    with open(run / name / "config.yml") as f:
        saved = dict(yaml.load(f, Loader=yaml.UnsafeLoader))
    assert saved["env_kwargs"] == entry["env_kwargs"]
    if entry["normalize"]:
        assert (run / name / "vecnormalize.pkl").is_file()
    model = ALGORITHMS[algo].load(model_file, device="cpu")
    assert model.observation_space == gymnasium.make(env_id).observation_space
    assert model.gamma == entry["env_kwargs"]["gamma"]
    assert model.num_timesteps >= budget
    # one whole episode of the bump (600 steps at 100 Hz), replayed without a screen
    replay = _run(["rl_zoo3.enjoy", "--algo", algo, "--env", env_id, "--gym-packages", "aarb_env", "-f", str(logs),
                   "--exp-id", "1", "-n", "600", "--no-render", "--deterministic", "--num-threads", "1"], REPO_ROOT)
    assert f"Loading {model_file}" in replay.stdout
    assert "1 Episodes" in replay.stdout, replay.stdout[-2000:]
