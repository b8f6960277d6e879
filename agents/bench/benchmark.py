"""``aarb bench``: the benchmark in one command, under the evaluation protocol - train the learned agents with
several seeds, select their checkpoints and tune the classical baselines on the validation split, evaluate
everything on the test split (the thesis's scenarios and the held-out mixed episodes), write the report.

A benchmark file (``configs/benchmark.yaml`` by default) holds the evaluation ``suite`` (the test split; see
``agents.evaluation.suite``), the training ``seeds`` (a count or a list), \
the ``validation`` split (``episodes``, optional
``seed``; ``agents.protocol.splits``), the baselines to ``tune`` (``agents.evaluation.tuning``), \
the ``agents`` to train (each: a
``label``, a training ``config`` relative to the benchmark file, a ``total_timesteps`` budget, the kinematic
``setups`` to train it for and any ``set`` overrides), the number of parallel ``workers``, and a ``quick`` section
(a smaller suite, fewer seeds and per-algorithm overrides for a smoke test of a few minutes).

Everything goes to ``<output_dir>/bench-<timestamp>/``: ``splits.json`` (every split's episodes and hash),
``references/`` (the validation split's passive and clairvoyant costs per env, shared by the trainings),
``train/<label>_<driver>_<setup>_s<seed>/`` (one run directory per training, with its TensorBoard logs),
``tuning.json``, ``benchmark.yaml`` (the resolved benchmark), ``results.csv``, ``results.json``, ``protocol.json``,
``series.npz``, ``report.md`` and ``figures/``. Trainings run in ``workers`` processes (one torch thread each), or
with ``--ray ADDRESS`` every task on a Ray cluster's nodes (``agents.scale_out.ray_cluster``; the same files).
``--resume BENCH_DIR`` skips finished trainings, resumes interrupted ones from their checkpoints, keeps the tuning
and finished cells, and refuses a best model chosen on another split.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from aarb_env.episode.config import EnvConfig
from agents.algorithms import ALGORITHMS, algorithm
from agents.config.experiment import ConfigError, parse
from agents.config.files import read_config, read_yaml, set_key_path
from agents.config.reader import Reader
from agents.config.shipped import default_benchmark, resolve
from agents.controllers import baselines
from agents.evaluation.evaluate import evaluate
from agents.evaluation.policy_specs import AgentRun, PolicySpec, parse_policies
from agents.evaluation.run import write_evaluation
from agents.evaluation.suite import Suite, parse_suite
from agents.evaluation.tuning import GRID, SUFFIX, TUNING_FIDELITY, tune_all, tuned_options, tuning_env
from agents.io import HISTORY, exclusive, new_run_dir, read_sealed, read_selection, write_atomic_text, write_sealed
from agents.pool import on_cluster, running_on, spawn_map
from agents.protocol.report import protocol_text
from agents.protocol.splits import MAX_EPISODES, Split, check_disjoint, write_manifests
from agents.protocol.statistics import learning_curves
from agents.protocol.tables import markdown_table
from agents.protocol.validation import prepare_references

DEFAULT_BENCHMARK = default_benchmark()
BENCH_KEYS = ("suite", "agents", "workers", "output_dir", "quick", "seeds", "validation", "tune")
AGENT_KEYS = ("label", "config", "total_timesteps", "setups", "set")


@dataclass(frozen=True)
class AgentTraining:
    """One training of the benchmark: a resolved experiment config (as a dict) and where it runs."""

    label: str
    name: str
    config: dict
    source: str
    seed: int = 0

    @property
    def experiment(self):
        """The validated experiment config (``agents.config.experiment.ExperimentConfig``)."""
        return parse(copy.deepcopy(self.config), self.source)

    @property
    def env(self) -> EnvConfig:
        """The env it trains on (resolved from the config)."""
        return self.experiment.env

    @property
    def residual(self) -> str | None:
        """The classical base its agent is a residual on (``policy.residual``), None for a plain agent."""
        return self.experiment.policy.residual

    @property
    def trained_on(self) -> str:
        """The fidelity it trains on, or its mix of fidelities (``env.fidelity_mix``) with their shares."""
        config = self.experiment
        if not config.fidelity_mix:
            return config.env.fidelity
        return " + ".join(f"{share:.0%} {name}" for name, share in config.fidelity_mix.items())


@dataclass
class Benchmark:
    suite: Suite
    trainings: list = field(default_factory=list)
    workers: int = 2
    output_dir: str = "runs"
    source: str = "<benchmark>"
    seeds: tuple = (0, 1, 2)
    validation: Split = field(default_factory=lambda: Split("validation", 16))
    tune: tuple = ()
    """The baselines that also play tuned on the validation split (``<name>_tuned``)."""

    def manifests(self) -> dict:
        """Every split: validation, the fixed test scenarios and the held-out test episodes, with hashes."""
        return {"validation": self.validation.manifest(), **self.suite.manifests()}


def _with(data: dict, overrides: dict, source: str) -> dict:
    """A copy of a config mapping with ``{key.path: value}`` overrides applied."""
    data = copy.deepcopy(data)
    for key, value in overrides.items():
        set_key_path(data, str(key), copy.deepcopy(value), source)
    return data


def _seeds(reader, key: str, value) -> tuple:
    """Training seeds from a count N (0 .. N-1) or a list of distinct seeds."""
    if isinstance(value, int) and not isinstance(value, bool):
        if not 1 <= value <= 1000:
            reader.fail(key, f"{value!r}; allowed: a number of training seeds in [1, 1000] or a list of seeds")
        return tuple(range(value))
    if not isinstance(value, list) or not value or len(set(value)) != len(value):
        reader.fail(key, f"{value!r}; allowed: a number of training seeds >= 1 or a list of distinct seeds")
    for i, seed in enumerate(value):
        reader.check(f"{key}[{i}]", seed, int, 0, 2**31 - 1)
    return tuple(value)


def load_benchmark(path: str | Path = DEFAULT_BENCHMARK, quick: bool = False, seeds: int | None = None) -> Benchmark:
    """Validate a benchmark file (errors name the file and the key path) and resolve its trainings, one per
    agent x setup x training seed (``seeds`` overrides the file's)."""
    path = Path(path)
    top = Reader(str(path), read_yaml(path, "benchmark"))
    top.known(BENCH_KEYS)
    suite_data = top.get("suite", dict, default={})
    quick_reader = top.sub("quick")
    quick_reader.known(("suite", "set", "setups", "seeds", "tune", "validation"))
    if seeds is not None:
        training_seeds = _seeds(Reader("--seeds", {"seeds": seeds}), "seeds", seeds)
    elif quick and "seeds" in quick_reader.data:
        training_seeds = _seeds(quick_reader, "quick.seeds", quick_reader.data["seeds"])
    else:
        training_seeds = _seeds(top, "seeds", top.data.get("seeds", 3))
    validation_reader = (quick_reader.sub("validation") if quick and "validation" in quick_reader.data
                         else top.sub("validation"))
    validation_reader.known(("episodes", "seed"))
    try:
        validation = Split("validation", validation_reader.get("episodes", int, 16, 1, MAX_EPISODES),
                           validation_reader.get("seed", (int, type(None)), default=None))
    except ValueError as error:
        validation_reader.fail(validation_reader.key("seed"), str(error))
    tune_reader = quick_reader if quick and "tune" in quick_reader.data else top
    tune = tune_reader.get("tune", list, default=[])
    for i, name in enumerate(tune):
        tune_reader.check(tune_reader.key(f"tune[{i}]"), name, str, choices=sorted(GRID))
    per_algo = quick_reader.get("set", dict, default={}) if quick else {}
    for algo_name in per_algo:
        quick_reader.check(f"quick.set.{algo_name}", algo_name, str, choices=sorted(ALGORITHMS))
        quick_reader.check(f"quick.set.{algo_name}", per_algo[algo_name], dict)
    if quick:
        suite_data = {**suite_data, **quick_reader.get("suite", dict, default={})}
    suite = parse_suite(suite_data, f"{path}: suite")
    if suite.heldout:
        try:
            check_disjoint(validation, suite.test_split, training_seeds)
        except ValueError as error:
            top.fail("validation", str(error))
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
            resolved.setdefault("eval", {}).update(validation_episodes=validation.count)
            if validation.seed is not None:
                resolved["eval"]["validation_seed"] = validation.seed
            driver = parse(copy.deepcopy(resolved), f"{path}: agents[{i}] ({config_path.name}, {setup})").env.driver
            if f"{label}_{driver}_{setup}" in names:
                reader.fail(reader.key("label"), f"{label!r} is trained twice for {driver}/{setup}")
            names.add(f"{label}_{driver}_{setup}")
            for seed in training_seeds:
                name = f"{label}_{driver}_{setup}_s{seed}"
                trainings.append(AgentTraining(label, name, {**copy.deepcopy(resolved), "name": name, "seed": seed},
                                               str(config_path), seed))
    try:  # every policy is known before the first training starts
        policies = {spec.label for spec in parse_policies(suite.policies)}
    except ValueError as error:
        top.fail("suite.policies", str(error))
    clashes = sorted(policies & {t.label for t in trainings})
    if clashes:
        top.fail("agents", f"labels {clashes} are also policies of the suite; choose other labels")
    return Benchmark(suite=suite, trainings=trainings, workers=top.get("workers", int, 2, 1, 64),
                     output_dir=top.get("output_dir", str, "runs"), source=str(path), seeds=training_seeds,
                     validation=validation, tune=tuple(tune))


# --- training ---------------------------------------------------------------------------------------------

def train_task(args) -> dict:
    """Train (or skip when finished) one agent in a worker process; its log goes to train.log. An unfinished run
    resumes from its checkpoints, or with ``afresh`` starts again from step 0 (on a cluster: a training lost with
    its node gives the numbers it would have given, as a resumed one does not: its env fleet's state is not in the
    checkpoints)."""
    config_dict, run_dir, reference_cache, afresh = args
    from agents.training.train import train_in

    run_dir = Path(run_dir)
    summary_file = run_dir / "summary.json"
    if summary_file.is_file():
        return {**json.loads(summary_file.read_text()), "run_dir": str(run_dir), "skipped": True}
    train_in(parse(config_dict, str(run_dir / "config.yaml"), default_name=run_dir.name), run_dir, reference_cache,
             afresh=afresh)
    return {**json.loads(summary_file.read_text()), "run_dir": str(run_dir), "skipped": False}


def train_agents(bench: Benchmark, bench_dir: Path, log=print) -> list[dict]:
    """Every training of the benchmark, ``bench.workers`` at a time (on a cluster: as its CPUs allow, each
    unfinished one from step 0); their summaries in benchmark order."""
    afresh = on_cluster()
    tasks = [(t.config, str(bench_dir / "train" / t.name), str(bench_dir / "references"), afresh)
             for t in bench.trainings]

    def done(i, r):
        t = bench.trainings[i]
        state = ("already trained" if r["skipped"]
                 else f"{r['wall_time_s']:.0f} s, {r['env_steps_per_s']:,.0f} env-steps/s")
        log(f"trained {t.name}: {r['steps']:,} steps ({state}); best validation IQM {r['best_validation_iqm']:.3g}")

    return spawn_map(train_task, tasks, bench.workers, on_done=done, isolated=True)


# --- the benchmark ----------------------------------------------------------------------------------------

def policy_specs(bench: Benchmark, bench_dir: Path, tuned: dict | None = None) -> list[PolicySpec]:
    """The suite's baselines, the tuned baselines (``tuned``: {name: options per setup/driver}), then one
    policy per agent label (its runs for every driver mode, setup and training seed)."""
    specs = parse_policies(bench.suite.policies)
    for name, options in (tuned or {}).items():
        specs.append(PolicySpec(f"{name}{SUFFIX}", baseline=name, options=options))
    labels = list(dict.fromkeys(t.label for t in bench.trainings))
    for label in labels:
        runs = tuple(AgentRun(bench_dir / "train" / t.name, t.env, t.seed, t.residual,
                              algorithm=algorithm(t.config["algo"]["name"]).model.rpartition(":")[2])
                     for t in bench.trainings if t.label == label)
        specs.append(PolicySpec(label, runs))
    return specs


def check_selections(bench: Benchmark, bench_dir: Path) -> None:
    """ConfigError naming the run when a trained agent's best model was not chosen on the benchmark's
    validation split (a run directory from elsewhere, or a checkpoint chosen on the test scenarios)."""
    expected = bench.validation.sha256
    for t in bench.trainings:
        run_dir = bench_dir / "train" / t.name
        selection = read_selection(run_dir)
        if selection is None or selection.get("split_sha256") != expected:
            found = "no selection record" if selection is None else f"split {selection.get('split_sha256', '?')[:12]}"
            raise ConfigError(f"{run_dir}: its best model was chosen on {found}, not on the benchmark's validation "
                              f"split {expected[:12]}; delete {run_dir / 'best'} and resume to select again")


def _training_table(bench: Benchmark, summaries: list[dict]) -> str:
    header = ["agent", "config", "driver", "setup", "seed", "trained on", "steps", "wall time [s]", "env-steps/s",
              "best validation IQM"]
    rows = [[t.label, Path(t.source).name, t.env.driver, t.env.setup, str(t.seed), t.trained_on, f"{s['steps']:,}",
             f"{s['wall_time_s']:.0f}", f"{s['env_steps_per_s']:,.0f}", f"{s['best_validation_iqm']:.3g}"]
            for t, s in zip(bench.trainings, summaries)]
    lines = markdown_table(header, rows)
    notes = [f"- `{t.name}`: {s['teacher']}." for t, s in zip(bench.trainings, summaries) if s.get("teacher")]
    return "\n".join(lines + ([""] + notes if notes else []))


def resolved_benchmark(bench_dir: Path) -> tuple[Benchmark, bool]:
    """The benchmark a bench directory was started with (its benchmark.yaml), and whether it is quick."""
    resolved_file = bench_dir / "benchmark.yaml"
    if not resolved_file.is_file():
        raise ConfigError(f"{bench_dir}: not a benchmark directory (missing benchmark.yaml)")
    try:
        data = yaml.safe_load(resolved_file.read_text())
        trainings = [AgentTraining(t["label"], t["name"], t["config"], t.get("source", ""), int(t["seed"]))
                     for t in data["trainings"]]
        validation = data["validation"]
        bench = Benchmark(suite=parse_suite(data["suite"], str(resolved_file)), trainings=trainings,
                          workers=int(data["workers"]), source=data["source"], seeds=tuple(data["seeds"]),
                          validation=Split("validation", int(validation["episodes"]), validation.get("seed")),
                          tune=tuple(data.get("tune", ())))
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as error:
        raise ConfigError(f"{resolved_file}: unreadable ({error})") from None
    return bench, bool(data.get("quick", False))


def _references_envs(bench: Benchmark) -> list:
    """Every env the validation split is driven on: each training's, and the tuning envs."""
    envs = [t.env for t in bench.trainings]
    return envs + [tuning_env(e) for e in _tuning_envs(bench).values()] if bench.tune else envs


def _tuning_envs(bench: Benchmark) -> dict:
    """{group: env} of the suite's groups of cells (``Cell.group``: setup, driver and vehicle), as the classical
    baselines drive them (mixed)."""
    cells = {c.group: c for c in bench.suite.cells()}
    return {group: dataclasses.replace(bench.suite.cell_env(cell), scenario="mixed") for group, cell in cells.items()}


def tune_baselines(bench: Benchmark, bench_dir: Path, log=print) -> dict:
    """The tuned baselines' options (``agents.evaluation.tuning``), from ``tuning.json`` when a resumed benchmark \
has it."""
    path = bench_dir / "tuning.json"
    if not bench.tune:
        return {}
    sealed = read_sealed(path)  # a truncated or edited tuning.json is tuned again
    saved = json.loads(sealed) if sealed is not None else {}
    if saved.get("validation_sha256") == bench.validation.sha256:
        return tuned_options(saved["tunings"])
    start = time.perf_counter()
    tunings = tune_all(list(bench.tune), _tuning_envs(bench), bench.validation, bench_dir / "references", bench.workers)
    write_sealed(path, json.dumps({"validation_sha256": bench.validation.sha256, "fidelity": TUNING_FIDELITY,
                                   "tunings": tunings}, indent=1).encode())
    log(f"tuned {', '.join(bench.tune)} on the validation split ({TUNING_FIDELITY}) "
        f"in {time.perf_counter() - start:.0f} s")
    return tuned_options(tunings)


def _tuning_table(bench_dir: Path) -> str:
    path = bench_dir / "tuning.json"
    if not path.is_file():
        return "(no tuned baselines)"
    tunings = json.loads(path.read_text())["tunings"]
    rows = []
    for name, by_key in tunings.items():
        for key, r in by_key.items():
            values = ", ".join(f"{v:g}: {'fails' if s is None else format(s, '.3g')}"
                               for v, s in zip(r["values"], r["iqm"], strict=True))
            rows.append([name, key, r["option"], values, f"{r['best']:g}"])
    return "\n".join(markdown_table(["baseline", "setup / driver", "knob", "validation IQM per value", "chosen"], rows))


def _splits_table(manifests: dict) -> str:
    rows = [[name, str(len(m["episodes"])), f"`{m['sha256'][:16]}`"] for name, m in manifests.items()]
    return "\n".join(markdown_table(["split", "episodes", "sha256"], rows))


def _histories(bench: Benchmark, bench_dir: Path) -> dict:
    """{"<driver>/<setup> (<fidelity>)": {label: [validation history per training seed]}} of the trainings."""
    out: dict = {}
    for t in bench.trainings:
        path = bench_dir / "train" / t.name / HISTORY
        if path.is_file():
            env = t.env
            panel = out.setdefault(f"{env.driver}/{env.setup}", {})
            panel.setdefault(f"{t.label} ({env.fidelity})", []).append(json.loads(path.read_text())["evaluations"])
    return out


def write_learning_curves(histories: dict, bench_dir: Path) -> None:
    """The validation learning curves over all seeds as TensorBoard runs ``train/all_seeds/<panel>/<label>``
    (``validation/iqm`` with ``validation/iqm_low`` and ``_high``, the 95 % interval), next to the runs."""
    from torch.utils.tensorboard import SummaryWriter

    shutil.rmtree(bench_dir / "train" / "all_seeds", ignore_errors=True)  # a resumed benchmark writes them anew
    for panel, by_label in histories.items():
        for label, curve in learning_curves(by_label).items():
            name = f"{panel}/{label}".replace(" ", "_").replace("(", "").replace(")", "")
            writer = SummaryWriter(str(bench_dir / "train" / "all_seeds" / name))
            for step, iqm, low, high in zip(curve["steps"], curve["iqm"], curve["low"], curve["high"]):
                for tag, value in (("validation/iqm", iqm), ("validation/iqm_low", low), ("validation/iqm_high", high)):
                    writer.add_scalar(tag, float(value), int(step))
            writer.close()


def resolved_dict(bench: Benchmark, quick: bool) -> dict:
    """The benchmark as resolved (written to ``benchmark.yaml``; what identifies a distributed benchmark)."""
    return {"source": bench.source, "quick": quick, "suite": bench.suite.to_dict(), "workers": bench.workers,
            "seeds": list(bench.seeds), "tune": list(bench.tune),
            "validation": {"episodes": bench.validation.count, "seed": bench.validation.seed},
            "trainings": [{"label": t.label, "name": t.name, "seed": t.seed, "source": t.source, "config": t.config}
                          for t in bench.trainings]}


def run_benchmark(path: str | Path = DEFAULT_BENCHMARK, quick: bool = False, output_dir: str | None = None,
                  resume: str | Path | None = None, seeds: int | None = None, log=print, cluster=None) -> Path:
    """Train, tune, evaluate and report; returns the report's path. ``cluster``: where every task runs (a
    connected ``agents.scale_out.ray_cluster.RayCluster``: its nodes are checked before any work, then
    ``agents.pool.running_on`` it), None: this machine's processes."""
    start = time.perf_counter()
    if resume is not None:
        bench_dir = Path(resume)
        bench, quick = resolved_benchmark(bench_dir)
    else:
        bench = load_benchmark(path, quick=quick, seeds=seeds)
        root = Path(output_dir or bench.output_dir)
        bench_dir = new_run_dir(root, "bench", tag="quick" if quick else "")
        write_atomic_text(bench_dir / "benchmark.yaml", yaml.safe_dump(resolved_dict(bench, quick), sort_keys=False))
    with exclusive(bench_dir, f"aarb bench {bench.source}"):
        if cluster is None:
            return _run(bench, bench_dir, quick, start, log, f"{bench.workers} workers")
        cluster.check_nodes(bench_dir)
        with running_on(cluster):
            return _run(bench, bench_dir, quick, start, log, f"a Ray cluster of {cluster.describe()}")


def _run(bench: Benchmark, bench_dir: Path, quick: bool, start: float, log, how: str) -> Path:
    manifests = bench.manifests()
    write_manifests(bench_dir, manifests)
    log(f"benchmark {bench_dir} on {how}: {len(bench.trainings)} trainings ({len(bench.seeds)} seeds each), "
        f"{len(bench.suite.cells())} cells; splits: "
        + ", ".join(f"{n} {m['sha256'][:12]}" for n, m in manifests.items()))
    train_start = time.perf_counter()
    prepare_references(_references_envs(bench), bench.validation, bench_dir / "references", bench.workers, log=log)
    summaries = train_agents(bench, bench_dir, log=log)
    check_selections(bench, bench_dir)
    train_s = time.perf_counter() - train_start
    eval_start = time.perf_counter()
    tuned = tune_baselines(bench, bench_dir, log=log)
    specs = policy_specs(bench, bench_dir, tuned)
    rows, series = evaluate(bench.suite, specs, workers=bench.workers, log=log, cache_dir=bench_dir / "cells")
    eval_s = time.perf_counter() - eval_start
    return write_benchmark_report(bench, bench_dir, quick, summaries, specs, rows, series,
                                  {"training": train_s, "evaluation": eval_s, "total": time.perf_counter() - start},
                                  log=log, how=how)


def write_benchmark_report(bench: Benchmark, bench_dir: Path, quick: bool, summaries: list[dict], specs: list,
                           rows: list[dict], series: dict, wall_s: dict, log=print, how: str = "") -> Path:
    """Score the rows and write results.csv/json, the learning curves and report.md; returns the report's path.
    ``wall_s``: {training, evaluation, total} seconds; ``how``: how it ran (e.g. on several workers)."""
    manifests = bench.manifests()
    train_s, eval_s, total_s = wall_s["training"], wall_s["evaluation"], wall_s["total"]
    meta = {"wall_time_s": dict(wall_s),
            "splits": {n: m["sha256"] for n, m in manifests.items()}, "training_seeds": list(bench.seeds),
            "trainings": [{"label": t.label, "name": t.name, "seed": t.seed, **s}
                          for t, s in zip(bench.trainings, summaries)]}
    preamble = "\n".join([
        f"`aarb bench{' --quick' if quick else ''}` ({bench.source}); wall time {total_s:.0f} s "
        f"(training {train_s:.0f} s, tuning and evaluation {eval_s:.0f} s, {how or f'{bench.workers} workers'}); "
        f"{len(bench.seeds)} training seeds per agent ({', '.join(map(str, bench.seeds))}), every one reported.", "",
        "## Splits", "",
        "Training draws `mixed` episodes from the cars' own generators; checkpoints are selected and the tuned "
        "baselines tuned on the validation split; the test is the thesis's fixed scenarios and the held-out `mixed` "
        "episodes, which no training or selection saw (`splits.json` lists every episode).", "",
        _splits_table(manifests), "",
        "## Trained agents", "",
        "Best validation IQM: the normalised score (0 passive, 1 clairvoyant) of the checkpoint evaluated here, on "
        "the validation split of its training fidelity.", "",
        _training_table(bench, summaries) if bench.trainings else "(none)", "",
        f"TensorBoard: `tensorboard --logdir {bench_dir / 'train'}` (`all_seeds/`: the validation IQM over every "
        "seed with its 95 % interval).", "",
        "## Tuned baselines", "",
        f"Each knob's grid on the validation split ({TUNING_FIDELITY} fidelity; IQM of the normalised score); "
        "the chosen value drives every test cell of that setup and driver mode.", "",
        _tuning_table(bench_dir),
    ])
    histories = _histories(bench, bench_dir)
    write_learning_curves(histories, bench_dir)
    report, rows = write_evaluation(bench_dir, bench.suite, specs, rows, series, meta, title="aarb-gym benchmark",
                                    preamble=preamble, histories=histories)
    log("")
    log(protocol_text(rows))
    log(f"\nreport: {report} ({total_s:.0f} s)")
    return report


def main_args(args, cluster=None) -> int:
    """``aarb bench``; ``cluster``: the connected cluster of ``--ray`` (``run_benchmark``), None: this machine."""
    try:
        benchmark = resolve(args.benchmark, "benchmark") if args.benchmark else DEFAULT_BENCHMARK
        if args.seeds is not None and args.resume:
            raise ConfigError("--seeds and --resume: a resumed benchmark keeps its seeds")
        run_benchmark(benchmark, quick=args.quick, output_dir=args.output_dir, resume=args.resume, seeds=args.seeds,
                      cluster=cluster)
    except ConfigError as error:
        print(f"aarb bench: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("aarb bench: interrupted; the trainings saved checkpoints - continue with --resume BENCH_DIR",
              file=sys.stderr)
        return 130
    return 0
