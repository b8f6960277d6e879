"""``aarb sweep``: a hyperparameter search on Optuna over a search space (``agents.scale_out.search_space``), one
worker per command, any number of workers on one study (``agents.scale_out.studies``: an embedded journal file on
one machine, PostgreSQL across machines).

A trial trains the config with the trial's values for each of the space's ``seeds`` training seeds (the
config's seed, +1, ...), one after the other, each a normal run directory
``<output_dir>/sweep-<study>/trial-<NNNN>/seed-<S>/`` (a retried trial resumes its directories). Its objective
is the protocol's validation IQM (``agents.protocol.validation``: the normalised score, 0 passive, 1 the clairvoyant
floor, on the frozen validation split - never a test episode), pooled over every seed's selected
checkpoint; its 95 % stratified-bootstrap interval over the validation episodes is kept in the trial's user
attributes. Each validation during training is reported to the pruner at step ``k x budget + env steps`` of
seed k, so a median or Hyperband pruner compares like with like and stops bad trials early.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np
import yaml

from agents.config.experiment import parse
from agents.config.files import read_config
from agents.errors import ConfigError
from agents.io import HISTORY, SELECTION, write_atomic_text
from agents.protocol.aggregates import iqm, stratified_bootstrap
from agents.scale_out import studies
from agents.scale_out.search_space import SearchSpace, experiment, load_space, with_overrides

KIND = "sweep"


def study_name(config_path: Path, space_path: Path) -> str:
    return f"{config_path.stem}--{space_path.stem}"


def identity(config_data: dict, space: SearchSpace) -> dict:
    config_hash = hashlib.sha256(json.dumps(config_data, sort_keys=True, default=str).encode()).hexdigest()
    return {"kind": KIND, "config_sha256": config_hash, "space_sha256": space.sha256}


def make_sampler(space: SearchSpace, seed: int):
    import optuna

    options = {k: v for k, v in space.sampler.items() if k not in ("name", "seed")}
    if space.sampler["name"] == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed, **options)


def make_pruner(space: SearchSpace, config_data: dict):
    """The space's pruner; its warm-up defaults to one evaluation interval (the first validation is of the
    untrained policy)."""
    import optuna

    config = parse(copy.deepcopy(config_data), "<config>")
    budget = space.total_timesteps or config.total_timesteps
    every = space.eval_every_steps or config.eval.every_steps
    options = {k: v for k, v in space.pruner.items() if k != "name"}
    name = space.pruner["name"]
    if name == "none":
        return optuna.pruners.NopPruner()
    if name == "hyperband":
        return optuna.pruners.HyperbandPruner(min_resource=every, max_resource=space.seeds * budget,
                                              reduction_factor=options.get("reduction_factor", 3))
    return optuna.pruners.MedianPruner(n_startup_trials=options.get("n_startup_trials", 4),
                                       n_warmup_steps=options.get("n_warmup_steps", every))


def best_scores(run_dir: Path) -> tuple[int, np.ndarray]:
    """(step, per-episode validation scores) of the run's selected checkpoint (NaN: episodes not scored)."""
    selection = json.loads((run_dir / "best" / SELECTION).read_text())
    history = json.loads((run_dir / HISTORY).read_text())["evaluations"]
    entry = next(e for e in history if e["step"] == selection["step"])
    return int(selection["step"]), np.array([np.nan if v is None else v for v in entry["scores"]], dtype=float)


class Objective:
    """One trial: train every seed with the trial's values, pool their selected checkpoints' scores."""

    def __init__(self, config_data: dict, space: SearchSpace, sweep_dir: Path, source: str, log=print):
        self.config_data, self.space, self.sweep_dir, self.source, self.log = config_data, space, sweep_dir, source, log
        base = parse(copy.deepcopy(config_data), source)
        self.seeds = [base.seed + k for k in range(space.seeds)]
        self.budget = space.total_timesteps or base.total_timesteps
        self.reference_cache = sweep_dir / "references"

    def __call__(self, trial) -> float:
        import optuna

        from agents.training.train import train_in

        origin = studies.claim(trial)
        for p in self.space.params:
            p.suggest(trial)
        trial_dir = self.sweep_dir / f"trial-{origin:04d}"
        trial.set_user_attr("run_dir", str(trial_dir.resolve()))
        self.log(f"trial {trial.number}" + (f" (retry of {origin})" if origin != trial.number else "")
                 + ": " + ", ".join(f"{k}={v}" for k, v in self.space.overrides(trial.params).items()))
        per_seed, start = {}, time.perf_counter()
        for k, seed in enumerate(self.seeds):
            config = experiment(self.config_data, self.space, trial.params, seed, self.source)
            config.name = f"trial-{origin:04d}-seed-{seed}"
            run_dir = trial_dir / f"seed-{seed}"
            if not (run_dir / "summary.json").is_file():
                pruned = []

                def report(step: int, score: float, k=k, pruned=pruned) -> bool:
                    trial.report(float(score), k * self.budget + step)
                    if trial.should_prune():
                        pruned.append(step)
                        return False
                    return True

                train_in(config, run_dir, self.reference_cache, on_evaluation=report)
                if pruned:
                    trial.set_user_attr("pruned_at", {"seed": seed, "step": pruned[0]})
                    self.log(f"trial {trial.number}: pruned at seed {seed}, step {pruned[0]:,}")
                    raise optuna.TrialPruned(f"seed {seed}, step {pruned[0]}")
            step, scores = best_scores(run_dir)
            per_seed[seed] = {"step": step, "scores": scores}
        value, interval = pooled_score([s["scores"] for s in per_seed.values()])
        trial.set_user_attr("validation", {"iqm": value, "low": interval.low, "high": interval.high,
                                           "per_seed_iqm": {str(s): iqm(v["scores"][np.isfinite(v["scores"])])
                                                            for s, v in per_seed.items()},
                                           "steps": {str(s): v["step"] for s, v in per_seed.items()},
                                           "seconds": time.perf_counter() - start})
        self.log(f"trial {trial.number}: validation IQM {interval} over {len(self.seeds)} seeds "
                 f"({time.perf_counter() - start:.0f} s)")
        return value


def pooled_score(per_seed_scores: list[np.ndarray], reps: int = 2000, seed: int = 0):
    """(IQM, Interval): every seed's scores of every scored episode pooled; the interval resamples the seeds
    within each episode (the episodes are the tasks, ``agents.protocol.aggregates.stratified_bootstrap``)."""
    matrix = np.vstack(per_seed_scores)  # (seeds, episodes)
    scored = np.all(np.isfinite(matrix), axis=0)
    tasks = [matrix[:, e] for e in np.flatnonzero(scored)]
    interval = stratified_bootstrap(tasks, "iqm", reps=reps, seed=seed)
    return interval.point, interval


# --- the command ---------------------------------------------------------------------------------------------

def run(config_path: Path, space_path: Path, trials: int | None, storage_url: str | None = None,
        study: str | None = None, seeds: int | None = None, heartbeat_s: int = studies.HEARTBEAT_S,
        output_dir: str | None = None, log=print) -> dict:
    """One worker of the sweep: create the study (and queue its ``trials`` slots) or join it, then run
    trials until none is left. Returns the study's progress counts."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    config_data = read_config(config_path)
    parse(copy.deepcopy(config_data), str(config_path))  # the config itself validates first
    space = load_space(space_path, config_data)
    if seeds is not None:
        if not 1 <= seeds <= 100:
            raise ConfigError(f"--seeds {seeds}: allowed 1 .. 100")
        space = dataclasses.replace(space, seeds=seeds)
    name = study or study_name(config_path, space_path)
    storage = studies.open_storage(storage_url, heartbeat_s)
    ident = identity(config_data, space)
    handle, created = studies.open_study(storage, name, ident, "maximize", make_sampler(space, space.sampler["seed"]),
                                         make_pruner(space, config_data))
    if created:
        if trials is None:
            raise ConfigError(f"study {name!r} is new: give its budget with --trials N")
        handle.set_user_attr("budget", trials)
        handle.set_user_attr("config", config_data)
        handle.set_user_attr("space", space.to_dict())
        handle.set_user_attr("source", {"config": str(config_path), "space": str(space_path)})
        first = [space.config_values(config_data)] if space.enqueue_config else []
        studies.queue_slots(handle, trials, params=first + [{}] * (trials - len(first)),
                            user_attrs=[{"from_config": True}] * len(first) + [{}] * (trials - len(first)))
        log(f"study {name!r} created in {studies.storage_label(storage_url)}: {trials} trials of {space.seeds} "
            f"seed(s)" + (" (trial 0: the config's own values)" if first else ""))
    else:
        budget = handle.user_attrs.get("budget")
        if trials is not None and trials != budget:
            raise ConfigError(f"--trials {trials}: study {name!r} was created with a budget of {budget} trials; "
                              "a joining worker omits --trials (or gives the same number)")
        # a joining worker samples with its own seed: two workers' first random trials must not coincide
        handle = optuna.load_study(study_name=name, storage=storage,
                                   sampler=make_sampler(space, space.sampler["seed"] + 1 + os.getpid()),
                                   pruner=make_pruner(space, config_data))
        log(f"joined study {name!r} in {studies.storage_label(storage_url)} ({studies.progress(handle)})")
    root = Path(output_dir or parse(copy.deepcopy(config_data), str(config_path)).output_dir)
    objective = Objective(config_data, space, root / f"sweep-{name}", str(config_path), log=log)
    start = time.perf_counter()
    ran = studies.work(handle, objective, log=log)
    counts = studies.progress(handle)
    log(f"worker done: {ran} trial(s) in {time.perf_counter() - start:.0f} s; study {name!r}: {counts}")
    return counts


def load(storage_url: str | None, name: str, heartbeat_s: int = studies.HEARTBEAT_S):
    """An existing sweep study (ConfigError when there is none of that name or it is not a sweep)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = studies.open_storage(storage_url, heartbeat_s)
    try:
        study = optuna.load_study(study_name=name, storage=storage)
    except KeyError:
        names = [s.study_name for s in optuna.get_all_study_summaries(storage, include_best_trial=False)]
        raise ConfigError(f"no study {name!r} in {studies.storage_label(storage_url)}; "
                          f"studies there: {names}") from None
    if (study.user_attrs.get(studies.IDENTITY) or {}).get("kind") != KIND:
        raise ConfigError(f"study {name!r} is not an aarb-gym sweep")
    return study


def studies_table(storage_url: str | None, heartbeat_s: int = studies.HEARTBEAT_S) -> str:
    """Every study in the storage with its kind and progress (``aarb sweep --status`` without --study)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = studies.open_storage(storage_url, heartbeat_s)
    lines = [f"studies in {studies.storage_label(storage_url)} (details: --status --study NAME)", "",
             "| study | kind | trials by state |", "|---|---|---|"]
    for summary in optuna.get_all_study_summaries(storage, include_best_trial=False):
        study = optuna.load_study(study_name=summary.study_name, storage=storage)
        kind = (study.user_attrs.get(studies.IDENTITY) or {}).get("kind", "not aarb-gym")
        lines.append(f"| {summary.study_name} | {kind} | {studies.progress(study)} |")
    return "\n".join(lines)


def status_table(study) -> str:
    """The study's progress: counts by state, then one row per trial (state, value with its interval, seeds'
    best steps, parameters, duration)."""
    from optuna.trial import TrialState

    lines = [f"study {study.study_name}: budget {study.user_attrs.get('budget')} trials; {studies.progress(study)}",
             "", "| trial | state | validation IQM [95 % CI] | retry of | params | duration [s] |",
             "|---|---|---|---|---|---|"]
    for t in study.get_trials(deepcopy=False):
        state = "surplus" if "surplus" in t.user_attrs else t.state.name.lower()
        v = t.user_attrs.get("validation")
        value = f"{v['iqm']:.3f} [{v['low']:.3f}, {v['high']:.3f}]" if v else (
            f"pruned at {t.user_attrs['pruned_at']}" if "pruned_at" in t.user_attrs else "")
        origin = t.user_attrs.get(studies.ORIGIN)
        retry = "" if origin in (None, t.number) else str(origin)
        params = ", ".join(f"{k}={_short(x)}" for k, x in t.params.items())
        if t.user_attrs.get("from_config"):
            params = "(the config's values) " + params
        duration = "" if t.duration is None else f"{t.duration.total_seconds():.0f}"
        lines.append(f"| {t.number} | {state} | {value} | {retry} | {params} | {duration} |")
    complete = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))]
    if complete:
        best = max(complete, key=lambda t: t.value)
        lines += ["", f"best: trial {best.number}, validation IQM {best.value:.3f}"]
    return "\n".join(lines)


def _short(value) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def export(study, out: str | Path) -> Path:
    """The best complete trial as a config file (the sweep's config with the trial's values and budget);
    its header says where it comes from."""
    from optuna.trial import TrialState

    complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    if not complete:
        raise ConfigError(f"study {study.study_name!r} has no complete trial yet ({studies.progress(study)})")
    best = max(complete, key=lambda t: t.value)
    space_data = study.user_attrs["space"]
    config_data = with_overrides(study.user_attrs["config"], {}, "<study>")
    from agents.scale_out.search_space import decode

    for name in space_data["params"]:
        if name in best.params:
            config_data = with_overrides(config_data, {name: decode(best.params[name])}, "<study>")
    if space_data.get("total_timesteps"):
        config_data["total_timesteps"] = space_data["total_timesteps"]
    if space_data.get("eval_every_steps"):
        config_data.setdefault("eval", {})["every_steps"] = space_data["eval_every_steps"]
    parse(copy.deepcopy(config_data), "<export>")
    v = best.user_attrs.get("validation", {})
    header = (f"# The best trial ({best.number}) of the sweep {study.study_name!r}: validation IQM {best.value:.3f} "
              f"[{v.get('low', float('nan')):.3f}, {v.get('high', float('nan')):.3f}] over "
              f"{space_data['seeds']} seed(s) (0 passive, 1 the clairvoyant floor).\n"
              f"# Swept from {study.user_attrs.get('source', {}).get('config', '?')} over "
              f"{study.user_attrs.get('source', {}).get('space', '?')}: "
              + ", ".join(f"{k}={_short(x)}" for k, x in best.params.items()) + "\n")
    out = Path(out)
    write_atomic_text(out, header + yaml.safe_dump(config_data, sort_keys=False))
    return out


def main_args(args) -> int:
    import sys

    try:
        if args.status or args.export:
            name = args.export or args.study
            if name is None:
                print(studies_table(args.storage, args.heartbeat))
                return 0
            study = load(args.storage, name, args.heartbeat)
            if args.export:
                print(f"best trial written to {export(study, args.output or f'{name}-best.yaml')}")
            else:
                print(status_table(study))
            return 0
        if args.config is None or args.space is None:
            raise ConfigError("give a CONFIG and --space SPACE.yaml (or --status / --export STUDY)")
        from agents.config.shipped import resolve, resolve_space

        run(resolve(args.config), resolve_space(args.space), args.trials, args.storage, args.study, args.seeds,
            args.heartbeat, args.output_dir)
    except ConfigError as error:
        print(f"aarb sweep: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("aarb sweep: interrupted; the trial was queued again and resumes from its checkpoints in the next "
              "worker", file=sys.stderr)
        return 130
    return 0


__all__ = ["run", "load", "status_table", "export", "pooled_score", "Objective", "main_args"]
