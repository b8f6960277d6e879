"""``aarb bench``: the benchmark in one command - train the learned agents, evaluate them against the
classical baselines on the thesis's scenarios, write the report.

A benchmark file (``configs/benchmark.yaml`` by default) holds the evaluation ``suite`` (see
``agents.suite``), the ``agents`` to train (each: a ``label``, a training ``config`` relative to the
benchmark file, a ``total_timesteps`` budget, the kinematic ``setups`` to train it for and any ``set``
overrides), the number of parallel ``workers``, and a ``quick`` section (a smaller suite and per-algorithm
overrides for a smoke test of about a minute).

Everything goes to ``<output_dir>/bench-<timestamp>/``: ``train/<label>_<driver>_<setup>/`` (one run
directory per trained agent, with its TensorBoard logs), ``benchmark.yaml`` (the resolved benchmark),
``results.csv``, ``results.json``, ``series.npz``, ``report.md`` and ``figures/``. Trainings run in
``workers`` processes (one torch thread each). ``--resume BENCH_DIR`` skips finished trainings, resumes
interrupted ones from their checkpoints and evaluates again.
"""

from __future__ import annotations

import copy
import json
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from aarb_env.config import EnvConfig
from agents import check_baselines_package

check_baselines_package()  # before the import below: a foreign package of that name fails clearly
import baselines  # noqa: E402
from agents.config import ALGO_PARAMS, ConfigError, parse  # noqa: E402
from agents.config import _Reader as Reader  # noqa: E402
from agents.config_files import read_config, read_yaml, set_key_path  # noqa: E402
from agents.evaluate import evaluate  # noqa: E402
from agents.io import new_run_dir, write_atomic_text  # noqa: E402
from agents.policy_spec import AgentRun, PolicySpec, parse_policies  # noqa: E402
from agents.report import discrimination_line, summarize, summary_markdown, write_report  # noqa: E402
from agents.results import write_results  # noqa: E402
from agents.shipped import default_benchmark, resolve  # noqa: E402
from agents.suite import Suite, parse_suite  # noqa: E402

DEFAULT_BENCHMARK = default_benchmark()
BENCH_KEYS = ("suite", "agents", "workers", "output_dir", "quick")
AGENT_KEYS = ("label", "config", "total_timesteps", "setups", "set")


@dataclass(frozen=True)
class AgentTraining:
    """One training of the benchmark: a resolved experiment config (as a dict) and where it runs."""

    label: str
    name: str
    config: dict
    source: str

    @property
    def env(self) -> EnvConfig:
        """The env it trains on (resolved from the config)."""
        return parse(copy.deepcopy(self.config), self.source).env


@dataclass
class Benchmark:
    suite: Suite
    trainings: list = field(default_factory=list)
    workers: int = 2
    output_dir: str = "runs"
    source: str = "<benchmark>"


def _with(data: dict, overrides: dict, source: str) -> dict:
    """A copy of a config mapping with ``{key.path: value}`` overrides applied."""
    data = copy.deepcopy(data)
    for key, value in overrides.items():
        set_key_path(data, str(key), copy.deepcopy(value), source)
    return data


def load_benchmark(path: "str | Path" = DEFAULT_BENCHMARK, quick: bool = False) -> Benchmark:
    """Validate a benchmark file (errors name the file and the key path) and resolve its trainings."""
    path = Path(path)
    top = Reader(str(path), read_yaml(path, "benchmark"))
    top.known(BENCH_KEYS)
    suite_data = top.get("suite", dict, default={})
    quick_reader = top.sub("quick")
    quick_reader.known(("suite", "set", "setups"))
    per_algo = quick_reader.get("set", dict, default={}) if quick else {}
    for algo_name in per_algo:
        quick_reader.check(f"quick.set.{algo_name}", algo_name, str, choices=sorted(ALGO_PARAMS))
        quick_reader.check(f"quick.set.{algo_name}", per_algo[algo_name], dict)
    if quick:
        suite_data = {**suite_data, **quick_reader.get("suite", dict, default={})}
    suite = parse_suite(suite_data, f"{path}: suite")
    quick_setups = quick_reader.get("setups", list, default=None) if quick else None
    trainings, names = [], set()
    agents = top.get("agents", list, default=[])
    for i, entry in enumerate(agents):
        reader = Reader(str(path), entry, f"agents[{i}]")
        reader.known(AGENT_KEYS)
        label = reader.get("label", str, required=True)
        if label in baselines.POLICIES:
            reader.fail(reader.key("label"), f"{label!r} is a baseline's name; choose another label")
        config_path = path.parent / reader.get("config", str, required=True)
        try:
            config_data = read_config(config_path, "training config")
        except ConfigError as error:
            reader.fail(reader.key("config"), str(error))
        setups = reader.get("setups", list, default=["setup1"])
        setups = [s for s in setups if quick_setups is None or s in quick_setups]
        budget = reader.get("total_timesteps", int, default=None, low=1, high=10**10)
        overrides = reader.get("set", dict, default={})
        algo_name = (config_data.get("algo") or {}).get("name")
        for setup in setups:
            resolved = _with(config_data, overrides, f"{path}: agents[{i}].set")
            resolved.setdefault("env", {}).setdefault("kwargs", {})["setup"] = setup
            if budget is not None:
                resolved["total_timesteps"] = budget
            resolved = _with(resolved, per_algo.get(algo_name, {}), f"{path}: quick.set.{algo_name}")
            driver = parse(copy.deepcopy(resolved), f"{path}: agents[{i}] ({config_path.name}, {setup})").env.driver
            name = f"{label}_{driver}_{setup}"
            if name in names:
                reader.fail(reader.key("label"), f"{label!r} is trained twice for {driver}/{setup}")
            names.add(name)
            resolved["name"] = name
            trainings.append(AgentTraining(label, name, resolved, str(config_path)))
    return Benchmark(suite=suite, trainings=trainings, workers=top.get("workers", int, 2, 1, 64),
                     output_dir=top.get("output_dir", str, "runs"), source=str(path))


# --- training ---------------------------------------------------------------------------------------------

def _train_task(args) -> dict:
    """Train (or resume, or skip when finished) one agent in a worker process; its log goes to train.log."""
    config_dict, run_dir = args
    from agents.train import train

    run_dir = Path(run_dir)
    summary_file = run_dir / "summary.json"
    if summary_file.is_file():
        return {**json.loads(summary_file.read_text()), "run_dir": str(run_dir), "skipped": True}
    config = parse(config_dict, str(run_dir / "config.yaml"), default_name=run_dir.name)
    resume = (run_dir / "checkpoints" / "latest.json").is_file()
    run_dir.mkdir(parents=True, exist_ok=True)
    with open(run_dir / "train.log", "a") as log_file:
        def log(line: str) -> None:
            log_file.write(line + "\n")
            log_file.flush()

        train(config, run_dir=run_dir, resume=resume, progress_bar=False, log=log)
    return {**json.loads(summary_file.read_text()), "run_dir": str(run_dir), "skipped": False}


def train_agents(bench: Benchmark, bench_dir: Path, log=print) -> list[dict]:
    """Every training of the benchmark, ``bench.workers`` at a time; their summaries in benchmark order."""
    tasks = [(t.config, str(bench_dir / "train" / t.name)) for t in bench.trainings]
    results: list = [None] * len(tasks)
    if not tasks:
        return []
    workers = max(1, min(bench.workers, len(tasks)))
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = {pool.submit(_train_task, task): i for i, task in enumerate(tasks)}
        for future in as_completed(futures):
            i = futures[future]
            results[i] = future.result()
            r, t = results[i], bench.trainings[i]
            state = "already trained" if r["skipped"] else f"{r['wall_time_s']:.0f} s, {r['env_steps_per_s']:,.0f} env-steps/s"
            log(f"trained {t.name}: {r['steps']:,} steps ({state}); best training score {r['best_score']:.3g}")
    return results


# --- the benchmark ----------------------------------------------------------------------------------------

def policy_specs(bench: Benchmark, bench_dir: Path) -> list[PolicySpec]:
    """The suite's baselines, then one policy per agent label (its runs for every driver mode and setup)."""
    specs = parse_policies(bench.suite.policies)
    labels = list(dict.fromkeys(t.label for t in bench.trainings))
    for label in labels:
        runs = tuple(AgentRun(bench_dir / "train" / t.name, t.env)
                     for t in bench.trainings if t.label == label)
        specs.append(PolicySpec(label, runs))
    return specs


def _training_table(bench: Benchmark, summaries: list[dict]) -> str:
    lines = ["| agent | config | driver | setup | trained on | steps | wall time [s] | env-steps/s | best training score |",
             "|---|---|---|---|---|---|---|---|---|"]
    for t, s in zip(bench.trainings, summaries):
        env = t.env
        lines.append(f"| {t.label} | {Path(t.source).name} | {env.driver} | {env.setup} | {env.fidelity} | "
                     f"{s['steps']:,} | {s['wall_time_s']:.0f} | {s['env_steps_per_s']:,.0f} | {s['best_score']:.3g} |")
    return "\n".join(lines)


def resolved_benchmark(bench_dir: Path) -> tuple[Benchmark, bool]:
    """The benchmark a bench directory was started with (its benchmark.yaml), and whether it is quick."""
    resolved_file = bench_dir / "benchmark.yaml"
    if not resolved_file.is_file():
        raise ConfigError(f"{bench_dir}: not a benchmark directory (missing benchmark.yaml)")
    try:
        data = yaml.safe_load(resolved_file.read_text())
        trainings = [AgentTraining(t["label"], t["name"], t["config"], t.get("source", "")) for t in data["trainings"]]
        bench = Benchmark(suite=parse_suite(data["suite"], str(resolved_file)), trainings=trainings,
                          workers=int(data["workers"]), source=data["source"])
    except (yaml.YAMLError, KeyError, TypeError) as error:
        raise ConfigError(f"{resolved_file}: unreadable ({error})") from None
    return bench, bool(data.get("quick", False))


def run_benchmark(path: "str | Path" = DEFAULT_BENCHMARK, quick: bool = False, output_dir: str | None = None,
                  resume: "str | Path | None" = None, log=print) -> Path:
    """Train, evaluate and report; returns the report's path."""
    start = time.perf_counter()
    if resume is not None:
        bench_dir = Path(resume)
        bench, quick = resolved_benchmark(bench_dir)
    else:
        bench = load_benchmark(path, quick=quick)
        root = Path(output_dir or bench.output_dir)
        bench_dir = new_run_dir(root, "bench", tag="quick" if quick else "")
        resolved = {"source": bench.source, "quick": quick, "suite": bench.suite.to_dict(), "workers": bench.workers,
                    "trainings": [{"label": t.label, "name": t.name, "source": t.source, "config": t.config}
                                  for t in bench.trainings]}
        write_atomic_text(bench_dir / "benchmark.yaml", yaml.safe_dump(resolved, sort_keys=False))
    log(f"benchmark {bench_dir}: {len(bench.trainings)} trainings, {len(bench.suite.cells())} cells x "
        f"{len(bench.suite.policies) + len({t.label for t in bench.trainings})} policies x {len(bench.suite.seeds)} seeds")
    train_start = time.perf_counter()
    summaries = train_agents(bench, bench_dir, log=log)
    train_s = time.perf_counter() - train_start
    eval_start = time.perf_counter()
    specs = policy_specs(bench, bench_dir)
    rows, series = evaluate(bench.suite, specs, workers=bench.workers, log=log, cache_dir=bench_dir / "cells")
    eval_s = time.perf_counter() - eval_start
    total_s = time.perf_counter() - start
    meta = {"wall_time_s": {"training": train_s, "evaluation": eval_s, "total": total_s},
            "trainings": [{"label": t.label, "name": t.name, **s} for t, s in zip(bench.trainings, summaries)]}
    write_results(bench_dir, bench.suite, specs, rows, series, meta=meta)
    summary = summarize(rows)
    preamble = "\n".join([
        f"`aarb bench{' --quick' if quick else ''}` ({bench.source}); wall time {total_s:.0f} s "
        f"(training {train_s:.0f} s, evaluation {eval_s:.0f} s, {bench.workers} workers).", "",
        "## Trained agents", "",
        "Best training score: the run's best evaluation (penalised cost / clairvoyant on its training fidelity and "
        "evaluation scenarios), the checkpoint evaluated here.", "",
        _training_table(bench, summaries) if bench.trainings else "(none)", "",
        f"TensorBoard: `tensorboard --logdir {bench_dir / 'train'}`.",
    ])
    report = write_report(bench_dir, summary, series, bench.suite, title="aarb-gym benchmark", preamble=preamble)
    log("")
    log(summary_markdown(summary))
    log("\n" + discrimination_line(summary))
    log(f"\nreport: {report} ({total_s:.0f} s)")
    return report


def main_args(args) -> int:
    try:
        benchmark = resolve(args.benchmark, "benchmark") if args.benchmark else DEFAULT_BENCHMARK
        run_benchmark(benchmark, quick=args.quick, output_dir=args.output_dir,
                      resume=args.resume)
    except ConfigError as error:
        print(f"aarb bench: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("aarb bench: interrupted; the trainings saved checkpoints - continue with --resume BENCH_DIR",
              file=sys.stderr)
        return 130
    return 0
