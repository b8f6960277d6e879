"""The policies of an evaluation, from text: ``[LABEL=]TARGET[?key=value&...]``, where TARGET is

- a policy name (``aarb policies`` lists them): a classical baseline of ``baselines.POLICIES`` or a name an installed
  package registers in the entry-point group ``aarb_gym.policies`` (``agents.evaluation.plugins``);
- an import path ``package.module:Factory`` (a plug-in: ``Factory(design_spec, **options)`` returns the policy);
- trained runs: a run directory or a model file, several under one label separated by commas (``ppo=runs/a,runs/b``:
  in each cell every run trained for the cell's kinematic setup and driver mode drives - one per training seed),
  read by ``agents.evaluation.model_runs``.

The ``?key=value`` options (values read as YAML: ``lqr?weighting=roll``) go to the policy's factory in every cell.
A tuned baseline (``agents.evaluation.tuning``) is a baseline with options per setup and driver mode. A plug-in is
built and driven for one step when parsed, so that one that does not import, lacks ``predict`` or returns a bad
action fails before any cell runs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

import aarb_env
from agents.controllers import baselines
from agents.evaluation import plugins
from agents.evaluation.model_runs import AgentRun, parse_runs, training_config, training_env
from agents.io import sha256_file

IMPORT_PATH = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")
"""``package.module:Factory`` (the attribute may be dotted: ``module:Class.method``)."""


@dataclass(frozen=True)
class PolicySpec:
    """A policy of the evaluation: a named policy, a plug-in (``plugin``: its import path) or a trained agent
    (one or more runs)."""

    label: str
    runs: tuple = field(default_factory=tuple)
    baseline: str | None = None
    """The registered policy it is (default: the label), for a policy that is not a trained agent."""
    options: dict = field(default_factory=dict)
    """A tuned baseline's options per group of cells (``Cell.group``: ``"<setup>/<driver>"``, with ``/<vehicle>``
    for a vehicle other than the large_suv; keyword arguments of its factory)."""
    plugin: str | None = None
    """The import path ``package.module:Factory`` of a plug-in."""
    settings: dict = field(default_factory=dict)
    """The ``?key=value`` options, for every cell (a tuned option of the same key overrides one)."""

    @property
    def is_agent(self) -> bool:
        return bool(self.runs)

    @property
    def name(self) -> str:
        """The registered name or import path the policy is built from (the label for a trained agent)."""
        return self.plugin or self.baseline or self.label

    def make(self, env, cell):
        """The policy built for ``env`` with its options (those tuned for the cell's group over the ``settings``)."""
        if self.options and cell.group not in self.options:
            raise ValueError(f"{self.label}: tuned for {sorted(self.options)}, not for the cells of {cell.group}")
        options = {**self.settings, **self.options.get(cell.group, {})}
        if self.plugin is None and self.name in baselines.POLICIES:
            return baselines.make(self.name, env, **options)
        target = self.plugin or plugins.registered()[self.name].target
        return plugins.build(target, env, options, self.label)

    def identity(self) -> dict:
        """What the policy is, for a submission: a baseline's name and options (with aarb-gym's version), a
        plug-in's import path, options and installed distribution with its version, a model's files with
        their sha256."""
        if self.is_agent:
            from agents.training.policy import model_files

            files = [{"file": f.name, "sha256": sha256_file(f)}
                     for run in self.runs for f in model_files(run.path, run.vecnormalize)]
            return {"kind": "model", "algorithms": sorted({run.algorithm or "?" for run in self.runs}), "files": files,
                    "train_seeds": [run.seed for run in self.runs]}
        options = {"settings": self.settings, **({"tuned": self.options} if self.options else {})}
        if self.plugin is None and self.name in baselines.POLICIES:
            return {"kind": "baseline", "name": self.name, "options": options, "version": aarb_env.__version__}
        entry = None if self.plugin else plugins.registered()[self.name]
        target = self.plugin or entry.target
        distribution, version = plugins.distribution_of(target) if entry is None else (entry.distribution,
                                                                                        entry.version)
        return {"kind": "plugin", "import_path": target, "entry_point": None if entry is None else entry.name,
                "options": options, "distribution": distribution, "version": version}


def _options(text: str, query: str) -> dict:
    """``key=value&key=value`` as a mapping, the values read as YAML (``1e-3``, ``true``, ``[1, 2]``)."""
    options = {}
    for item in query.split("&"):
        key, sep, value = item.partition("=")
        if not sep or not key.isidentifier():
            raise ValueError(f"policy {text!r}: option {item!r} is not key=value (a Python name, '=', a value)")
        if key in options:
            raise ValueError(f"policy {text!r}: option {key!r} is given twice")
        try:
            options[key] = yaml.safe_load(value) if value else ""
        except yaml.YAMLError:
            options[key] = value
        if isinstance(options[key], str):
            try:  # YAML 1.1 reads 1e-3 (no dot) as a string
                options[key] = float(options[key])
            except ValueError:
                pass
    return options


def parse_policy(text: str) -> PolicySpec:
    """One policy from ``[LABEL=]TARGET[?key=value&...]`` (the module's docstring)."""
    head, _, query = text.partition("?")
    options = _options(text, query) if query else {}
    label, sep, target = head.partition("=")
    if not sep:
        label, target = None, head
    target = target.strip()
    names = plugins.registered()
    if target in names:
        spec = PolicySpec(label or target, baseline=target, settings=options)
        if target in baselines.POLICIES:
            plugins.check_options(baselines.POLICIES[target], options, spec.label)
        else:
            plugins.check(names[target].target, spec.label, options)
    elif IMPORT_PATH.match(target) and not Path(target).exists():
        spec = PolicySpec(label or target.rpartition(":")[2], plugin=target, settings=options)
        plugins.check(target, spec.label, options)
    else:
        runs = parse_runs(text, target.split(","), options)
        if label is None:
            label = runs[0].path.stem if runs[0].path.is_file() else runs[0].path.name
        spec = PolicySpec(label, runs)
    if not spec.label or (spec.label in names and spec.name != spec.label):
        raise ValueError(f"policy {text!r}: label {spec.label!r} is empty or the name of another policy "
                         f"(aarb policies)")
    return spec


def parse_policies(texts) -> list[PolicySpec]:
    specs = [parse_policy(t) for t in texts]
    labels = [s.label for s in specs]
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise ValueError(f"policy labels {repeated} are given more than once")
    return specs


def with_references(specs: list[PolicySpec]) -> list[PolicySpec]:
    """``specs`` with the protocol's references - the passive car and the clairvoyant floor, against which every
    score is measured (``agents.protocol.scores``) - put first where they are missing."""
    from agents.protocol.scores import REFERENCES

    labels = {s.label for s in specs}
    return [PolicySpec(name) for name in REFERENCES if name not in labels] + list(specs)


__all__ = ["AgentRun", "PolicySpec", "parse_policies", "parse_policy", "training_config", "training_env",
           "with_references"]
