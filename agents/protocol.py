"""The evaluation protocol's summary (Agarwal et al., "Deep Reinforcement Learning at the Edge of the
Statistical Precipice", NeurIPS 2021) from the evaluation rows: normalised scores, tasks, interquartile means
with stratified-bootstrap intervals, paired probabilities of improvement, performance profiles and learning
curves, as data, markdown and PNG figures.

A row is one episode (``policy``, ``scenario``, ``setup``, ``driver``, ``fidelity``, ``seed``, ``train_seed``,
``status``, ``penalised_cost``, ...); only rows with status "ok" count. Its score is the normalised score
(J_passive - J) / (J_passive - J_floor) against the passive car's and the clairvoyant floor's penalised cost
on the same cell and seed (``agents.aggregates``).

A *task* is (scenario, setup, driver, fidelity) for a thesis scenario; each held-out episode is its own task,
("heldout#<seed>", setup, driver, fidelity). A task is *flagged* - left out of every aggregate and listed in
the report - when the median over its seeds of passive / floor is below ``min_gap_ratio`` or a reference row is
missing. The runs of a task are the evaluation seeds for a classical baseline and the training seeds for a
learned agent (each the mean over its evaluation seeds).
"""

from __future__ import annotations

import io
import math
from collections import defaultdict

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from agents import aggregates
from agents.aggregates import MIN_GAP_RATIO, Interval
from agents.splits import HELDOUT

PASSIVE, FLOOR = "passive", "clairvoyant"
REFERENCES = (PASSIVE, FLOOR)
TASK_FIELDS = ("scenario", "setup", "driver", "fidelity")
STATISTICS = tuple(aggregates.STATISTICS)  # iqm, median, mean, optimality_gap
DASH = "–"


# ---------------------------------------------------------------------------------------------------- scores


def _ok(row: dict) -> bool:
    return row.get("status") == "ok"


def _cell_seed(row: dict) -> tuple:
    return (*(row[k] for k in TASK_FIELDS), row["seed"])


def score_rows(rows: list[dict], min_gap_ratio: float = MIN_GAP_RATIO) -> list[dict]:
    """A copy of each row with ``score`` (the normalised score against the passive's and the clairvoyant's
    penalised cost of the same scenario, setup, driver, fidelity and seed; None where the row is not ok, a
    reference is missing, the gap is too small or the score is not finite) and ``gap_ratio`` (passive / floor;
    None where a reference is missing or the floor is not positive)."""
    refs: dict[str, dict] = {name: {} for name in REFERENCES}
    for row in rows:
        if _ok(row) and row["policy"] in refs:
            refs[row["policy"]].setdefault(_cell_seed(row), float(row["penalised_cost"]))
    out = []
    for row in rows:
        key = _cell_seed(row)
        passive, floor = refs[PASSIVE].get(key), refs[FLOOR].get(key)
        ratio = score = None
        if passive is not None and floor is not None:
            if floor > 0 and math.isfinite(passive) and math.isfinite(floor):
                ratio = passive / floor
            if _ok(row) and aggregates.gap_ok(passive, floor, min_gap_ratio):
                value = aggregates.normalised_score(float(row["penalised_cost"]), passive, floor)
                score = value if math.isfinite(value) else None
        out.append({**row, "score": score, "gap_ratio": ratio})
    return out


def task_of(row: dict) -> tuple:
    """(scenario, setup, driver, fidelity); ("heldout#<seed>", setup, driver, fidelity) for a held-out episode."""
    scenario = f"{HELDOUT}#{row['seed']}" if row["scenario"] == HELDOUT else row["scenario"]
    return (scenario, row["setup"], row["driver"], row["fidelity"])


def task_label(task: tuple) -> str:
    return "/".join(str(t) for t in task)


def is_heldout(task: tuple) -> bool:
    return str(task[0]).startswith(HELDOUT + "#")


def policy_kinds(rows: list[dict]) -> dict[str, str]:
    """{policy: "reference" | "classical" | "learned"} in the order the policies first appear; learned = a
    policy whose ok rows have a train_seed."""
    learned = {r["policy"] for r in rows if _ok(r) and r.get("train_seed") is not None}
    kinds = {}
    for row in rows:
        p = row["policy"]
        if p not in kinds:
            kinds[p] = "reference" if p in REFERENCES else "classical"
    for p in kinds:
        if p in learned and p not in REFERENCES:
            kinds[p] = "learned"
    return kinds


def _tasks(scored_rows: list[dict]) -> dict[tuple, dict]:
    """{task: {"seeds": set of seeds with an ok row, "refs": {(name, seed): row}}}, tasks in order of appearance."""
    tasks: dict[tuple, dict] = {}
    for row in scored_rows:
        if not _ok(row):
            continue
        entry = tasks.setdefault(task_of(row), {"seeds": set(), "refs": {}})
        entry["seeds"].add(row["seed"])
        if row["policy"] in REFERENCES:
            entry["refs"].setdefault((row["policy"], row["seed"]), row)
    return tasks


def flagged_tasks(scored_rows: list[dict], min_gap_ratio: float = MIN_GAP_RATIO) -> list[tuple[tuple, float]]:
    """[(task, median over its seeds of passive / floor)] of the tasks left out of every aggregate: those with a
    median below ``min_gap_ratio`` and those missing a reference row on a seed (their ratio is NaN), in the order
    the tasks first appear. A task is known by its ok rows: rows of other statuses are ignored."""
    out = []
    for task, entry in _tasks(scored_rows).items():
        ratios, missing = [], False
        for seed in sorted(entry["seeds"]):
            passive, floor = entry["refs"].get((PASSIVE, seed)), entry["refs"].get((FLOOR, seed))
            if passive is None or floor is None or passive["gap_ratio"] is None:
                missing = True
                continue
            ratios.append(passive["gap_ratio"])
        median = math.nan if missing or not ratios else float(np.median(ratios))
        if missing or not median >= min_gap_ratio:
            out.append((task, median))
    return out


def _scored(scored_rows: list[dict], min_gap_ratio: float):
    """The ok rows with a score on unflagged tasks, and the set of flagged tasks."""
    flagged = {task for task, _ in flagged_tasks(scored_rows, min_gap_ratio)}
    rows = [r for r in scored_rows if _ok(r) and r.get("score") is not None and task_of(r) not in flagged]
    return rows, flagged


def _episodes(rows: list[dict], policy: str) -> dict[tuple, dict]:
    """{task: {(train_seed, seed): score}} of a policy (the first row of a duplicate)."""
    out: dict[tuple, dict] = {}
    for r in rows:
        if r["policy"] == policy:
            out.setdefault(task_of(r), {}).setdefault((r.get("train_seed"), r["seed"]), float(r["score"]))
    return out


def _runs(episodes: dict, learned: bool) -> np.ndarray:
    """The runs of one task from its {(train_seed, seed): score}: per training seed the mean over the
    evaluation seeds for a learned agent, per evaluation seed for a baseline (sorted by seed)."""
    if not learned:
        return np.array([s for _, s in sorted(episodes.items(), key=lambda kv: kv[0][1])], dtype=float)
    by_train: dict = defaultdict(list)
    for (train_seed, _), score in episodes.items():
        by_train[train_seed].append(score)
    return np.array([np.mean(by_train[t]) for t in sorted(by_train)], dtype=float)


def task_scores(scored_rows: list[dict], policy: str, min_gap_ratio: float = MIN_GAP_RATIO) -> dict[tuple, np.ndarray]:
    """{task: 1-D array of the policy's runs} over the unflagged tasks where it has a score: one entry per
    evaluation seed for a classical baseline or reference, one per training seed (the mean over its evaluation
    seeds) for a learned agent."""
    rows, _ = _scored(scored_rows, min_gap_ratio)
    learned = policy_kinds(scored_rows).get(policy) == "learned"
    return {task: _runs(eps, learned) for task, eps in _episodes(rows, policy).items()}


# ---------------------------------------------------------------------------------------------------- summary


def _group(task: tuple, group_by) -> str:
    values = dict(zip(TASK_FIELDS, task))
    if is_heldout(task):
        values["scenario"] = HELDOUT
    return "/".join(str(values[k]) for k in group_by)


def _interval_entry(tasks: list[np.ndarray], reps: int, seed: int, full: bool) -> dict | None:
    if not tasks:
        return None
    entry = (aggregates.aggregate(tasks, reps=reps, seed=seed) if full
             else {"iqm": aggregates.stratified_bootstrap(tasks, aggregates.iqm, reps=reps, seed=seed)})
    return {**entry, "tasks": len(tasks), "runs": int(sum(t.size for t in tasks))}


def summary(scored_rows: list[dict], group_by=("driver", "fidelity"), reps: int = 2000, seed: int = 0,
            min_gap_ratio: float = MIN_GAP_RATIO) -> dict:
    """The aggregates of every policy over its unflagged tasks::

        {"groups": [group, ..., "all"], "group_by": tuple, "reps": int, "seed": int,
         "flagged": flagged_tasks(...),
         "policies": {policy: {"kind": "reference" | "classical" | "learned",
                               "groups": {group: {"iqm", "median", "mean", "optimality_gap": Interval,
                                                  "tasks": int, "runs": int} | None},
                               "thesis": {"iqm": Interval, "tasks", "runs"} | None,
                               "heldout": {"iqm": Interval, "tasks", "runs"} | None}}}

    A group is the "/"-joined values of ``group_by`` (held-out tasks have scenario "heldout"); None where
    the policy has no task in it."""
    kinds = policy_kinds(scored_rows)
    rows, _ = _scored(scored_rows, min_gap_ratio)
    all_tasks = list(dict.fromkeys(task_of(r) for r in rows))
    groups = sorted({_group(t, group_by) for t in all_tasks}) + ["all"]
    policies = {}
    for policy, kind in kinds.items():
        scores = {task: _runs(eps, kind == "learned") for task, eps in _episodes(rows, policy).items()}
        by_group = {}
        for group in groups:
            tasks = [x for t, x in scores.items() if group == "all" or _group(t, group_by) == group]
            by_group[group] = _interval_entry(tasks, reps, seed, full=True)
        policies[policy] = {
            "kind": kind, "groups": by_group,
            "thesis": _interval_entry([x for t, x in scores.items() if not is_heldout(t)], reps, seed, full=False),
            "heldout": _interval_entry([x for t, x in scores.items() if is_heldout(t)], reps, seed, full=False)}
    return {"groups": groups, "group_by": tuple(group_by), "reps": reps, "seed": seed,
            "flagged": flagged_tasks(scored_rows, min_gap_ratio), "policies": policies}


# ---------------------------------------------------------------------------------------------------- improvement


def _paired(agent: dict, baseline: dict) -> tuple[np.ndarray, np.ndarray]:
    """The agent's episode scores and the baseline's at the same evaluation seed, over the common seeds."""
    base = {}
    for (_, seed), score in sorted(baseline.items(), key=lambda kv: kv[0][1]):
        base.setdefault(seed, score)
    pairs = [(score, base[seed]) for (train_seed, seed), score in
             sorted(agent.items(), key=lambda kv: (kv[0][0] is None, kv[0][0] or 0, kv[0][1])) if seed in base]
    x = np.array([p[0] for p in pairs], dtype=float)
    y = np.array([p[1] for p in pairs], dtype=float)
    return x, y


def improvement(scored_rows: list[dict], reps: int = 2000, seed: int = 0,
                min_gap_ratio: float = MIN_GAP_RATIO) -> dict:
    """The paired comparison of every learned agent with every classical baseline over the unflagged tasks both
    have: within a task each (training seed, evaluation seed) episode of the agent is paired with the baseline's
    episode at that evaluation seed. ``{(learned, classical): {part: entry | None}}`` with part "all" and each
    driver mode (sorted), entry = {"probability": Interval of P(learned > classical) (ties 0.5),
    "difference": Interval of the mean paired score difference learned - classical, "tasks": int,
    "pairs": int}; None where the two have no common task."""
    kinds = policy_kinds(scored_rows)
    rows, _ = _scored(scored_rows, min_gap_ratio)
    drivers = sorted({task_of(r)[2] for r in rows})
    learned = [p for p, k in kinds.items() if k == "learned"]
    classical = [p for p, k in kinds.items() if k == "classical"]
    episodes = {p: _episodes(rows, p) for p in learned + classical}
    out = {}
    for agent in learned:
        for base in classical:
            paired = {}
            for task in episodes[agent]:
                if task in episodes[base]:
                    x, y = _paired(episodes[agent][task], episodes[base][task])
                    if x.size:
                        paired[task] = (x, y)
            parts = {}
            for part in ["all", *drivers]:
                chosen = [xy for t, xy in paired.items() if part == "all" or t[2] == part]
                if not chosen:
                    parts[part] = None
                    continue
                xs, ys = [x for x, _ in chosen], [y for _, y in chosen]
                parts[part] = {
                    "probability": aggregates.probability_of_improvement(xs, ys, reps=reps, seed=seed),
                    "difference": aggregates.stratified_bootstrap([x - y for x, y in chosen], aggregates.mean,
                                                                  reps=reps, seed=seed),
                    "tasks": len(chosen), "pairs": int(sum(x.size for x in xs))}
            out[(agent, base)] = parts
    return out


# ---------------------------------------------------------------------------------------------------- profiles


def profiles(scored_rows: list[dict], taus=np.linspace(-1, 1.05, 83), reps: int = 1000, seed: int = 0,
             min_gap_ratio: float = MIN_GAP_RATIO) -> dict:
    """The run-score performance profile of every policy per driver mode::

        {"taus": array, "drivers": {driver: {policy: {"fraction", "low", "high": array over taus,
                                                       "tasks": int, "runs": int}}}}

    fraction = the share of the policy's runs (over its unflagged tasks of that driver mode) scoring > tau,
    with a stratified-bootstrap band; policies without a task in a driver mode are absent from it."""
    taus = np.asarray(taus, dtype=float)
    kinds = policy_kinds(scored_rows)
    rows, _ = _scored(scored_rows, min_gap_ratio)
    drivers = sorted({task_of(r)[2] for r in rows})
    out: dict = {d: {} for d in drivers}
    for policy, kind in kinds.items():
        scores = {task: _runs(eps, kind == "learned") for task, eps in _episodes(rows, policy).items()}
        for driver in drivers:
            tasks = [x for t, x in scores.items() if t[2] == driver]
            if not tasks:
                continue
            fraction, low, high = aggregates.performance_profile(tasks, taus, reps=reps, seed=seed)
            out[driver][policy] = {"fraction": fraction, "low": low, "high": high, "tasks": len(tasks),
                                   "runs": int(sum(t.size for t in tasks)), "kind": kind}
    return {"taus": taus, "drivers": out}


# ---------------------------------------------------------------------------------------------------- learning curves


def learning_curves(histories: dict, reps: int = 1000, seed: int = 0) -> dict:
    """{label: {"steps": int array, "iqm", "low", "high": float arrays}} from {label: [history, ...]} (one
    history per training seed, each a list of {"step", "iqm", "scores": [score or None per validation
    episode]}): at every step all the seeds have, the IQM over the pooled scores with a stratified-bootstrap
    interval (tasks = validation episodes, runs = seeds; None entries dropped; NaN where no score is left)."""
    out = {}
    for label, runs in histories.items():
        by_step = [{int(e["step"]): e["scores"] for e in history} for history in runs]  # the last entry of a step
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
                i = aggregates.stratified_bootstrap(tasks, aggregates.iqm, reps=reps, seed=seed)
                iqm.append(i.point), low.append(i.low), high.append(i.high)
            else:
                iqm.append(math.nan), low.append(math.nan), high.append(math.nan)
        out[label] = {"steps": np.array(common, dtype=int), "iqm": np.array(iqm, dtype=float),
                      "low": np.array(low, dtype=float), "high": np.array(high, dtype=float)}
    return out


# ---------------------------------------------------------------------------------------------------- markdown


def _cell(interval: Interval | None) -> str:
    return DASH if interval is None else str(interval)


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"] + ["| " + " | ".join(r) + " |" for r in rows]


def headline_markdown(summary: dict) -> str:
    """One row per policy, one column per group: "IQM [low, high]" ("–" where the policy has no task)."""
    rows = []
    for policy, entry in summary["policies"].items():
        rows.append([policy] + [_cell(None if entry["groups"][g] is None else entry["groups"][g]["iqm"])
                                for g in summary["groups"]])
    return "\n".join(_table(["policy", *summary["groups"]], rows))


def aggregates_markdown(summary: dict) -> str:
    """Per policy over all its tasks: IQM, median, mean, optimality gap (each with its interval), the IQM on
    thesis-scenario tasks and on held-out tasks, and the numbers of tasks and runs."""
    rows = []
    for policy, entry in summary["policies"].items():
        a = entry["groups"]["all"]
        cells = [_cell(None if a is None else a[s]) for s in STATISTICS]
        cells += [_cell(None if entry[p] is None else entry[p]["iqm"]) for p in ("thesis", "heldout")]
        cells += [str(0 if a is None else a["tasks"]), str(0 if a is None else a["runs"])]
        rows.append([policy, *cells])
    header = ["policy", "IQM", "median", "mean", "optimality gap", "IQM thesis", "IQM held-out", "tasks", "runs"]
    return "\n".join(_table(header, rows))


def improvement_markdown(improvement: dict) -> str:
    """Tables of P(agent > baseline) [interval] (rows: learned agents, columns: classical baselines): over
    all common tasks, then per driver mode; then the mean paired score difference over all common tasks."""
    if not improvement:
        return "No learned agent and classical baseline to compare."
    agents = list(dict.fromkeys(a for a, _ in improvement))
    bases = list(dict.fromkeys(b for _, b in improvement))
    parts = list(next(iter(improvement.values())))

    def table(part, key):
        rows = []
        for a in agents:
            cells = []
            for b in bases:
                e = improvement.get((a, b), {}).get(part)
                cells.append(DASH if e is None else f"{e[key]} ({e['tasks']})")
            rows.append([a, *cells])
        return _table(["agent \\ baseline", *bases], rows)

    lines = []
    for part in parts:
        title = "all tasks" if part == "all" else f"driver {part}"
        lines += [f"P(agent > baseline), {title} (number of common tasks in brackets):", "", *table(part, "probability"), ""]
    lines += ["Mean paired score difference agent - baseline, all tasks:", "", *table("all", "difference")]
    return "\n".join(lines)


def flagged_markdown(flagged: list) -> str:
    """The flagged tasks and their median passive / floor ("reference missing" where one is)."""
    if not flagged:
        return "No task flagged: every task has both references and a median passive / floor gap large enough."
    rows = [[task_label(task), "reference missing" if not math.isfinite(ratio) else f"{ratio:.3g}"]
            for task, ratio in flagged]
    return "\n".join(_table(["task", "median passive / floor"], rows))


# ---------------------------------------------------------------------------------------------------- figures


def _png(figure: Figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90)
    return buffer.getvalue()


def _grid(n: int, width: float = 5.5, height: float = 4.2, max_cols: int = 3):
    cols = max(1, min(max_cols, n))
    nrows = max(1, math.ceil(n / cols))
    figure = Figure(figsize=(width * cols, height * nrows + 0.6))
    FigureCanvasAgg(figure)
    axes = np.atleast_1d(figure.subplots(nrows, cols, squeeze=False)).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return figure, axes[:max(n, 1)]


REFERENCE_STYLE = {PASSIVE: dict(color="0.45", linestyle="--"), FLOOR: dict(color="k", linestyle=":")}


def profile_figure(profiles: dict) -> bytes:
    """PNG: per driver mode, the fraction of runs with score > tau vs tau, one line (and band) per policy."""
    taus = np.asarray(profiles["taus"], dtype=float)
    drivers = list(profiles["drivers"])
    policies = list(dict.fromkeys(p for d in drivers for p in profiles["drivers"][d]))
    colours = {p: f"C{i % 10}" for i, p in enumerate(p for p in policies if p not in REFERENCES)}
    figure, axes = _grid(len(drivers))
    for ax, driver in zip(axes, drivers):
        for policy in policies:
            curve = profiles["drivers"][driver].get(policy)
            if curve is None:
                continue
            style = REFERENCE_STYLE.get(policy, dict(color=colours.get(policy), linestyle="-"))
            ax.plot(taus, curve["fraction"], label=policy, linewidth=1.4, **style)
            ax.fill_between(taus, curve["low"], curve["high"], color=style["color"], alpha=0.2, linewidth=0)
        ax.set_xlim(taus.min(), taus.max())
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"driver {driver}", fontsize=10)
        ax.set_xlabel("normalised score τ (0 passive, 1 clairvoyant)")
        ax.set_ylabel("fraction of runs with score > τ")
        ax.grid(alpha=0.3)
    if not drivers:
        axes[0].text(0.5, 0.5, "no task", ha="center", va="center", transform=axes[0].transAxes)
    handles, labels = axes[0].get_legend_handles_labels()
    if labels:
        figure.legend(handles, labels, loc="upper center", ncol=min(6, len(labels)), fontsize=8, frameon=False)
    figure.tight_layout(rect=(0, 0, 1, 0.9 if labels else 1))
    return _png(figure)


def learning_figure(curves: dict) -> bytes:
    """PNG: per panel title, the validation IQM vs env steps of each label with its interval band (top: linear on
    [-1, 1], passive to floor, and logarithmic beyond, a policy far worse than the passive car), and below it the
    gap to the floor that is left, 1 - IQM = (J - J_floor) / (J_passive - J_floor) on a log axis: where the
    policies are all near the floor (IQM 0.99 and up) the top panel cannot tell them apart, this one can."""
    titles = list(curves)
    cols = max(1, min(3, len(titles)))
    rows = max(1, math.ceil(len(titles) / cols))
    figure = Figure(figsize=(5.5 * cols, 8.0 * rows + 0.6))
    FigureCanvasAgg(figure)
    grid = figure.subplots(2 * rows, cols, squeeze=False)
    for ax in grid.ravel():
        ax.set_visible(False)
    labels = list(dict.fromkeys(label for title in titles for label in curves[title]))
    colors = {label: f"C{i % 10}" for i, label in enumerate(labels)}  # one colour per label in every panel
    for n, title in enumerate(titles):
        ax, gap = grid[2 * (n // cols), n % cols], grid[2 * (n // cols) + 1, n % cols]
        ax.set_visible(True)
        gap.set_visible(True)
        for label, c in curves[title].items():
            steps, color = np.asarray(c["steps"]), colors[label]
            ax.plot(steps, c["iqm"], label=label, color=color, linewidth=1.4)
            ax.fill_between(steps, c["low"], c["high"], color=color, alpha=0.2, linewidth=0)
            left = lambda v: np.clip(1.0 - np.asarray(v, dtype=float), 1e-5, None)  # noqa: E731
            gap.plot(steps, left(c["iqm"]), label=label, color=color, linewidth=1.4)
            gap.fill_between(steps, left(c["high"]), left(c["low"]), color=color, alpha=0.2, linewidth=0)
        ax.set_title(str(title), fontsize=10)
        ax.set_yscale("symlog", linthresh=1.0)
        ax.axhline(1.0, color="k", linestyle=":", linewidth=1.0)
        ax.axhline(0.0, color="0.45", linestyle="--", linewidth=1.0)
        ax.set_ylabel("validation IQM (0 passive, 1 clairvoyant; symlog)")
        gap.set_yscale("log")
        gap.axhline(1.0, color="0.45", linestyle="--", linewidth=1.0)
        gap.set_ylabel("gap to the floor left: 1 - IQM (log)")
        for a in (ax, gap):
            a.set_xlabel("env steps")
            a.grid(alpha=0.3)
        if curves[title]:
            ax.legend(fontsize=8, frameon=False)
    if not titles:
        grid[0, 0].set_visible(True)
        grid[0, 0].text(0.5, 0.5, "no curve", ha="center", va="center", transform=grid[0, 0].transAxes)
    figure.tight_layout()
    return _png(figure)


# ---------------------------------------------------------------------------------------------------- JSON


def jsonable(value):
    """The structures above as JSON-ready values: Intervals as {"point", "low", "high"}, arrays as lists,
    tuple keys as "/"-joined strings, NaN as None."""
    if isinstance(value, Interval):
        return jsonable(value.to_dict())
    if isinstance(value, dict):
        return {("/".join(map(str, k)) if isinstance(k, tuple) else str(k)): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return None if not math.isfinite(value) else float(value)
    return value
