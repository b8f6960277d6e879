"""The policies of an evaluation, from text: a classical baseline by name (``baselines.POLICIES``) or a
trained agent, a run directory or a model file, optionally labelled (``ppo=runs/ppo-a``) and optionally
several runs under one label (``ppo=runs/a,runs/b``: in each cell every run trained for the cell's kinematic
setup and driver mode drives - one per training seed). A trained run is checked when parsed: its training
config must validate and its model load, so that a bad one fails before any cell runs. A tuned baseline
(``agents.evaluation.tuning``) is a baseline with options per setup and driver mode.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from aarb_env.episode.config import EnvConfig
from agents.config.experiment import ConfigError, parse
from agents.config.files import read_yaml
from agents.controllers import baselines

AGENT_MATCH_KEYS = ("setup", "driver")
"""Env options an agent must have been trained with to drive a cell: the kinematic setup flips the sign of
the bar's yaw authority, the driver mode changes the task and its cost."""


@dataclass(frozen=True)
class AgentRun:
    """One trained run: where its model is and the env it trained on."""

    path: Path
    env: EnvConfig
    seed: int = 0
    """The training seed."""
    residual: str | None = None
    """The classical base its action is a residual on (``agents.training.residual``), None for a plain agent."""

    def matches(self, cell) -> bool:
        return all(getattr(self.env, k) == getattr(cell, k) for k in AGENT_MATCH_KEYS)

    @property
    def trained_for(self) -> str:
        return "/".join(str(getattr(self.env, k)) for k in AGENT_MATCH_KEYS)


@dataclass(frozen=True)
class PolicySpec:
    """A policy of the evaluation: a baseline (no runs) or a trained agent (one or more runs)."""

    label: str
    runs: tuple = field(default_factory=tuple)
    baseline: str | None = None
    """The baseline it is (default: the label), for a classical policy."""
    options: dict = field(default_factory=dict)
    """A tuned baseline's options per ``"<setup>/<driver>"`` (``baselines.make`` keyword arguments)."""

    @property
    def is_agent(self) -> bool:
        return bool(self.runs)

    def make(self, env, cell):
        """The classical policy designed for ``env`` with its options for the cell's setup and driver mode."""
        return baselines.make(self.baseline or self.label, env, **self.options.get(f"{cell.setup}/{cell.driver}", {}))


def training_env(path: Path) -> EnvConfig:
    """The env a model trained on (see ``training_config``)."""
    return training_config(path).env


def training_config(path: Path):
    """The training config of a model: its run directory's config.yaml (next to the model or up to two levels
    above it), validated. ValueError naming the path when there is none or it does not validate: without it
    the env the model trained in is unknown."""
    from agents.training.policy import run_config_file

    config = run_config_file(path)
    if config is not None:
        try:
            return parse(read_yaml(config), str(config))
        except ConfigError as error:
            raise ValueError(f"{config}: not a valid training config ({error})") from None
    raise ValueError(f"{path}: no config.yaml next to the model or up to two levels above it, so the env it "
                     "trained in is unknown (aarb train writes one into every run directory)")


def _check_loadable(path: Path) -> None:
    """Load the model once, so that a corrupt file or a run without a model fails before any cell runs."""
    from agents.training.policy import AgentPolicy

    try:
        AgentPolicy.load(path)
    except (FileNotFoundError, ValueError) as error:
        raise ValueError(f"{path}: cannot be loaded: {error}") from None


def parse_policy(text: str) -> PolicySpec:
    """``name`` (a baseline), ``PATH`` or ``LABEL=PATH[,PATH...]`` (trained agents)."""
    if "=" not in text and text in baselines.POLICIES:
        return PolicySpec(text)
    label, _, paths = text.partition("=") if "=" in text else (None, "", text)
    runs = []
    for item in paths.split(","):
        path = Path(item.strip())
        if not path.exists():
            raise ValueError(f"policy {text!r}: {str(path)!r} is neither a baseline {list(baselines.POLICIES)} "
                             f"nor an existing run directory or model file")
        if path.is_file() and path.suffix != ".zip":
            raise ValueError(f"policy {text!r}: {str(path)!r} is not a model file (.zip) or a run directory")
        config = training_config(path)
        runs.append(AgentRun(path, config.env, config.seed, config.policy.residual))
        _check_loadable(path)
    if label is None:
        label = runs[0].path.stem if runs[0].path.is_file() else runs[0].path.name
    if not label or label in baselines.POLICIES:
        raise ValueError(f"policy {text!r}: label {label!r} is empty or a baseline's name")
    return PolicySpec(label, tuple(runs))


def parse_policies(texts) -> list[PolicySpec]:
    specs = [parse_policy(t) for t in texts]
    labels = [s.label for s in specs]
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise ValueError(f"policy labels {repeated} are given more than once")
    return specs
