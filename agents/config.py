"""Experiment configs: one YAML file per experiment, validated on load into typed objects.

An unknown key, a wrong type or a value out of range raises ``ConfigError`` naming the file, the key
path (e.g. ``algo.learning_rate``) and what is allowed. Command-line overrides ``key.path=value`` are
parsed with ``yaml.safe_load`` (never ``eval``) and validated the same way; ``base:`` inheritance is
resolved before (``agents.config_files``).

The env is resolved here, once: the env ID's defaults under ``env.kwargs`` into a frozen ``EnvConfig``
(``ExperimentConfig.env``). One discount factor: the env prices an early termination as
r_min / (1 - gamma) with the gamma the algorithm discounts with. When only one of ``env.kwargs.gamma`` and
``algo.gamma`` is set, the other takes its value; when neither is, both take stable-baselines3's default
(0.99); set to different values, they are a ConfigError naming both.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

from aarb_env.config import PREVIEW_POINTS, EnvConfig
from aarb_env.observation import observation_names
from aarb_env.registration import ENV_IDS
from aarb_env.scenarios import SCENARIOS
from aarb_env.simulator import FIDELITIES
from agents import check_baselines_package
from agents.config_files import apply_overrides, read_config
from agents.envspec import env_mapping, resolve_env
from agents.errors import ConfigError
from agents.shipped import is_base
from agents.splits import MAX_EPISODES, Split

check_baselines_package()  # before the import below: a foreign package of that name fails clearly
import baselines  # noqa: E402


# Per algorithm: the stable-baselines3 hyperparameters a config may set, with their type and range.
_NUM = (int, float)
ALGO_PARAMS = {
    "ppo": {
        "learning_rate": (_NUM, 1e-7, 1.0), "n_steps": (int, 8, 100_000), "batch_size": (int, 8, 1_000_000),
        "n_epochs": (int, 1, 100), "gamma": (_NUM, 0.0, 1.0), "gae_lambda": (_NUM, 0.0, 1.0),
        "clip_range": (_NUM, 0.0, 10.0), "ent_coef": (_NUM, 0.0, 1.0), "vf_coef": (_NUM, 0.0, 10.0),
        "max_grad_norm": (_NUM, 0.0, 100.0), "target_kl": (_NUM, 0.0, 10.0),
        "use_sde": (bool, None, None), "sde_sample_freq": (int, -1, 100_000),
    },
    "sac": {
        "learning_rate": (_NUM, 1e-7, 1.0), "buffer_size": (int, 100, 100_000_000),
        "learning_starts": (int, 0, 100_000_000), "batch_size": (int, 8, 1_000_000), "tau": (_NUM, 0.0, 1.0),
        "gamma": (_NUM, 0.0, 1.0), "train_freq": (int, 1, 100_000), "gradient_steps": (int, -1, 100_000),
        "ent_coef": ((str,) + _NUM, 0.0, 10.0), "target_entropy": ((str,) + _NUM, -100.0, 100.0),
        "use_sde": (bool, None, None), "sde_sample_freq": (int, -1, 100_000),
    },
    "dagger": {
        "rollout_steps": (int, 8, 100_000), "beta_decay": (_NUM, 0.0, 1.0), "action_noise": (_NUM, 0.0, 2.0),
        "epochs": (int, 1, 10_000), "batch_size": (int, 8, 1_000_000), "learning_rate": (_NUM, 1e-7, 1.0),
        "gamma": (_NUM, 0.0, 1.0),
    },
}
DAGGER_DEFAULTS = {"rollout_steps": 700, "beta_decay": 0.5, "action_noise": 0.05, "epochs": 10, "batch_size": 4096,
                   "learning_rate": 1e-3}
"""DAgger's settings (``agents.imitation``): env steps per car per iteration (700: one 7 s episode at 100 Hz),
the expert's share beta_i = beta_decay^i at iteration i, the Gaussian noise added to the driven action (normalised
torque units: DART, Laskey et al. 2017), and the regression's epochs over the aggregated data per iteration,
minibatch size and Adam learning rate."""
FINETUNE_KEY = "finetune"
"""``algo.finetune``: PPO after DAgger, ``{total_timesteps: N, <PPO hyperparameters>}``."""
ACTIVATIONS = ("tanh", "relu", "elu")
ODD_ACTIVATIONS = ("tanh",)
"""Activations f with f(-x) = -f(x): only with them is a bias-free actor odd, pi(-s) = -pi(s)."""
SB3_GAMMA = 0.99
"""stable-baselines3's default discount factor of PPO and SAC (their constructors' ``gamma``)."""


@dataclass
class AlgoConfig:
    name: str = "ppo"
    params: dict = field(default_factory=dict)
    finetune: dict | None = None
    """DAgger only: the PPO hyperparameters of the fine-tuning after it, with its ``total_timesteps``."""

    @property
    def ppo_params(self) -> dict:
        """The hyperparameters of the PPO model that DAgger trains (its fine-tuning's, and the one gamma)."""
        params = {k: v for k, v in (self.finetune or {}).items() if k != "total_timesteps"}
        return {**params, "gamma": self.params["gamma"]}

    @property
    def finetune_steps(self) -> int:
        return int((self.finetune or {}).get("total_timesteps", 0))


@dataclass
class PolicyConfig:
    net_arch: list = field(default_factory=lambda: [64, 64])
    activation: str = "tanh"
    log_std_init: float = -1.0
    observation: list | None = None
    """The env observation's entries the network sees (by name; None: all of them)."""
    actor_bias: bool = True
    """False: a bias-free actor, odd in the observation (``agents.features.OddActorCriticPolicy``)."""
    residual: str | None = None
    """A classical controller the action is added to (``agents.residual``; None: the action is the network's)."""
    preview_encoder: dict | None = None
    """How the network sees the road preview (``agents.features.PreviewEncoder``): ``{kind: basis, size: n}``
    or ``{kind: conv, size: channels, kernel: k}``; None: the raw heights."""


@dataclass
class EvalConfig:
    every_steps: int = 100_000
    episodes: int = 1
    scenarios: list = field(default_factory=lambda: ["bump", "double_bump", "bank", "corner"])
    baselines: list = field(default_factory=lambda: ["passive", "lqr", "lqi"])
    figure_scenario: str = "bank"
    validation_episodes: int = 16
    """Episodes of the frozen validation split (``agents.splits``) the checkpoint is selected on."""
    validation_seed: int | None = None
    """The validation split's generator entropy (None: ``agents.splits.SPLIT_ENTROPY``)."""
    patience: int = 0
    """Stop after this many evaluations without a better validation IQM (0: never)."""


@dataclass
class ExperimentConfig:
    name: str
    env_id: str
    env: EnvConfig
    """The resolved env (the ID's defaults under the config's kwargs; gamma = ``algo.params["gamma"]``)."""
    algo: AlgoConfig
    policy: PolicyConfig
    num_envs: int = 16
    vec_normalize_observation: bool = False
    vec_normalize_reward: bool = False
    total_timesteps: int = 100_000
    seed: int = 0
    output_dir: str = "runs"
    checkpoint_every_steps: int = 100_000
    critic_warmup_steps: int = 0
    """PPO/SAC: env steps at the start of training with the actor frozen, while the critic learns the values of the
    policy it starts from (``agents.callbacks.CriticWarmup``; a residual's base, DAgger's imitation)."""
    eval: EvalConfig = field(default_factory=EvalConfig)
    source: str = "<dict>"
    fidelity_mix: dict | None = None
    """{fidelity: share of the training cars} (None: all on ``env.fidelity``, which validation always uses)."""

    def to_dict(self) -> dict:
        """The resolved config, as a YAML-ready dict (written to the run directory)."""
        return {
            "name": self.name, "env": {"id": self.env_id, "kwargs": env_mapping(self.env),
                                       **({"fidelity_mix": dict(self.fidelity_mix)} if self.fidelity_mix else {})},
            "algo": {"name": self.algo.name, **copy.deepcopy(self.algo.params),
                     **({} if self.algo.finetune is None else {FINETUNE_KEY: copy.deepcopy(self.algo.finetune)})},
            "policy": {"net_arch": list(self.policy.net_arch), "activation": self.policy.activation,
                       "log_std_init": self.policy.log_std_init, "actor_bias": self.policy.actor_bias,
                       **({} if self.policy.observation is None else {"observation": list(self.policy.observation)}),
                       **({} if self.policy.residual is None else {"residual": self.policy.residual}),
                       **({} if self.policy.preview_encoder is None
                          else {"preview_encoder": dict(self.policy.preview_encoder)})},
            "num_envs": self.num_envs,
            "vec_normalize": {"observation": self.vec_normalize_observation, "reward": self.vec_normalize_reward},
            "total_timesteps": self.total_timesteps, "seed": self.seed, "output_dir": self.output_dir,
            "checkpoint_every_steps": self.checkpoint_every_steps, "critic_warmup_steps": self.critic_warmup_steps,
            "eval": {"every_steps": self.eval.every_steps, "episodes": self.eval.episodes,
                     "scenarios": list(self.eval.scenarios), "baselines": list(self.eval.baselines),
                     "figure_scenario": self.eval.figure_scenario,
                     "validation_episodes": self.eval.validation_episodes, "patience": self.eval.patience,
                     **({} if self.eval.validation_seed is None else {"validation_seed": self.eval.validation_seed})},
        }


TOP_KEYS = ("name", "env", "algo", "policy", "num_envs", "vec_normalize", "total_timesteps", "seed", "output_dir",
            "checkpoint_every_steps", "critic_warmup_steps", "eval")


class _Reader:
    """Reads one mapping of the config, naming the file and key path in every error."""

    def __init__(self, source: str, data, path: str = ""):
        self.source, self.path = source, path
        if not isinstance(data, dict):
            self.fail(path or "<top level>", f"must be a mapping, got {type(data).__name__}")
        self.data = data

    def fail(self, key: str, message: str):
        raise ConfigError(f"{self.source}: {key}: {message}")

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def known(self, allowed) -> None:
        unknown = sorted(set(self.data) - set(allowed))
        if unknown:
            self.fail(self.key(unknown[0]), f"unknown key; allowed: {sorted(allowed)}")

    def get(self, name, kind, default=None, low=None, high=None, choices=None, required=False):
        if name not in self.data:
            if required:
                self.fail(self.key(name), "missing (required)")
            return default
        return self.check(self.key(name), self.data[name], kind, low, high, choices)

    def check(self, key, value, kind, low=None, high=None, choices=None):
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if isinstance(value, str) and float in kinds and str not in kinds:
            try:  # YAML 1.1 reads 1e-4 (no dot) as a string
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, bool) and bool not in kinds:
            self.fail(key, f"must be {' or '.join(k.__name__ for k in kinds)}, got a boolean")
        if not isinstance(value, kinds):
            if float in kinds and isinstance(value, int):
                value = float(value)
            else:
                self.fail(key, f"must be {' or '.join(k.__name__ for k in kinds)}, got {type(value).__name__} {value!r}")
        if isinstance(value, (int, float)) and not isinstance(value, bool) and low is not None:
            if not (math.isfinite(value) and low <= value <= high):
                self.fail(key, f"{value!r} is out of range; allowed [{low}, {high}]")
        if choices is not None and value not in choices:
            self.fail(key, f"{value!r} is not allowed; allowed: {list(choices)}")
        return value

    def sub(self, name) -> "_Reader":
        return _Reader(self.source, self.data.get(name, {}), self.key(name))


def _resolve_env(top: _Reader, env_id: str, env_kwargs: dict, params: dict) -> EnvConfig:
    """The env of the config with one gamma for env and algorithm (see the module docstring); ``params``
    gets the algorithm's gamma written in."""
    env_gamma, algo_gamma = env_kwargs.get("gamma"), params.get("gamma")
    numeric = isinstance(env_gamma, (int, float)) and not isinstance(env_gamma, bool)
    if numeric and algo_gamma is not None and not math.isclose(env_gamma, algo_gamma, rel_tol=1e-12, abs_tol=0.0):
        top.fail("env.kwargs.gamma", f"{env_gamma!r} differs from algo.gamma {algo_gamma!r}: the env prices an early "
                                     "termination with the algorithm's discount factor; set one of them (the other "
                                     "takes its value) or set both to the same value")
    gamma = algo_gamma if env_gamma is None else env_gamma
    gamma = SB3_GAMMA if gamma is None else gamma
    if env_gamma is None:
        try:
            EnvConfig(gamma=gamma)
        except ValueError as error:
            top.fail("algo.gamma", f"the env takes the algorithm's gamma (env.kwargs.gamma is not set): {error}")
    try:
        env_config = resolve_env(env_id, {**env_kwargs, "gamma": gamma})
    except ValueError as error:
        top.fail("env.kwargs", str(error))
    params["gamma"] = env_config.gamma
    return env_config


def _fidelity_mix(env: "_Reader", num_envs: int) -> dict | None:
    """``env.fidelity_mix``: {fidelity: share of the training cars}, shares > 0 summing to 1, each at least
    one car of ``num_envs`` (None: every car on ``env.kwargs.fidelity``)."""
    mix = env.get("fidelity_mix", (dict, type(None)), default=None)
    if mix is None:
        return None
    key = env.key("fidelity_mix")
    if not mix:
        env.fail(key, "is empty; allowed: {fidelity: share} with shares > 0 summing to 1")
    for name, share in mix.items():
        env.check(f"{key}.{name}", name, str, choices=list(FIDELITIES))
        env.check(f"{key}.{name}", share, (int, float), 1e-6, 1.0)
        if round(share * num_envs) < 1:
            env.fail(f"{key}.{name}", f"{share!r} of num_envs={num_envs} is no car; allowed: a share >= {1 / num_envs:.3g}")
    if abs(sum(mix.values()) - 1.0) > 1e-9:
        env.fail(key, f"{mix!r}: the shares sum to {sum(mix.values()):g}; allowed: shares summing to 1")
    return {name: float(share) for name, share in mix.items()}


def _algo_params(algo: "_Reader", name: str) -> dict:
    """The hyperparameters of algorithm ``name`` set in ``algo`` (each checked against ``ALGO_PARAMS``)."""
    params = {}
    for key, (kind, low, high) in ALGO_PARAMS[name].items():
        if key in algo.data:
            value = algo.data[key]
            if isinstance(value, str) and key in ("ent_coef", "target_entropy"):
                if not (value == "auto" or value.startswith("auto_")):
                    algo.fail(algo.key(key), f"{value!r}; allowed: a number or 'auto' / 'auto_<init>'")
                params[key] = value
            else:
                params[key] = algo.check(algo.key(key), value, kind if kind != _NUM else (int, float), low, high)
    return params


def _residual(policy: "_Reader", env: EnvConfig) -> str | None:
    """``policy.residual``: a classical base of ``agents.residual.RESIDUAL_BASES`` the env can drive."""
    from agents.residual import RESIDUAL_BASES, check_residual

    name = policy.get("residual", (str, type(None)), default=None)
    if name is None:
        return None
    try:
        check_residual(name, env)
    except ValueError as error:
        policy.fail(policy.key("residual"), str(error))
    return name


def _preview_encoder(policy: "_Reader", env: EnvConfig) -> dict | None:
    """``policy.preview_encoder``: ``{kind: basis|conv, size: n[, kernel: k]}`` on an env with a road preview."""
    from agents.features import PREVIEW_ENCODERS

    if policy.data.get("preview_encoder") is None:
        return None
    encoder = policy.sub("preview_encoder")
    kind = encoder.get("kind", str, required=True, choices=list(PREVIEW_ENCODERS))
    encoder.known(("kind", "size") + (("kernel",) if kind == "conv" else ()))
    size = encoder.get("size", int, default=4, low=1, high=PREVIEW_POINTS if kind == "basis" else 256)
    if env.preview_s <= 0:
        policy.fail(policy.key("preview_encoder"), f"the env has no road preview (preview_s={env.preview_s}); "
                                                   "set env.kwargs.preview_s > 0 or leave the encoder out")
    out = {"kind": kind, "size": size}
    if kind == "conv":
        out["kernel"] = encoder.get("kernel", int, default=3, low=1, high=PREVIEW_POINTS)
    return out


def parse(data: dict, source: str = "<dict>", default_name: str = "experiment") -> ExperimentConfig:
    """Validate a config mapping (already loaded from YAML)."""
    top = _Reader(source, data)
    if "normalize" in top.data:
        top.fail("normalize", "is now `vec_normalize` (SB3's VecNormalize statistics); the env's reward "
                              "normaliser is `env.kwargs.normalize`")
    top.known(TOP_KEYS)
    env = top.sub("env")
    env.known(("id", "kwargs", "fidelity_mix"))
    env_id = env.get("id", str, required=True, choices=sorted(ENV_IDS))
    env_kwargs = dict(env.get("kwargs", dict, default={}))
    algo = top.sub("algo")
    algo_name = algo.get("name", str, required=True, choices=sorted(ALGO_PARAMS))
    algo.known(("name",) + tuple(ALGO_PARAMS[algo_name]) + ((FINETUNE_KEY,) if algo_name == "dagger" else ()))
    params = _algo_params(algo, algo_name)
    finetune = None
    if algo_name == "dagger":
        params = {**DAGGER_DEFAULTS, **params}
        if FINETUNE_KEY in algo.data:
            tune = algo.sub(FINETUNE_KEY)
            tune.known(("total_timesteps",) + tuple(k for k in ALGO_PARAMS["ppo"] if k != "gamma"))
            finetune = {"total_timesteps": tune.get("total_timesteps", int, required=True, low=1, high=10**10),
                        **_algo_params(tune, "ppo")}
    env_config = _resolve_env(top, env_id, env_kwargs, params)
    fidelity_mix = _fidelity_mix(env, top.get("num_envs", int, 16, 1, 4096))
    policy = top.sub("policy")
    policy.known(("net_arch", "activation", "log_std_init", "observation", "actor_bias", "residual", "preview_encoder"))
    net_arch = policy.get("net_arch", list, default=[64, 64])
    for i, width in enumerate(net_arch):
        policy.check(f"policy.net_arch[{i}]", width, int, 1, 4096)
    policy_observation = policy.get("observation", (list, type(None)), default=None)
    if policy_observation is not None:
        env_names = observation_names(env_config)
        allowed = list(env_names) + (["preview"] if any(n.startswith("preview_") for n in env_names) else [])
        for i, name in enumerate(policy_observation):
            policy.check(f"policy.observation[{i}]", name, str, choices=allowed)
        if not policy_observation or len(set(policy_observation)) != len(policy_observation):
            policy.fail("policy.observation", f"{policy_observation!r}; allowed: a non-empty list of distinct names "
                                              "of the env's observation ('preview': all its road-preview entries)")
    normalize = top.sub("vec_normalize")  # SB3's VecNormalize statistics (the env's own `normalize` is another thing)
    normalize.known(("observation", "reward"))
    if algo_name == "dagger" and normalize.get("observation", bool, False):
        normalize.fail("vec_normalize.observation", "true with algo dagger: its aggregated observations would be "
                                                    "normalised with statistics that change as it drives; allowed: false")
    evaluation = top.sub("eval")
    evaluation.known(("every_steps", "episodes", "scenarios", "baselines", "figure_scenario", "validation_episodes",
                      "validation_seed", "patience"))
    validation_seed = evaluation.get("validation_seed", (int, type(None)), default=None)
    if validation_seed is not None:
        try:
            Split("validation", 1, validation_seed)
        except ValueError as error:
            evaluation.fail(evaluation.key("validation_seed"), str(error))
    scenarios = evaluation.get("scenarios", list, default=["bump", "double_bump", "bank", "corner"])
    for i, s in enumerate(scenarios):
        evaluation.check(f"eval.scenarios[{i}]", s, str, choices=[n for n in SCENARIOS if n != "mixed"])
    names = evaluation.get("baselines", list, default=["passive", "lqr", "lqi"])
    for i, b in enumerate(names):
        evaluation.check(f"eval.baselines[{i}]", b, str, choices=list(baselines.POLICIES))
    residual = _residual(policy, env_config)
    if residual is not None and algo_name == "dagger":
        policy.fail(policy.key("residual"), f"{residual!r} with algo dagger: the imitation learns the clairvoyant's "
                                            "whole action; allowed with ppo or sac")
    activation, actor_bias = policy.get("activation", str, "tanh", choices=ACTIVATIONS), policy.get("actor_bias", bool, True)
    if not actor_bias and activation not in ODD_ACTIVATIONS:
        policy.fail(policy.key("actor_bias"), f"false needs an odd activation {list(ODD_ACTIVATIONS)} (the bias-free actor is "
                                  f"odd only then), got activation {activation!r}")
    return ExperimentConfig(
        name=top.get("name", str, default=default_name),
        env_id=env_id, env=env_config, fidelity_mix=fidelity_mix,
        algo=AlgoConfig(algo_name, params, finetune),
        policy=PolicyConfig(net_arch=list(net_arch),
                            activation=activation,
                            log_std_init=policy.get("log_std_init", float, -1.0, -10.0, 5.0),
                            observation=None if policy_observation is None else list(policy_observation),
                            actor_bias=actor_bias, residual=residual,
                            preview_encoder=_preview_encoder(policy, env_config)),
        num_envs=top.get("num_envs", int, 16, 1, 4096),
        vec_normalize_observation=normalize.get("observation", bool, False),
        vec_normalize_reward=normalize.get("reward", bool, False),
        total_timesteps=top.get("total_timesteps", int, 100_000, 1, 10**10),
        seed=top.get("seed", int, 0, 0, 2**31 - 1),
        output_dir=top.get("output_dir", str, "runs"),
        checkpoint_every_steps=top.get("checkpoint_every_steps", int, 100_000, 1, 10**10),
        critic_warmup_steps=top.get("critic_warmup_steps", int, 0, 0, 10**10),
        eval=EvalConfig(every_steps=evaluation.get("every_steps", int, 100_000, 1, 10**10),
                        episodes=evaluation.get("episodes", int, 1, 1, 1000),
                        scenarios=list(scenarios), baselines=list(names),
                        figure_scenario=evaluation.get("figure_scenario", str, "bank",
                                                       choices=[n for n in SCENARIOS if n != "mixed"]),
                        validation_episodes=evaluation.get("validation_episodes", int, 16, 1, MAX_EPISODES),
                        validation_seed=validation_seed,
                        patience=evaluation.get("patience", int, 0, 0, 10_000)),
        source=source,
    )


def load(path: "str | Path", overrides: list[str] | None = None) -> ExperimentConfig:
    """Load (with its ``base:`` chain), override and validate a YAML config file."""
    path = Path(path)
    data = apply_overrides(read_config(path), overrides or [], str(path))
    try:
        return parse(data, str(path), default_name=path.stem)
    except ConfigError as error:
        if is_base(path.stem):
            raise ConfigError(f"{error} ({path.name} is a base, a partial config: train a config that names it "
                              f"with 'base: {path.name}')") from None
        raise
