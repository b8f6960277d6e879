"""A sweep's search space: one YAML file of hyperparameters (and env options) with their types and ranges,
validated like the configs (``agents.config.experiment``) and turned into Optuna suggestions.

File format (``configs/sweeps/*.yaml``)::

    params:                                  # key path in the experiment config -> distribution
      algo.learning_rate: {type: float, low: 1.0e-5, high: 1.0e-3, log: true}
      algo.n_epochs: {type: int, low: 3, high: 10}
      policy.net_arch: {type: categorical, choices: [[64, 64], [128, 128]]}
    seeds: 2                                 # training seeds per trial (the objective pools them)
    total_timesteps: 500000                  # budget of each training (default: the config's)
    eval_every_steps: 100000                 # validation interval (what the pruner sees; default: the config's)
    sampler: {name: tpe, seed: 0, n_startup_trials: 4}      # tpe | random
    pruner: {name: median, n_startup_trials: 3, n_warmup_steps: 1}   # median | hyperband | none
    enqueue_config: true                     # trial 0 is the config's own values (the shipped tuning)

Every key path must be one an experiment config accepts: the extremes of each range (and every choice) are
applied to the config and validated (``agents.config.experiment.parse``) before any trial runs, so a bad space fails
with the file, the key and what is allowed. A categorical choice that is not a scalar (a list such as a
``net_arch``) is given to Optuna as its YAML text and read back.
"""

from __future__ import annotations

import copy
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from agents.config.experiment import ExperimentConfig, parse
from agents.config.files import read_yaml, set_key_path
from agents.config.reader import Reader
from agents.errors import ConfigError

TYPES = ("float", "int", "categorical")
SAMPLERS = ("tpe", "random")
PRUNERS = ("median", "hyperband", "none")
SPACE_KEYS = ("params", "seeds", "total_timesteps", "eval_every_steps", "sampler", "pruner", "enqueue_config")
SCALARS = (bool, int, float, str, type(None))


@dataclass(frozen=True)
class Param:
    """One dimension: ``name`` is the config key path; ``low``/``high``/``log`` or ``choices``."""

    name: str
    type: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    choices: tuple = ()

    def suggest(self, trial):
        """The trial's value of this dimension (its config value)."""
        if self.type == "float":
            return trial.suggest_float(self.name, self.low, self.high, log=self.log)
        if self.type == "int":
            return trial.suggest_int(self.name, int(self.low), int(self.high), log=self.log)
        return decode(trial.suggest_categorical(self.name, [encode(c) for c in self.choices]))

    def extremes(self) -> list:
        """The values validated against the config: both ends of a range, every choice."""
        if self.type == "categorical":
            return list(self.choices)
        cast = int if self.type == "int" else float
        return [cast(self.low), cast(self.high)]


def encode(choice):
    """A categorical choice as Optuna stores it: scalars as they are, anything else as its YAML text."""
    return choice if isinstance(choice, SCALARS) else yaml.safe_dump(choice, default_flow_style=True).strip()


def decode(value):
    """The config value of a stored choice (``encode``'s inverse)."""
    if isinstance(value, str) and value[:1] in "[{":
        return yaml.safe_load(value)
    return value


@dataclass(frozen=True)
class SearchSpace:
    params: tuple
    seeds: int = 1
    total_timesteps: int | None = None
    eval_every_steps: int | None = None
    sampler: dict = field(default_factory=lambda: {"name": "tpe", "seed": 0})
    pruner: dict = field(default_factory=lambda: {"name": "median"})
    enqueue_config: bool = True
    source: str = "<space>"

    def to_dict(self) -> dict:
        return {"params": {p.name: _param_dict(p) for p in self.params}, "seeds": self.seeds,
                "total_timesteps": self.total_timesteps, "eval_every_steps": self.eval_every_steps,
                "sampler": dict(self.sampler), "pruner": dict(self.pruner),
                "enqueue_config": self.enqueue_config}

    @property
    def sha256(self) -> str:
        """What identifies the space (a study keeps it: a worker with another space is refused)."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()

    def overrides(self, values: dict) -> dict:
        """``{key path: config value}`` of a trial's Optuna params (categoricals decoded)."""
        return {p.name: decode(values[p.name]) for p in self.params if p.name in values}

    def config_values(self, data: dict) -> dict:
        """The config mapping's own value of every dimension, as Optuna params (for ``enqueue_config``);
        a dimension the config leaves at its default, or whose value is outside the range, is left out
        (then sampled)."""
        resolved = parse(copy.deepcopy(data), "<config>").to_dict()
        values = {}
        for p in self.params:
            value = _lookup(resolved, p.name)
            if value is _MISSING:
                continue
            if p.type == "categorical":
                if value in p.choices:
                    values[p.name] = encode(value)
            elif isinstance(value, (int, float)) and not isinstance(value, bool) and p.low <= value <= p.high:
                values[p.name] = int(value) if p.type == "int" else float(value)
        return values


_MISSING = object()


def _lookup(data: dict, path: str):
    """``data[a][b]`` of 'a.b' in a resolved config (``algo.x`` is top level in it), or _MISSING."""
    node = data
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return _MISSING
        node = node[key]
    return node


def _param_dict(p: Param) -> dict:
    if p.type == "categorical":
        return {"type": p.type, "choices": list(p.choices)}
    return {"type": p.type, "low": p.low, "high": p.high, "log": p.log}


def with_overrides(data: dict, overrides: dict, source: str) -> dict:
    """A copy of a config mapping with ``{key path: value}`` set."""
    data = copy.deepcopy(data)
    for key, value in overrides.items():
        set_key_path(data, key, copy.deepcopy(value), source)
    return data


def _param(reader: Reader, name: str, spec) -> Param:
    key = f"params.{name}"
    if not isinstance(spec, dict):
        reader.fail(key, f"{spec!r}; allowed: a mapping such as {{type: float, low: 1e-5, high: 1e-3, log: true}}")
    sub = Reader(reader.source, spec, key)
    kind = sub.get("type", str, required=True, choices=TYPES)
    if kind == "categorical":
        sub.known(("type", "choices"))
        choices = sub.get("choices", list, required=True)
        if not choices:
            reader.fail(f"{key}.choices", "is empty; allowed: a non-empty list of values")
        texts = [json.dumps(c, sort_keys=True) for c in choices]
        if len(set(texts)) != len(texts):
            reader.fail(f"{key}.choices", f"{choices!r} repeats a value; allowed: distinct values")
        return Param(name, kind, choices=tuple(choices))
    sub.known(("type", "low", "high", "log"))
    number = int if kind == "int" else (int, float)
    low = sub.get("low", number, required=True, low=-1e12, high=1e12)
    high = sub.get("high", number, required=True, low=-1e12, high=1e12)
    log = sub.get("log", bool, False)
    if not low < high:
        reader.fail(key, f"low {low!r} >= high {high!r}; allowed: low < high")
    if log and low <= 0:
        reader.fail(f"{key}.low", f"{low!r} with log: true; allowed: low > 0 on a log scale")
    return Param(name, kind, float(low), float(high), log)


def _options(reader: Reader, key: str, choices, defaults: dict, numbers: dict) -> dict:
    sub = reader.sub(key)
    sub.known(("name",) + tuple(numbers))
    options = {"name": sub.get("name", str, defaults["name"], choices=choices)}
    for name, (kind, low, high) in numbers.items():
        value = sub.get(name, kind, None, low, high)
        if value is not None:
            options[name] = value
    return options


def parse_space(data, source: str, config_data: dict) -> SearchSpace:
    """Validate a search-space mapping against the experiment config mapping it sweeps (``config_data``)."""
    top = Reader(source, data)
    top.known(SPACE_KEYS)
    params_data = top.get("params", dict, required=True)
    if not params_data:
        top.fail("params", "is empty; allowed: {config.key.path: {type: ..., ...}} with at least one entry")
    params = tuple(_param(top, name, spec) for name, spec in params_data.items())
    for p in params:
        if p.name in ("seed", "name", "output_dir", "total_timesteps") or p.name.startswith("eval."):
            top.fail(f"params.{p.name}", "is not a hyperparameter: the seed, the name, the output directory, the "
                                         "budget and the evaluation (validation split, interval) are the sweep's "
                                         "own (the space's seeds, total_timesteps, eval_every_steps)")
        for value in p.extremes():
            try:
                parse(with_overrides(config_data, {p.name: value}, source), f"{source}: params.{p.name} = {value!r}")
            except ConfigError as error:
                raise ConfigError(f"{source}: params.{p.name}: the value {value!r} does not make a valid config: "
                                  f"{error}") from None
    total = top.get("total_timesteps", (int, type(None)), None, 1, 10**10)
    space = SearchSpace(
        params=params, seeds=top.get("seeds", int, 1, 1, 100), total_timesteps=total,
        eval_every_steps=top.get("eval_every_steps", (int, type(None)), None, 1, 10**10),
        sampler=_options(top, "sampler", SAMPLERS, {"name": "tpe"},
                         {"seed": (int, 0, 2**31 - 1), "n_startup_trials": (int, 0, 10_000)}),
        pruner=_options(top, "pruner", PRUNERS, {"name": "median"},
                        {"n_startup_trials": (int, 0, 10_000), "n_warmup_steps": (int, 0, 10**10),
                         "reduction_factor": (int, 2, 100)}),
        enqueue_config=top.get("enqueue_config", bool, True), source=source)
    space.sampler.setdefault("seed", 0)
    return space


def load_space(path: str | Path, config_data: dict) -> SearchSpace:
    return parse_space(read_yaml(path, "search space"), str(path), config_data)


def experiment(config_data: dict, space: SearchSpace, values: dict, seed: int, source: str) -> ExperimentConfig:
    """The experiment config of a trial's values and one training seed (the space's budget)."""
    data = with_overrides(config_data, space.overrides(values), source)
    data["seed"] = seed
    if space.total_timesteps is not None:
        data["total_timesteps"] = space.total_timesteps
    if space.eval_every_steps is not None:
        data.setdefault("eval", {})["every_steps"] = space.eval_every_steps
    return parse(data, source)
