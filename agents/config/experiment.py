"""Experiment configs: one YAML file per experiment, validated on load into typed objects.

An unknown key, a wrong type or a value out of range raises ``ConfigError`` naming the file, the key
path (e.g. ``algo.learning_rate``) and what is allowed. Command-line overrides ``key.path=value`` are
parsed with ``yaml.safe_load`` (never ``eval``) and validated the same way; ``base:`` inheritance is
resolved before (``agents.config.files``).

The env is resolved here, once: the env ID's defaults under ``env.kwargs`` into a frozen ``EnvConfig``
(``ExperimentConfig.env``). One discount factor: the env prices an early termination as
r_min / (1 - gamma) with the gamma the algorithm discounts with. When only one of ``env.kwargs.gamma`` and
``algo.gamma`` is set, the other takes its value; when neither is, both take stable-baselines3's default
(0.99); set to different values, they are a ConfigError naming both.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from aarb_env.episode.config import PREVIEW_POINTS, EnvConfig
from aarb_env.episode.observation import observation_names
from aarb_env.physics.fidelities import FIDELITIES
from aarb_env.physics.scenarios import SCENARIOS
from aarb_env.registration import ENV_IDS, former_id
from agents.algorithms import ALGORITHMS, NUMBER
from agents.config.files import apply_overrides, read_config
from agents.config.reader import Reader
from agents.config.shipped import is_base
from agents.controllers import baselines
from agents.envspec import env_mapping, resolve_env
from agents.errors import ConfigError
from agents.protocol.splits import MAX_EPISODES, Split

FINETUNE_KEY = "finetune"
"""``algo.finetune``: PPO after DAgger, ``{total_timesteps: N, <PPO hyperparameters>}``."""
ACTIVATIONS = ("tanh", "relu", "elu")
ODD_ACTIVATIONS = ("tanh",)
"""Activations f with f(-x) = -f(x): only with them is a bias-free actor odd, pi(-s) = -pi(s)."""
PREVIEW_ENCODERS = ("basis", "conv")
"""How a network may see the road preview (``agents.training.features.PreviewEncoder``)."""
RESIDUAL_BASES = ("lqr", "lqi", "hinf", "preview_lqr")
"""The classical controllers a residual agent may build on."""
NEEDS_PREVIEW = ("preview_lqr",)
"""Bases that read the env's road preview (``preview_s`` > 0)."""


def check_residual(name: str, env: EnvConfig) -> None:
    """ValueError naming ``name`` when it is not a residual base, or needs a preview the env lacks."""
    if name not in RESIDUAL_BASES:
        raise ValueError(f"{name!r} is not a residual base; allowed: {list(RESIDUAL_BASES)}")
    if name in NEEDS_PREVIEW and env.preview_s <= 0:
        raise ValueError(f"{name!r} reads the road preview, and the env has none (preview_s={env.preview_s}); "
                         "set env.kwargs.preview_s > 0 or pick one of "
                         f"{[b for b in RESIDUAL_BASES if b not in NEEDS_PREVIEW]}")


SB3_GAMMA = 0.99
"""stable-baselines3's default discount factor of PPO and SAC (their constructors' ``gamma``)."""


@dataclass
class AlgoConfig:
    name: str = "ppo"
    params: dict = field(default_factory=dict)
    finetune: dict | None = None
    """An imitation only (``Algorithm.finetune``): the hyperparameters of the fine-tuning after it, with its
    ``total_timesteps``."""

    @property
    def model_params(self) -> dict:
        """The keyword arguments of the stable-baselines3 model: the config's hyperparameters, or for an imitation
        its fine-tuning's (with the one gamma): the imitation's own settings are not the model's."""
        spec = ALGORITHMS[self.name]
        if not spec.imitation:
            return {k: schedule(v) for k, v in self.params.items() if k not in spec.policy_params}
        params = {k: schedule(v) for k, v in (self.finetune or {}).items() if k != "total_timesteps"}
        return {**params, "gamma": self.params["gamma"]}

    @property
    def policy_params(self) -> dict:
        """The hyperparameters that configure the policy network (``Algorithm.policy_params``)."""
        return {k: v for k, v in self.params.items() if k in ALGORITHMS[self.name].policy_params}

    @property
    def finetune_steps(self) -> int:
        return int((self.finetune or {}).get("total_timesteps", 0))


@dataclass
class PolicyConfig:
    net_arch: list = field(default_factory=lambda: [64, 64])
    actor_net_arch: list | None = None
    """The actor's hidden layers when they differ from the critic's ``net_arch`` (``[]``: a linear actor, a gain
    on the observation); None: ``net_arch`` for both."""
    activation: str = "tanh"
    log_std_init: float = -1.0
    observation: list | None = None
    """The env observation's entries the network sees (by name; None: all of them)."""
    actor_bias: bool = True
    """False: a bias-free actor, odd in the observation (``agents.training.features.OddActorCriticPolicy``)."""
    residual: str | None = None
    """A classical controller the action is added to (``agents.training.residual``; None: the action is the
    network's)."""
    preview_encoder: dict | None = None
    """How the network sees the road preview (``agents.training.features.PreviewEncoder``): ``{kind: basis, size: n}``
    or ``{kind: conv, size: channels, kernel: k}``; None: the raw heights."""


@dataclass
class EvalConfig:
    every_steps: int = 100_000
    episodes: int = 1
    scenarios: list = field(default_factory=lambda: ["bump", "double_bump", "bank", "corner"])
    baselines: list = field(default_factory=lambda: ["passive", "lqr", "lqi"])
    figure_scenario: str = "bank"
    validation_episodes: int = 16
    """Episodes of the frozen validation split (``agents.protocol.splits``) the checkpoint is selected on."""
    validation_seed: int | None = None
    """The validation split's generator entropy (None: ``agents.protocol.splits.SPLIT_ENTROPY``)."""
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
    policy it starts from (``agents.training.callbacks.CriticWarmup``; a residual's base, DAgger's imitation)."""
    termination_cap: float | None = None
    """Training only, on normalised rewards: an early termination costs at most this many of its episode's
    normalisers (``agents.training.vec_env.FleetVecEnv``); None: the env's price r_min / (1 - gamma) over the
    normaliser, up to 10^5 of them on a small bump. Evaluation always prices the env's way."""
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
            "policy": {"net_arch": list(self.policy.net_arch),
                       **({} if self.policy.actor_net_arch is None
                          else {"actor_net_arch": list(self.policy.actor_net_arch)}),
                       "activation": self.policy.activation,
                       "log_std_init": self.policy.log_std_init, "actor_bias": self.policy.actor_bias,
                       **({} if self.policy.observation is None else {"observation": list(self.policy.observation)}),
                       **({} if self.policy.residual is None else {"residual": self.policy.residual}),
                       **({} if self.policy.preview_encoder is None
                          else {"preview_encoder": dict(self.policy.preview_encoder)})},
            "num_envs": self.num_envs,
            "vec_normalize": {"observation": self.vec_normalize_observation, "reward": self.vec_normalize_reward},
            "total_timesteps": self.total_timesteps, "seed": self.seed, "output_dir": self.output_dir,
            "checkpoint_every_steps": self.checkpoint_every_steps, "critic_warmup_steps": self.critic_warmup_steps,
            **({} if self.termination_cap is None else {"termination_cap": self.termination_cap}),
            "eval": {"every_steps": self.eval.every_steps, "episodes": self.eval.episodes,
                     "scenarios": list(self.eval.scenarios), "baselines": list(self.eval.baselines),
                     "figure_scenario": self.eval.figure_scenario,
                     "validation_episodes": self.eval.validation_episodes, "patience": self.eval.patience,
                     **({} if self.eval.validation_seed is None else {"validation_seed": self.eval.validation_seed})},
        }


TOP_KEYS = ("name", "env", "algo", "policy", "num_envs", "vec_normalize", "total_timesteps", "seed", "output_dir",
            "checkpoint_every_steps", "critic_warmup_steps", "termination_cap", "eval")


def _resolve_env(top: Reader, env_id: str, env_kwargs: dict, params: dict) -> EnvConfig:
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


def _fidelity_mix(env: Reader, num_envs: int) -> dict | None:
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
            env.fail(f"{key}.{name}", f"{share!r} of num_envs={num_envs} is no car; "
                                      f"allowed: a share >= {1 / num_envs:.3g}")
    if abs(sum(mix.values()) - 1.0) > 1e-9:
        env.fail(key, f"{mix!r}: the shares sum to {sum(mix.values()):g}; allowed: shares summing to 1")
    return {name: float(share) for name, share in mix.items()}


LINEAR = "lin_"
"""rl-zoo3's prefix of a linearly decaying hyperparameter: ``lin_<initial>`` falls to 0 at the training's end."""


def linear_start(value: str) -> float:
    """The initial value of ``lin_<initial>``; ValueError for anything else."""
    if not value.startswith(LINEAR):
        raise ValueError(value)
    return float(value[len(LINEAR):])


def schedule(value):
    """A hyperparameter as SB3 takes it: a number, or for ``lin_<initial>`` SB3's ``LinearSchedule`` from the
    initial value to 0 over the training (progress 1 -> 0)."""
    if not isinstance(value, str):
        return value
    from stable_baselines3.common.utils import LinearSchedule

    return LinearSchedule(linear_start(value), 0.0, 1.0)


def _algo_params(algo: Reader, name: str) -> dict:
    """The hyperparameters of algorithm ``name`` set in ``algo`` (each checked against its ``params``)."""
    params = {}
    for key, (kind, low, high) in ALGORITHMS[name].params.items():
        if key in algo.data:
            value = algo.data[key]
            if isinstance(value, str) and key in ("ent_coef", "target_entropy"):
                if not (value == "auto" or value.startswith("auto_")):
                    algo.fail(algo.key(key), f"{value!r}; allowed: a number or 'auto' / 'auto_<init>'")
                params[key] = value
            elif isinstance(value, str) and value.startswith(LINEAR) and key == "learning_rate" \
                    and not ALGORITHMS[name].imitation:
                params[key] = value
                try:
                    in_range = low <= linear_start(value) <= high
                except ValueError:
                    in_range = False
                if not in_range:
                    algo.fail(algo.key(key), f"{value!r}; allowed: a number in [{low:g}, {high:g}] or "
                                             f"'lin_<initial>' (rl-zoo3's linear decay to 0 over the training)")
            else:
                params[key] = algo.check(algo.key(key), value, kind if kind != NUMBER else (int, float), low, high)
    return params


def _residual(policy: Reader, env: EnvConfig) -> str | None:
    """``policy.residual``: a classical base of ``agents.training.residual.RESIDUAL_BASES`` the env can drive."""
    name = policy.get("residual", (str, type(None)), default=None)
    if name is None:
        return None
    try:
        check_residual(name, env)
    except ValueError as error:
        policy.fail(policy.key("residual"), str(error))
    return name


def _preview_encoder(policy: Reader, env: EnvConfig) -> dict | None:
    """``policy.preview_encoder``: ``{kind: basis|conv, size: n[, kernel: k]}`` on an env with a road preview."""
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


def _default(config_class, name: str):
    """A config key's default, written once: the dataclass field's."""
    f = {f.name: f for f in dataclasses.fields(config_class)}[name]
    return f.default_factory() if f.default is dataclasses.MISSING else f.default


def _termination_cap(top, env: EnvConfig) -> float | None:
    cap = top.get("termination_cap", (int, float, type(None)), default=None, low=0.0, high=1e12)
    if cap is not None and not env.normalized:
        top.fail(top.key("termination_cap"), f"{cap!r} with rewards that are not normalised (scenario "
                                             f"{env.scenario!r}, normalize={env.normalize!r}): it caps a multiple of "
                                             "the episode's normaliser; allowed: leave it out, or normalised rewards")
    return None if cap is None else float(cap)


def parse(data: dict, source: str = "<dict>", default_name: str = "experiment",
          saved_run: bool = False) -> ExperimentConfig:
    """Validate a config mapping (already loaded from YAML). ``saved_run``: the config of a run trained before,
    whose env ID of a former version is read as the current one (its model drives today's dynamics); a config to
    train names a current ID."""
    top = Reader(source, data)
    if "normalize" in top.data:
        top.fail("normalize", "is now `vec_normalize` (SB3's VecNormalize statistics); the env's reward "
                              "normaliser is `env.kwargs.normalize`")
    top.known(TOP_KEYS)
    env = top.sub("env")
    env.known(("id", "kwargs", "fidelity_mix"))
    env_id = env.get("id", str, required=True)
    if former_id(env_id) is not None:
        if not saved_run:
            env.fail(env.key("id"), f"{env_id!r} is a former version, no longer registered: use {former_id(env_id)!r} "
                           f"(aarb_env.registration.VERSION_HISTORY says what changed)")
        env_id = former_id(env_id)
    env.check(env.key("id"), env_id, str, choices=sorted(ENV_IDS))
    env_kwargs = dict(env.get("kwargs", dict, default={}))
    algo = top.sub("algo")
    algo_name = algo.get("name", str, required=True, choices=sorted(ALGORITHMS))
    spec = ALGORITHMS[algo_name]
    algo.known(("name",) + tuple(spec.params) + ((FINETUNE_KEY,) if spec.finetune else ()))
    params = {**spec.defaults, **_algo_params(algo, algo_name)}
    finetune = None
    if spec.finetune and FINETUNE_KEY in algo.data:
        tune = algo.sub(FINETUNE_KEY)
        tune.known(("total_timesteps",) + tuple(k for k in ALGORITHMS[spec.finetune].params if k != "gamma"))
        finetune = {"total_timesteps": tune.get("total_timesteps", int, required=True, low=1, high=10**10),
                    **_algo_params(tune, spec.finetune)}
    env_config = _resolve_env(top, env_id, env_kwargs, params)
    fidelity_mix = _fidelity_mix(env, top.get("num_envs", int, _default(ExperimentConfig, "num_envs"), 1, 4096))
    policy = top.sub("policy")
    policy.known(("net_arch", "actor_net_arch", "activation", "log_std_init", "observation", "actor_bias", "residual",
                  "preview_encoder"))
    net_arch = policy.get("net_arch", list, default=_default(PolicyConfig, "net_arch"))
    for i, width in enumerate(net_arch):
        policy.check(f"policy.net_arch[{i}]", width, int, 1, 4096)
    actor_net_arch = policy.get("actor_net_arch", (list, type(None)), default=None)
    for i, width in enumerate(actor_net_arch or []):
        policy.check(f"policy.actor_net_arch[{i}]", width, int, 1, 4096)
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
    if spec.imitation and normalize.get("observation", bool, _default(ExperimentConfig, "vec_normalize_observation")):
        normalize.fail("vec_normalize.observation",
                       f"true with algo {algo_name}: its aggregated observations would be normalised with statistics "
                       "that change as it drives; allowed: false")
    evaluation = top.sub("eval")
    evaluation.known(("every_steps", "episodes", "scenarios", "baselines", "figure_scenario", "validation_episodes",
                      "validation_seed", "patience"))
    validation_seed = evaluation.get("validation_seed", (int, type(None)), default=None)
    if validation_seed is not None:
        try:
            Split("validation", 1, validation_seed)
        except ValueError as error:
            evaluation.fail(evaluation.key("validation_seed"), str(error))
    scenarios = evaluation.get("scenarios", list, default=_default(EvalConfig, "scenarios"))
    for i, s in enumerate(scenarios):
        evaluation.check(f"eval.scenarios[{i}]", s, str, choices=[n for n in SCENARIOS if n != "mixed"])
    names = evaluation.get("baselines", list, default=_default(EvalConfig, "baselines"))
    for i, b in enumerate(names):
        evaluation.check(f"eval.baselines[{i}]", b, str, choices=list(baselines.POLICIES))
    residual = _residual(policy, env_config)
    if residual is not None and spec.imitation:
        policy.fail(policy.key("residual"), f"{residual!r} with algo {algo_name}: the imitation learns the "
                                            "clairvoyant's whole action; allowed with "
                                            f"{' or '.join(n for n, a in ALGORITHMS.items() if not a.imitation)}")
    activation = policy.get("activation", str, _default(PolicyConfig, "activation"), choices=ACTIVATIONS)
    actor_bias = policy.get("actor_bias", bool, _default(PolicyConfig, "actor_bias"))
    if not actor_bias and spec.recurrent:
        policy.fail(policy.key("actor_bias"), f"false with algo {algo_name}: there is no bias-free recurrent policy "
                                              "(its LSTM has biases); allowed: true")
    if residual is not None and spec.recurrent:
        memoryless = [n for n, a in ALGORITHMS.items() if not (a.imitation or a.recurrent)]
        policy.fail(policy.key("residual"), f"{residual!r} with algo {algo_name}: a residual needs a memoryless "
                                            f"agent; allowed with {' or '.join(memoryless)}")
    if not actor_bias and activation not in ODD_ACTIVATIONS:
        policy.fail(policy.key("actor_bias"), f"false needs an odd activation {list(ODD_ACTIVATIONS)} (the bias-free "
                                              f"actor is odd only then), got activation {activation!r}")
    return ExperimentConfig(
        name=top.get("name", str, default=default_name),
        env_id=env_id, env=env_config, fidelity_mix=fidelity_mix,
        algo=AlgoConfig(algo_name, params, finetune),
        policy=PolicyConfig(net_arch=list(net_arch),
                            actor_net_arch=None if actor_net_arch is None else list(actor_net_arch),
                            activation=activation,
                            log_std_init=policy.get("log_std_init", float, _default(PolicyConfig, "log_std_init"),
                                                    -10.0, 5.0),
                            observation=None if policy_observation is None else list(policy_observation),
                            actor_bias=actor_bias, residual=residual,
                            preview_encoder=_preview_encoder(policy, env_config)),
        num_envs=top.get("num_envs", int, _default(ExperimentConfig, "num_envs"), 1, 4096),
        vec_normalize_observation=normalize.get("observation", bool,
                                                _default(ExperimentConfig, "vec_normalize_observation")),
        vec_normalize_reward=normalize.get("reward", bool, _default(ExperimentConfig, "vec_normalize_reward")),
        total_timesteps=top.get("total_timesteps", int, _default(ExperimentConfig, "total_timesteps"), 1, 10**10),
        seed=top.get("seed", int, _default(ExperimentConfig, "seed"), 0, 2**31 - 1),
        output_dir=top.get("output_dir", str, _default(ExperimentConfig, "output_dir")),
        checkpoint_every_steps=top.get("checkpoint_every_steps", int,
                                       _default(ExperimentConfig, "checkpoint_every_steps"), 1, 10**10),
        critic_warmup_steps=top.get("critic_warmup_steps", int, _default(ExperimentConfig, "critic_warmup_steps"),
                                    0, 10**10),
        termination_cap=_termination_cap(top, env_config),
        eval=EvalConfig(every_steps=evaluation.get("every_steps", int, _default(EvalConfig, "every_steps"), 1, 10**10),
                        episodes=evaluation.get("episodes", int, _default(EvalConfig, "episodes"), 1, 1000),
                        scenarios=list(scenarios), baselines=list(names),
                        figure_scenario=evaluation.get("figure_scenario", str, _default(EvalConfig, "figure_scenario"),
                                                       choices=[n for n in SCENARIOS if n != "mixed"]),
                        validation_episodes=evaluation.get("validation_episodes", int,
                                                           _default(EvalConfig, "validation_episodes"),
                                                           1, MAX_EPISODES),
                        validation_seed=validation_seed,
                        patience=evaluation.get("patience", int, _default(EvalConfig, "patience"), 0, 10_000)),
        source=source,
    )


def load(path: str | Path, overrides: list[str] | None = None) -> ExperimentConfig:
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
