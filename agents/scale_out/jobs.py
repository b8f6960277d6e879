"""``aarb bench --storage URL --worker`` / ``--report``: one benchmark's work as idempotent jobs in an Optuna
study (``agents.scale_out.studies``), taken by workers on one machine or many; the report written once every job is
done, equal to a single-machine ``aarb bench`` of the same seeds.

The study is named after the resolved benchmark's hash (``bench-<hash>``), so every worker given the same
benchmark file, ``--quick`` and ``--seeds`` joins the same one. Its jobs, one queued slot each:

- ``train:<name>`` - one training (agent x setup x seed), in this worker's ``<output_dir>/bench-<study>/``; its
  result is the run's selected model with its selection record, summary and validation history (a few hundred
  kB, base64 in the trial's user attributes), so that no file system need be shared;
- ``tune`` - the tuned baselines on the validation split (``agents.evaluation.tuning``);
- ``cell:<label>`` - one evaluation cell, queued once every training and the tuning are done; it fetches the
  models from the storage; its result is the cell's rows and first-seed time series.

A job's result depends only on its key (seeded trainings, deterministic cells), so a job done twice - two
workers racing, or a worker presumed dead - gives identical results, and the report takes the first. Dead
workers' jobs are retried (heartbeats on PostgreSQL, the process check on the journal).
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import pickle
import tarfile
import time
import zlib
from pathlib import Path

import yaml

from agents.bench.benchmark import (
    Benchmark,
    check_selections,
    load_benchmark,
    policy_specs,
    resolved_dict,
    train_task,
    tune_baselines,
    write_benchmark_report,
)
from agents.errors import ConfigError
from agents.evaluation.evaluate import evaluate_cell_task
from agents.evaluation.tuning import tuned_options
from agents.io import write_atomic_text
from agents.protocol.splits import write_manifests
from agents.scale_out import studies

KIND = "bench"
RESULT = "result"
RUN_FILES = ("config.yaml", "summary.json", "validation.json", "best/model.zip", "best/vecnormalize.pkl",
             "best/selection.json")


def study_name(bench: Benchmark, quick: bool) -> str:
    digest = hashlib.sha256(json.dumps(resolved_dict(bench, quick), sort_keys=True).encode()).hexdigest()
    return f"bench-{digest[:12]}"


def _pack(value) -> str:
    return base64.b64encode(zlib.compress(pickle.dumps(value), 6)).decode()


def _unpack(text: str):
    return pickle.loads(zlib.decompress(base64.b64decode(text)))


def _run_archive(run_dir: Path) -> str:
    """The files of a finished training that evaluation and the report read, as one packed archive."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w") as archive:
        for name in RUN_FILES:
            if (run_dir / name).is_file():
                archive.add(run_dir / name, arcname=name)
    return _pack(buffer.getvalue())


def _extract(text: str, run_dir: Path) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(_unpack(text)), mode="r") as archive:
        archive.extractall(run_dir, filter="data")


class Jobs:
    """The benchmark's jobs in its study, run from this worker's bench directory."""

    def __init__(self, bench: Benchmark, quick: bool, storage_url: str | None, output_dir: str | None = None,
                 study: str | None = None, heartbeat_s: int = studies.HEARTBEAT_S, log=print):
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self.bench, self.quick, self.log = bench, quick, log
        self.name = study or study_name(bench, quick)
        self.storage_url = storage_url
        self.storage = studies.open_storage(storage_url, heartbeat_s)
        resolved = resolved_dict(bench, quick)
        identity = {"kind": KIND, "benchmark_sha256": hashlib.sha256(
            json.dumps(resolved, sort_keys=True).encode()).hexdigest()}
        self.study, created = studies.open_study(self.storage, self.name, identity)
        self.dir = Path(output_dir or bench.output_dir) / self.name
        self.dir.mkdir(parents=True, exist_ok=True)
        write_atomic_text(self.dir / "benchmark.yaml", yaml.safe_dump(resolved, sort_keys=False))
        write_manifests(self.dir, bench.manifests())
        if created:
            keys = self.first_jobs()
            studies.queue_slots(self.study, len(keys), user_attrs=[{"job": k} for k in keys])
            log(f"benchmark study {self.name!r} created in {studies.storage_label(storage_url)}: {len(keys)} jobs "
                f"(then {len(bench.suite.cells())} cells)")
        else:
            log(f"joined benchmark study {self.name!r} in {studies.storage_label(storage_url)} "
                f"({studies.progress(self.study)})")

    # --- the jobs ----------------------------------------------------------------------------------------

    def first_jobs(self) -> list[str]:
        return [f"train:{t.name}" for t in self.bench.trainings] + (["tune"] if self.bench.tune else [])

    def cell_jobs(self) -> list[str]:
        return [f"cell:{c.label}" for c in self.bench.suite.cells()]

    def results(self) -> dict:
        """{job key: result} of the complete trials (the first trial of each job: they are identical)."""
        from optuna.trial import TrialState

        done = {}
        for trial in self.study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
            key = trial.user_attrs.get("job")
            if key is not None and key not in done and RESULT in trial.user_attrs:
                done[key] = trial.user_attrs[RESULT]
        return done

    def _done_keys(self) -> set:
        from optuna.trial import TrialState

        return {t.user_attrs.get("job") for t in self.study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))}

    def run_job(self, key: str):
        """The job's result (JSON-ready)."""
        if key.startswith("train:"):
            training = next(t for t in self.bench.trainings if f"train:{t.name}" == key)
            run_dir = self.dir / "train" / training.name
            summary = train_task((training.config, str(run_dir), str(self.dir / "references")))
            summary = {k: v for k, v in summary.items() if k not in ("run_dir", "skipped")}
            return {"summary": summary, "files": _run_archive(run_dir)}
        if key == "tune":
            tune_baselines(self.bench, self.dir, log=self.log)
            return {"tuning": json.loads((self.dir / "tuning.json").read_text())}
        cell = next(c for c in self.bench.suite.cells() if f"cell:{c.label}" == key)
        specs = self.specs()
        rows, series, seconds = evaluate_cell_task((self.bench.suite, cell, specs, None))
        return {"rows": _pack(rows), "series": _pack(series), "seconds": seconds}

    def fetch_models(self) -> None:
        """Every training's files and the tuning into this worker's bench directory (from the storage)."""
        results = self.results()
        for t in self.bench.trainings:
            run_dir = self.dir / "train" / t.name
            if not (run_dir / "summary.json").is_file():
                _extract(results[f"train:{t.name}"]["files"], run_dir)
        if self.bench.tune and not (self.dir / "tuning.json").is_file():
            write_atomic_text(self.dir / "tuning.json", json.dumps(results["tune"]["tuning"], indent=1))

    def specs(self) -> list:
        self.fetch_models()
        check_selections(self.bench, self.dir)
        tuned = {}
        if self.bench.tune:
            tuned = tuned_options(json.loads((self.dir / "tuning.json").read_text())["tunings"])
        return policy_specs(self.bench, self.dir, tuned)

    def objective(self, trial) -> float:
        studies.claim(trial)
        key = trial.user_attrs["job"]
        if key in self._done_keys():
            trial.set_user_attr("duplicate", True)
            self.log(f"{key}: already done by another worker")
            return 0.0
        start = time.perf_counter()
        result = self.run_job(key)
        trial.set_user_attr(RESULT, result)
        self.log(f"{key}: done in {time.perf_counter() - start:.0f} s")
        return 0.0

    # --- the worker and the report -----------------------------------------------------------------------

    def _queue_cells_when_ready(self) -> bool:
        """Queue the cells once every first job is done (by whichever idle worker sees it first; a second
        worker queueing them too makes duplicate jobs, recorded once). True when it queued them."""
        trials = self.study.get_trials(deepcopy=False)
        if any(str(t.user_attrs.get("job", "")).startswith("cell:") for t in trials):
            return False
        if not set(self.first_jobs()) <= self._done_keys():
            return False
        keys = self.cell_jobs()
        studies.queue_slots(self.study, len(keys), user_attrs=[{"job": k} for k in keys])
        self.log(f"every training done: {len(keys)} cells queued")
        return True

    def work(self) -> int:
        """Take jobs until the benchmark's every job is done; returns how many this worker ran."""
        ran = 0
        while True:
            ran += studies.work(self.study, self.objective, log=self.log)
            if self._queue_cells_when_ready() or studies.pending(self.study):
                continue  # the cells were queued (here, or by another worker a moment ago)
            missing = self.missing()
            if not missing:
                return ran
            raise ConfigError(f"benchmark study {self.name!r}: {len(missing)} job(s) failed beyond their retries "
                              f"and none is queued (e.g. {', '.join(missing[:3])}); see `aarb bench --storage ... "
                              "--status`")

    def missing(self) -> list[str]:
        """The jobs not done yet (cells included once queued)."""
        done = self._done_keys()
        return [k for k in self.first_jobs() + self.cell_jobs() if k not in done]

    def status(self) -> str:
        """Progress: the trials by state and the jobs not done."""
        missing = self.missing()
        lines = [f"benchmark study {self.name} in {studies.storage_label(self.storage_url)}: "
                 f"{studies.progress(self.study)}",
                 f"jobs done: {len(self.first_jobs()) + len(self.cell_jobs()) - len(missing)} of "
                 f"{len(self.first_jobs()) + len(self.cell_jobs())}"]
        if missing:
            lines.append("not done: " + ", ".join(missing[:10]) + (" ..." if len(missing) > 10 else ""))
        return "\n".join(lines)

    def report(self) -> Path:
        """Write the benchmark's report from the stored results (every job must be done)."""
        missing = self.missing()
        if missing:
            raise ConfigError(f"benchmark study {self.name!r}: {len(missing)} job(s) not done yet (e.g. "
                              f"{', '.join(missing[:3])}); run `aarb bench --storage ... --worker` until they are")
        results = self.results()
        specs = self.specs()
        rows, series = [], {}
        for cell in self.bench.suite.cells():
            result = results[f"cell:{cell.label}"]
            rows += _unpack(result["rows"])
            series[cell.label] = _unpack(result["series"])
        summaries = [results[f"train:{t.name}"]["summary"] for t in self.bench.trainings]
        trials = self.study.get_trials(deepcopy=False)
        starts = [t.datetime_start for t in trials if t.datetime_start]
        ends = [t.datetime_complete for t in trials if t.datetime_complete]
        total = (max(ends) - min(starts)).total_seconds() if starts and ends else float("nan")
        training = sum(s["wall_time_s"] for s in summaries)
        evaluation = sum(results[f"cell:{c.label}"]["seconds"] for c in self.bench.suite.cells())
        workers = len({(t.user_attrs.get(studies.WORKER) or {}).get("pid") for t in trials
                       if t.user_attrs.get(studies.WORKER)})
        return write_benchmark_report(
            self.bench, self.dir, self.quick, summaries, specs, rows, series,
            {"training": training, "evaluation": evaluation, "total": total}, log=self.log,
            how=f"{workers} worker process(es) on the {'journal' if self.storage_url is None else 'shared'} storage; "
                "training and evaluation times summed over jobs")


def main_args(args) -> int:
    """``aarb bench --storage URL (--worker | --report)``."""
    import sys

    from agents.bench.benchmark import DEFAULT_BENCHMARK
    from agents.config.shipped import resolve

    try:
        if args.resume:
            raise ConfigError("--resume goes with a single-machine benchmark; a distributed one resumes by "
                              "starting its workers again")
        benchmark = resolve(args.benchmark, "benchmark") if args.benchmark else DEFAULT_BENCHMARK
        bench = load_benchmark(benchmark, quick=args.quick, seeds=args.seeds)
        jobs = Jobs(bench, args.quick, args.storage, args.output_dir, args.study, args.heartbeat)
        if args.status:
            print(jobs.status())
        if args.worker:
            ran = jobs.work()
            print(f"worker done: {ran} job(s); every job of {jobs.name!r} is done: write the report with --report")
        if args.report:
            jobs.report()
    except ConfigError as error:
        print(f"aarb bench: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("aarb bench: interrupted; the job was queued again (a training resumes from its checkpoints)",
              file=sys.stderr)
        return 130
    return 0


__all__ = ["Jobs", "study_name", "main_args"]
