"""``aarb eval``: every policy on every cell of a suite, on the same (paired) seeds.

A policy is a classical baseline by name (``passive``, ``lqr``, ``lqi``, ``hinf``, ``preview_lqr``,
``clairvoyant``) or a trained agent: a run directory or a model file, optionally labelled
(``ppo=runs/ppo-a``) and optionally several runs under one label (``ppo=runs/a,runs/b``: in each cell the
run trained for the cell's kinematic setup and driver mode drives). A trained agent keeps the
observation it was trained with (its ``observation`` and ``preview_s``); the cell sets the rest.

Each cell's seeds drive together in one native vector env (car i reset with seed i gives the same
episode as a scalar env reset with that seed); with vehicle randomisation (one vehicle per fleet) they
run one by one. Cells run in worker processes (``workers``); the rows come back in suite order, so the
numbers do not depend on the number of workers.

Finished cells are kept in ``<out_dir>/cells/`` (``aarb eval`` and ``aarb bench``): a run interrupted
with Ctrl-C starts again where it stopped when given the same output directory.

Output (``write_results``): ``results.csv`` and ``results.json`` (one row per policy x cell x seed: every
KPI, ``cost`` = the episode's cost including any early-termination penalty, and ``running_cost`` without
it), and ``series.npz`` (the first seed's time series per policy and cell, for the figures). Each file is
written atomically.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import multiprocessing
import os
import pickle
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from threadpoolctl import threadpool_limits

import aarb_env  # noqa: F401
from agents import check_baselines_package

check_baselines_package()  # before the import below: a foreign package of that name fails clearly
import baselines  # noqa: E402
from aarb_env.config import DEFAULT_OBSERVATION
from aarb_env.env import AARBEnv
from aarb_env.metrics import KPIS, run_episode, run_episodes
from aarb_env.registration import ENV_IDS
from aarb_env.vector import AARBVectorEnv
from agents.suite import Cell, Suite

AGENT_MATCH_KEYS = ("setup", "driver")
"""Env options an agent must have been trained with to drive a cell: the kinematic setup flips the sign of
the bar's yaw authority, the driver mode changes the task and its cost."""

ROW_KEYS = ("policy", "scenario", "setup", "driver", "fidelity", "seed", "status", "error", *KPIS[:-3],
            "running_cost", "cost", "terminated", "return")
"""Columns of results.csv, in order (KPI units in aarb_env.metrics)."""


@dataclass(frozen=True)
class AgentRun:
    """One trained run: where its model is and the env options it trained with."""

    path: Path
    env_kwargs: dict

    def matches(self, cell: Cell) -> bool:
        return all(self.env_kwargs.get(k) == getattr(cell, k) for k in AGENT_MATCH_KEYS)


@dataclass(frozen=True)
class PolicySpec:
    """A policy of the evaluation: a baseline (no runs) or a trained agent (one or more runs)."""

    label: str
    runs: tuple = field(default_factory=tuple)

    @property
    def is_agent(self) -> bool:
        return bool(self.runs)


def training_env_kwargs(config: dict) -> dict:
    """The env options of a training config mapping: its env ID's defaults overridden by its kwargs."""
    env = config.get("env", {})
    return {**ENV_IDS[env.get("id", "AARB/Mixed-v0")], **(env.get("kwargs") or {})}


def _training_config(path: Path) -> dict:
    """The env options a model trained with: its run directory's config.yaml (next to the model or up to
    two levels above it), validated as a training config. Without one the env it trained in is unknown."""
    from agents.config import ConfigError, parse

    folder = path if path.is_dir() else path.parent
    for candidate in (folder, folder.parent, folder.parent.parent):
        config = candidate / "config.yaml"
        if config.is_file():
            try:
                data = yaml.safe_load(config.read_text()) or {}
                parse(data, str(config))
                return training_env_kwargs(data)
            except (yaml.YAMLError, AttributeError, KeyError, ConfigError) as error:
                raise ValueError(f"{config}: not a valid training config ({error})") from None
    raise ValueError(f"{path}: no config.yaml next to the model or up to two levels above it, so the env it "
                     "trained in is unknown (aarb train writes one into every run directory)")


def _check_loadable(path: Path) -> None:
    """Load the model once, so that a corrupt file or a run without a model fails before any cell runs."""
    from agents.policy import AgentPolicy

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
        runs.append(AgentRun(path, _training_config(path)))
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


# --- one cell ---------------------------------------------------------------------------------------------

def _error_rows(spec: PolicySpec, cell: Cell, seeds, status: str, message: str) -> list[dict]:
    return [{"policy": spec.label, **_cell_keys(cell), "seed": s, "status": status, "error": message} for s in seeds]


def _cell_keys(cell: Cell) -> dict:
    return {"scenario": cell.scenario, "setup": cell.setup, "driver": cell.driver, "fidelity": cell.fidelity}


def _drive(kwargs: dict, make_policy, seeds: list[int]):
    """KPIs per seed and the first seed's time series, batched when the env allows it."""
    if kwargs.get("randomize"):
        env = AARBEnv(**kwargs)
        policy = make_policy(env)
        results = [run_episode(env, policy, s, series=(i == 0)) for i, s in enumerate(seeds)]
        return [results[0][0]] + results[1:], results[0][1]
    venv = AARBVectorEnv(num_envs=len(seeds), **kwargs)
    kpis, series = run_episodes(venv, make_policy(venv), seeds, series=True)
    return kpis, series[0]


class NotApplicable(Exception):
    """An agent has no run trained for the cell's setup and driver mode."""


def _policy_for_cell(spec: PolicySpec, cell: Cell, kwargs: dict):
    """(env options, make_policy(env)) of one policy in one cell: a baseline is designed for the cell's env;
    an agent takes the run trained for the cell's setup and driver, and brings its own observation."""
    if not spec.is_agent:
        return kwargs, lambda env: baselines.make(spec.label, env)
    from agents.policy import AgentPolicy

    run = next((r for r in spec.runs if r.matches(cell)), None)
    if run is None:
        trained = sorted({"/".join(str(r.env_kwargs.get(k)) for k in AGENT_MATCH_KEYS) for r in spec.runs})
        raise NotApplicable(f"no run trained for {cell.setup}/{cell.driver} (trained for {trained})")
    kwargs = {**kwargs, "preview_s": run.env_kwargs.get("preview_s", 0.0),
              "observation": run.env_kwargs.get("observation", DEFAULT_OBSERVATION)}
    agent = AgentPolicy.load(run.path)

    def make_policy(env):
        expected = agent.model.observation_space.shape
        if env.observation_space.shape[-1:] != expected:
            raise ValueError(f"the model observes {expected[0]} entries, this env {env.observation_space.shape[-1]}")
        return agent

    return kwargs, make_policy


def evaluate_cell(suite: Suite, cell: Cell, specs: list[PolicySpec]) -> tuple[list[dict], dict]:
    """Rows (one per policy x seed) and the first seed's series per policy, for one cell. A policy that
    fails is reported in its rows (``status`` error, the message in ``error``); the others still run."""
    seeds = list(suite.seeds)
    rows, series = [], {}
    for spec in specs:
        try:
            kwargs, make_policy = _policy_for_cell(spec, cell, suite.env_kwargs(cell))
            kpis, series[spec.label] = _drive(kwargs, make_policy, seeds)
        except NotApplicable as reason:
            rows += _error_rows(spec, cell, seeds, "n/a", str(reason))
            continue
        except Exception as error:  # noqa: BLE001 - one policy's failure is reported in its cell, the rest runs
            rows += _error_rows(spec, cell, seeds, "error", f"{type(error).__name__}: {error}")
            continue
        for seed, k in zip(seeds, kpis):
            rows.append({"policy": spec.label, **_cell_keys(cell), "seed": seed, "status": "ok", "error": "",
                         **{key: k[key] for key in KPIS[:-3]}, "running_cost": k["cost"], "cost": -k["return"],
                         "terminated": bool(k["terminated"]), "return": k["return"]})
    return rows, series


def _cell_key(suite: Suite, cell: Cell, specs: list[PolicySpec]) -> str:
    """What a cell's numbers depend on: seeds, env options, the cell, the policies (and their model files)."""
    def models(run: AgentRun):
        files = [run.path] if run.path.is_file() else [run.path / "best" / "model.zip", run.path / "final" / "model.zip"]
        return [(str(f), f.stat().st_mtime_ns) for f in files if f.is_file()]

    policies = [(s.label, [models(r) for r in s.runs]) for s in specs]
    text = json.dumps({"seeds": list(suite.seeds), "env": suite.env, "cell": cell.label, "policies": policies},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _evaluate_cell_task(args):
    """One cell, from the cache when it holds this cell's result for the same inputs (then 0 s)."""
    suite, cell, specs, cache_dir = args
    key = _cell_key(suite, cell, specs)
    cached = None if cache_dir is None else Path(cache_dir) / f"{cell.slug}.pkl"
    if cached is not None and cached.is_file():
        try:
            entry = pickle.loads(cached.read_bytes())
            if entry["key"] == key:
                return entry["rows"], entry["series"], 0.0
        except (pickle.UnpicklingError, EOFError, KeyError, TypeError, AttributeError):
            pass  # a corrupt cache entry: evaluate again
    start = time.perf_counter()
    with threadpool_limits(limits=1):  # small matrices: BLAS threads would only contend with the other worker
        rows, series = evaluate_cell(suite, cell, specs)
    if cached is not None:
        write_atomic_bytes(cached, pickle.dumps({"key": key, "rows": rows, "series": series}))
    return rows, series, time.perf_counter() - start


# --- the suite --------------------------------------------------------------------------------------------

def evaluate(suite: Suite, specs: list[PolicySpec], workers: int = 1, progress: bool | None = None, log=print,
             cache_dir: "Path | None" = None):
    """All cells of the suite: (rows in suite order, {cell label: {policy: series}}). With ``cache_dir``,
    each finished cell is saved there (atomically), and a cell saved for the same inputs is not run again:
    an interrupted evaluation resumes where it stopped."""
    cells = suite.cells()
    tasks = [(suite, cell, specs, cache_dir) for cell in cells]
    results: list = [None] * len(cells)
    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(cells), desc="aarb eval", unit="cell", file=sys.stderr)

    def done(i, result):
        results[i] = result
        if bar is not None:
            bar.set_postfix_str(cells[i].label)
            bar.update()
        else:
            finished = sum(r is not None for r in results)
            failed = sorted({r["policy"] for r in result[0] if r["status"] == "error"})
            log(f"[{finished}/{len(cells)}] {cells[i].label}: {result[2]:.1f} s"
                + (f"; failed: {', '.join(failed)}" if failed else ""))

    workers = max(1, min(int(workers), len(cells)))
    if workers == 1:
        for i, task in enumerate(tasks):
            done(i, _evaluate_cell_task(task))
    else:
        context = multiprocessing.get_context("spawn")  # no fork of a process that may hold torch threads
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = {pool.submit(_evaluate_cell_task, task): i for i, task in enumerate(tasks)}
            for future in as_completed(futures):
                done(futures[future], future.result())
    if bar is not None:
        bar.close()
    rows = [row for r in results for row in r[0]]
    series = {cell.label: r[1] for cell, r in zip(cells, results)}
    return rows, series


def default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


# --- files ------------------------------------------------------------------------------------------------

def write_atomic_bytes(path: Path, data: bytes) -> None:
    """Write through a temporary file in the same folder and rename it over ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _csv_value(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return value


def write_results(out_dir: Path, suite: Suite, specs: list[PolicySpec], rows: list[dict], series: dict,
                  meta: dict | None = None) -> None:
    """results.csv, results.json and series.npz in ``out_dir``, each written atomically."""
    out_dir = Path(out_dir)
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=ROW_KEYS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _csv_value(row.get(k)) for k in ROW_KEYS})
    write_atomic_bytes(out_dir / "results.csv", text.getvalue().encode())
    clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()} for row in rows]
    document = {"suite": suite.to_dict(),
                "policies": [{"label": s.label, "runs": [str(r.path) for r in s.runs]} for s in specs],
                **(meta or {}), "rows": clean}
    write_atomic_bytes(out_dir / "results.json", json.dumps(document, indent=1).encode())
    arrays = {f"{cell}|{policy}|{name}": values for cell, by_policy in series.items()
              for policy, signals in by_policy.items() for name, values in signals.items()}
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    write_atomic_bytes(out_dir / "series.npz", buffer.getvalue())


def read_series(path: Path) -> dict:
    """series.npz back into {cell label: {policy: {signal: array}}}."""
    out: dict = {}
    with np.load(path) as data:
        for key in data.files:
            cell, policy, name = key.split("|")
            out.setdefault(cell, {}).setdefault(policy, {})[name] = data[key]
    return out
