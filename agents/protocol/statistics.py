"""The evaluation protocol's aggregates (Agarwal et al., "Deep Reinforcement Learning at the Edge of the Statistical
Precipice", NeurIPS 2021) over the scored rows of ``agents.protocol.scores``: interquartile means with
intervals over tasks and runs per group of tasks (every task weighing the same), paired probabilities of improvement
resampled by their independent unit, performance profiles, the task cut-off's sensitivity and learning curves, as data
(their Markdown: ``agents.protocol.tables``; their figures: ``agents.protocol.figures``), of either score ("score":
linear, "log_score": log-gap). Only the ok rows with a score on unflagged tasks count.
"""

from __future__ import annotations

import math

import numpy as np

import agents.protocol.aggregates as aggregates
from agents.protocol.aggregates import MIN_GAP_RATIO
from agents.protocol.scores import (
    episodes,
    flagged_tasks,
    group,
    is_heldout,
    policy_kinds,
    run_count,
    runs,
    score_rows,
    scored,
    task_of,
)

# ---------------------------------------------------------------------------------------------------- summary


def _interval_entry(tasks: list[np.ndarray], reps: int, seed: int, full: bool) -> dict | None:
    """The aggregates of equal-weight tasks with intervals over tasks and runs; with ``full`` every statistic and
    the IQM's interval over runs only (``iqm_runs``), else the IQM alone."""
    if not tasks:
        return None
    if full:
        entry = {**aggregates.aggregate(tasks, reps=reps, seed=seed, task_bootstrap=True),
                 "iqm_runs": aggregates.stratified_bootstrap(tasks, "iqm", reps=reps, seed=seed)}
    else:
        entry = {"iqm": aggregates.stratified_bootstrap(tasks, "iqm", reps=reps, seed=seed, task_bootstrap=True)}
    return {**entry, "tasks": len(tasks), "runs": sum(run_count(t) for t in tasks)}


def _in_group(task: tuple, name: str, group_by) -> bool:
    """Whether a task belongs to a summary group: "all", "<driver>/all" or a ``group_by`` group."""
    return name == "all" or name == f"{task[2]}/all" or group(task, group_by) == name


def summary(scored_rows: list[dict], group_by=("driver", "fidelity"), reps: int = 2000, seed: int = 0,
            min_gap_ratio: float = MIN_GAP_RATIO, score: str = "score") -> dict:
    """The aggregates of every policy's ``score`` ("score" or "log_score") over its unflagged tasks::

        {"groups": [group, ..., "<driver>/all", ..., "all"], "group_by": tuple, "reps": int, "seed": int,
         "score": str, "flagged": flagged_tasks(...),
         "policies": {policy: {"kind": "reference" | "classical" | "learned",
                               "groups": {group: {"iqm", "median", "mean", "optimality_gap": Interval over tasks
                                                  and runs, "iqm_runs": Interval over runs,
                                                  "tasks": int, "runs": int} | None},
                               "thesis": {"iqm": Interval, "tasks", "runs"} | None,
                               "heldout": {"iqm": Interval, "tasks", "runs"} | None}}}

    A group is the "/"-joined values of ``group_by`` (held-out tasks have scenario "heldout"), then each driver
    mode pooled, then everything pooled; None where the policy has no task in it. Every task weighs the same
    (``aggregates.runs_matrix``)."""
    kinds = policy_kinds(scored_rows)
    rows, _ = scored(scored_rows, min_gap_ratio, score)
    all_tasks = list(dict.fromkeys(task_of(r) for r in rows))
    drivers = sorted({t[2] for t in all_tasks})
    groups = sorted({group(t, group_by) for t in all_tasks}) + [f"{d}/all" for d in drivers] + ["all"]
    policies = {}
    for policy, kind in kinds.items():
        scores = {task: runs(eps, kind == "learned") for task, eps in episodes(rows, policy, score).items()}
        by_group = {}
        for name in groups:
            tasks = [x for t, x in scores.items() if _in_group(t, name, group_by)]
            by_group[name] = _interval_entry(tasks, reps, seed, full=True)
        policies[policy] = {
            "kind": kind, "groups": by_group,
            "thesis": _interval_entry([x for t, x in scores.items() if not is_heldout(t)], reps, seed, full=False),
            "heldout": _interval_entry([x for t, x in scores.items() if is_heldout(t)], reps, seed, full=False)}
    return {"groups": groups, "group_by": tuple(group_by), "reps": reps, "seed": seed, "score": score,
            "flagged": flagged_tasks(scored_rows, min_gap_ratio), "policies": policies}


SENSITIVITY_RATIOS = (1.2, 1.3, 1.5)
"""The task cut-offs (passive / floor) of the sensitivity line; the protocol's is ``MIN_GAP_RATIO``."""


def sensitivity(scored_rows: list[dict], ratios=SENSITIVITY_RATIOS, score: str = "score") -> dict:
    """How the verdict moves with the task cut-off: ``{ratio: {"flagged": int, "iqm": {policy: float | None}}}``,
    each policy's equal-weight IQM (point) over the tasks kept at that cut-off (the rows scored at each)."""
    out = {}
    for ratio in ratios:
        rescored = score_rows(scored_rows, ratio)
        rows, flagged = scored(rescored, ratio, score)
        kinds = policy_kinds(rescored)
        iqms = {}
        for policy, kind in kinds.items():
            tasks = [runs(eps, kind == "learned") for eps in episodes(rows, policy, score).values()]
            iqms[policy] = aggregates.aggregate_statistic(tasks, "iqm") if tasks else None
        out[ratio] = {"flagged": len(flagged), "iqm": iqms}
    return out


# ---------------------------------------------------------------------------------------------------- improvement


def _paired(agent: dict, baseline: dict) -> tuple[dict, dict]:
    """The agent's episodes {(train_seed, seed): score} and the baseline's episode at each one's evaluation seed,
    keyed alike, over the evaluation seeds both have: the pairs of ``aggregates.probability_of_improvement``."""
    base = {}
    for (_, seed), score in sorted(baseline.items(), key=lambda kv: kv[0][1]):
        base.setdefault(seed, score)
    x = {key: score for key, score in agent.items() if key[1] in base}
    return x, {key: base[key[1]] for key in x}


def improvement(scored_rows: list[dict], reps: int = 2000, seed: int = 0,
                min_gap_ratio: float = MIN_GAP_RATIO, score: str = "score") -> dict:
    """The paired comparison of every learned agent with every classical baseline over the unflagged tasks both
    have: within a task each (training seed, evaluation seed) episode of the agent is paired with the baseline's
    episode at that evaluation seed, and the agent's training seeds are the independent units the interval
    resamples (with the tasks). ``{(learned, classical): {part: entry | None}}`` with part "all", each driver
    mode (sorted) and each "<driver>/<fidelity>" where a driver mode has more than one fidelity, entry =
    {"probability": Interval of P(learned > classical) (ties 0.5), "difference": Interval of the mean paired score
    difference learned - classical, "tasks": int, "pairs": int}; None where the two have no common task."""
    kinds = policy_kinds(scored_rows)
    rows, _ = scored(scored_rows, min_gap_ratio, score)
    drivers = sorted({task_of(r)[2] for r in rows})
    by_fidelity = ("driver", "fidelity")
    groups = sorted({group(task_of(r), by_fidelity) for r in rows})
    groups = [g for g in groups if sum(h.split("/")[0] == g.split("/")[0] for h in groups) > 1]
    learned = [p for p, k in kinds.items() if k == "learned"]
    classical = [p for p, k in kinds.items() if k == "classical"]
    by_policy = {p: episodes(rows, p, score) for p in learned + classical}
    out = {}
    for agent in learned:
        for base in classical:
            paired = {}
            for task in by_policy[agent]:
                if task in by_policy[base]:
                    x, y = _paired(by_policy[agent][task], by_policy[base][task])
                    if x:
                        paired[task] = (x, y)
            parts = {}
            for part in ["all", *drivers, *groups]:
                chosen = [xy for t, xy in paired.items()
                          if part == "all" or t[2] == part or group(t, by_fidelity) == part]
                if not chosen:
                    parts[part] = None
                    continue
                xs, ys = [x for x, _ in chosen], [y for _, y in chosen]
                parts[part] = {
                    "probability": aggregates.probability_of_improvement(xs, ys, reps=reps, seed=seed),
                    "difference": aggregates.paired_difference(xs, ys, reps=reps, seed=seed),
                    "tasks": len(chosen), "pairs": int(sum(len(x) for x in xs))}
            out[(agent, base)] = parts
    return out


# ---------------------------------------------------------------------------------------------------- profiles


PROFILE_TAUS = np.linspace(-1, 1.05, 83)  # the default thresholds of ``profiles``


def profiles(scored_rows: list[dict], taus=PROFILE_TAUS, reps: int = 1000, seed: int = 0,
             min_gap_ratio: float = MIN_GAP_RATIO, score: str = "score") -> dict:
    """The run-score performance profile of every policy's ``score`` per driver mode (equal-weight tasks)::

        {"taus": array, "drivers": {driver: {policy: {"fraction", "low", "high": array over taus,
                                                       "tasks": int, "runs": int}}}}

    fraction = the share of the policy's runs (over its unflagged tasks of that driver mode) scoring > tau,
    with a stratified-bootstrap band; policies without a task in a driver mode are absent from it."""
    taus = np.asarray(taus, dtype=float)
    kinds = policy_kinds(scored_rows)
    rows, _ = scored(scored_rows, min_gap_ratio, score)
    drivers = sorted({task_of(r)[2] for r in rows})
    by_fidelity = ("driver", "fidelity")
    groups = sorted({group(task_of(r), by_fidelity) for r in rows})
    groups = [g for g in groups if sum(h.split("/")[0] == g.split("/")[0] for h in groups) > 1]
    out: dict = {d: {} for d in drivers}
    for policy, kind in kinds.items():
        scores = {task: runs(eps, kind == "learned") for task, eps in episodes(rows, policy, score).items()}
        for driver in drivers:
            tasks = [x for t, x in scores.items() if t[2] == driver]
            if not tasks:
                continue
            fraction, low, high = aggregates.performance_profile(tasks, taus, reps=reps, seed=seed)
            out[driver][policy] = {"fraction": fraction, "low": low, "high": high, "tasks": len(tasks),
                                   "runs": sum(run_count(t) for t in tasks), "kind": kind}
    return {"taus": taus, "drivers": out}


# ---------------------------------------------------------------------------------------------------- learning curves


def learning_curves(histories: dict, reps: int = 1000, seed: int = 0) -> dict:
    """{label: {"steps": int array, "iqm", "low", "high": float arrays}} from {label: [history, ...]} (one
    history per training seed, each a list of {"step", "iqm", "scores": [score or None per validation
    episode]}): at every step all the seeds have, the IQM over the pooled scores with a stratified-bootstrap
    interval (tasks = validation episodes, runs = seeds; None entries dropped; NaN where no score is left)."""
    out = {}
    for label, seeds in histories.items():
        by_step = [{int(e["step"]): e["scores"] for e in history} for history in seeds]  # the last entry of a step
        common = sorted(set.intersection(*(set(s) for s in by_step))) if by_step else []
        iqm, low, high = [], [], []
        for step in common:
            width = max(len(s[step]) for s in by_step)
            tasks = []
            for k in range(width):
                values = [s[step][k] for s in by_step if k < len(s[step]) and s[step][k] is not None
                          and math.isfinite(s[step][k])]
                if values:
                    tasks.append(np.array(values, dtype=float))
            if tasks:
                i = aggregates.stratified_bootstrap(tasks, "iqm", reps=reps, seed=seed)
                iqm.append(i.point), low.append(i.low), high.append(i.high)
            else:
                iqm.append(math.nan), low.append(math.nan), high.append(math.nan)
        out[label] = {"steps": np.array(common, dtype=int), "iqm": np.array(iqm, dtype=float),
                      "low": np.array(low, dtype=float), "high": np.array(high, dtype=float)}
    return out


STABILITY_DROP = 0.1
"""How far a seed's validation IQM may fall below its best for the rest of its training and still count as
stable (issue target: at most 0.1)."""


def training_stability(histories: dict, drop: float = STABILITY_DROP) -> dict:
    """{label: {"seeds": [{"best", "best_step", "final", "fall"}, ...], "stable": int, "seeds_count": int}} from
    {label: [history per training seed]}: per seed its best validation IQM and where it was, its last, and the
    largest fall below the best after it (max over later evaluations of best - IQM); stable: seeds whose fall is
    at most ``drop``. Non-finite IQMs count as a fall to -inf."""
    out = {}
    for label, seeds in histories.items():
        rows = []
        for history in seeds:
            iqm = np.array([e["iqm"] if e["iqm"] is not None else -math.inf for e in history], dtype=float)
            iqm = np.where(np.isfinite(iqm), iqm, -math.inf)
            if not len(iqm):
                continue
            best = int(np.argmax(iqm))
            rows.append({"best": float(iqm[best]), "best_step": int(history[best]["step"]), "final": float(iqm[-1]),
                         "fall": float(iqm[best] - iqm[best:].min())})
        out[label] = {"seeds": rows, "stable": sum(r["fall"] <= drop for r in rows), "seeds_count": len(rows)}
    return out
