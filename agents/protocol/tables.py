"""One way to write a Markdown table: every report of aarb-gym builds its tables here. Below it, the evaluation
protocol's tables: the headline, the aggregates, the probabilities of improvement and the flagged tasks, from
``agents.protocol.statistics``'s summary and improvement."""

from __future__ import annotations

import math

from agents.protocol.aggregates import STATISTICS, Interval
from agents.protocol.scores import task_label

DASH = "–"


def markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    """The lines of a Markdown table: the header, the rule, one line per row (cells as given, already text)."""
    return (["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
            + ["| " + " | ".join(row) + " |" for row in rows])


def cell_text(text) -> str:
    """``text`` made safe for one Markdown table cell: pipes escaped, line breaks folded to spaces."""
    return str(text).replace("|", "\\|").replace("\n", " ")


# ---------------------------------------------------------------------------------------------------- protocol


def _cell(interval: Interval | None) -> str:
    return DASH if interval is None else str(interval)


def _group_table(summary: dict, groups: list[str]) -> list[str]:
    rows = []
    for policy, entry in summary["policies"].items():
        by_group = entry["groups"]
        rows.append([policy] + [_cell(None if by_group[g] is None else by_group[g]["iqm"]) for g in groups])
    return markdown_table(["policy", *groups], rows)


def headline_markdown(summary: dict) -> str:
    """Per driver mode, one row per policy and one column per group of that mode, then its groups pooled: "IQM
    [low, high]" ("–" where the policy has no task); after them, every task pooled, whose driver modes' scales
    differ (hands-off passive / floor ratios are in the thousands, in-loop ones about 2)."""
    drivers = [g[:-len("/all")] for g in summary["groups"] if g.endswith("/all")]
    lines = []
    for driver in drivers:
        groups = [g for g in summary["groups"] if g.startswith(driver + "/")]
        groups = [g for g in groups if g != f"{driver}/all"]
        groups += [f"{driver}/all"] if len(groups) > 1 else []  # the mode pooled, where it has several groups
        lines += [f"Driver {driver}:", "", *_group_table(summary, groups), ""]
    lines += ["Every task pooled (after the per-mode tables: it mixes their scales):", "",
              *_group_table(summary, ["all"])]
    return "\n".join(lines)


def aggregates_markdown(summary: dict) -> str:
    """Per policy over all its tasks: IQM, median, mean, optimality gap (each with its interval over tasks and runs),
    the IQM's interval over runs only, the IQM on thesis-scenario tasks and on held-out tasks, and the numbers of
    tasks and runs."""
    rows = []
    for policy, entry in summary["policies"].items():
        a = entry["groups"]["all"]
        cells = [_cell(None if a is None else a[s]) for s in STATISTICS]
        cells.append(_cell(None if a is None else a["iqm_runs"]))
        cells += [_cell(None if entry[p] is None else entry[p]["iqm"]) for p in ("thesis", "heldout")]
        cells += [str(0 if a is None else a["tasks"]), str(0 if a is None else a["runs"])]
        rows.append([policy, *cells])
    header = ["policy", "IQM", "median", "mean", "optimality gap", "IQM, interval over runs only", "IQM thesis",
              "IQM held-out", "tasks", "runs"]
    return "\n".join(markdown_table(header, rows))


def sensitivity_markdown(sensitivity: dict) -> str:
    """One row per task cut-off (passive / floor): the tasks left out and each policy's IQM (point)."""
    ratios = list(sensitivity)
    policies = list(dict.fromkeys(p for r in ratios for p in sensitivity[r]["iqm"]))
    rows = [[f"{r:g}", str(sensitivity[r]["flagged"]),
             *[DASH if sensitivity[r]["iqm"].get(p) is None else f"{sensitivity[r]['iqm'][p]:.3g}" for p in policies]]
            for r in ratios]
    return "\n".join(markdown_table(["cut-off", "tasks left out", *policies], rows))


def improvement_markdown(improvement: dict) -> str:
    """Tables of P(agent > baseline) [interval] (rows: learned agents, columns: classical baselines): over
    all common tasks, then per driver mode and per driver mode and fidelity; then the mean paired score difference
    over all common tasks."""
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
        return markdown_table(["agent \\ baseline", *bases], rows)

    lines = []
    for part in parts:
        title = "all tasks" if part == "all" else f"driver {part}" if "/" not in part else part
        lines += [f"P(agent > baseline), {title} (number of common tasks in brackets):", "",
                  *table(part, "probability"), ""]
    lines += ["Mean paired score difference agent - baseline, all tasks:", "", *table("all", "difference")]
    return "\n".join(lines)


def flagged_markdown(flagged: list) -> str:
    """The flagged tasks and their median passive / floor ("reference missing" where one is)."""
    if not flagged:
        return "No task flagged: every task has both references and a median passive / floor gap large enough."
    rows = [[task_label(task), "reference missing" if not math.isfinite(ratio) else f"{ratio:.3g}"]
            for task, ratio in flagged]
    return "\n".join(markdown_table(["task", "median passive / floor"], rows))


def stability_markdown(stability: dict, drop: float) -> str:
    """One row per panel and label: each seed's best validation IQM (its step), its last, its largest fall below
    the best after it, and how many seeds stay within ``drop`` of their best."""
    rows = []
    for panel, by_label in stability.items():
        for label, entry in by_label.items():
            seeds = entry["seeds"]
            rows.append([panel, label,
                         ", ".join(f"{r['best']:.3g} ({r['best_step'] / 1e6:.2g} M)" for r in seeds),
                         ", ".join(f"{r['final']:.3g}" for r in seeds),
                         ", ".join(f"{r['fall']:.3g}" for r in seeds),
                         f"{entry['stable']} of {entry['seeds_count']}"])
    header = ["panel", "agent", "best IQM per seed (step)", "last IQM", "largest fall after the best",
              f"seeds within {drop:g} of their best"]
    return "\n".join(markdown_table(header, rows))
