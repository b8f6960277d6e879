"""The evaluation report: ``report.md`` with the protocol's headline (``agents.protocol.statistics``: the IQM of the
normalised score, linear and log-gap, with 95 % intervals over tasks and runs per driver mode x fidelity, the
aggregates, the probabilities of improvement of every learned agent over every classical baseline, the
performance profiles and the validation learning curves), then tables per cell, and figures in the thesis's
style (chapter 5: time series of all policies overlaid), from the rows and series of an evaluation in
memory; ``protocol.json`` holds the protocol's numbers.

Per cell and policy: mean and 95 % interval (Student's t over the seeds) of peak roll, RMS yaw-rate
error, peak lateral deviation, RMS steering-wheel torque, roll-torque energy and penalised cost (the
running cost plus any early-termination penalty); the penalised cost as a ratio to passive's and to the
clairvoyant floor's, each ratio taken per seed (paired) and then averaged. The best realisable policy (the
clairvoyant oracle excluded) is marked in bold. The summary gives, per policy and group of cells (driver
mode x fidelity), the geometric mean over the cells of the penalised cost / clairvoyant ratio.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy import stats

from aarb_env.physics.vehicle_spec import DEFAULT_VEHICLE
from agents.io import write_atomic_bytes
from agents.protocol.aggregates import MIN_GAP_RATIO
from agents.protocol.figures import cell_figure, learning_figure, profile_figure, seed_curves_figure
from agents.protocol.results import jsonable
from agents.protocol.scores import row_vehicle, score_rows, vehicles
from agents.protocol.statistics import (
    STABILITY_DROP,
    improvement,
    learning_curves,
    profiles,
    sensitivity,
    summary,
    training_stability,
)
from agents.protocol.tables import (
    aggregates_markdown,
    flagged_markdown,
    headline_markdown,
    improvement_markdown,
    markdown_table,
    sensitivity_markdown,
    stability_markdown,
)

COLUMNS = (("peak_roll_deg", "peak roll [deg]", ".3f"),
           ("rms_yaw_rate_error_degps", "RMS yaw-rate error [deg/s]", ".4f"),
           ("peak_lateral_deviation_m", "peak lat. dev. [m]", ".3f"),
           ("rms_steering_wheel_torque_nm", "RMS steering-wheel torque [N m]", ".3f"),
           ("roll_torque_energy_kn2m2s", "roll-torque energy [kN² m² s]", ".3g"),
           ("penalised_cost", "penalised cost", ".4g"))
ORACLE = "clairvoyant"
REFERENCE = "passive"


def interval(values) -> tuple[float, float]:
    """Mean and half-width of the 95 % Student-t interval (NaN half-width for one value)."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if len(x) == 0:
        return math.nan, math.nan
    if len(x) == 1:
        return float(x[0]), math.nan
    half = stats.t.ppf(0.975, len(x) - 1) * np.std(x, ddof=1) / math.sqrt(len(x))
    return float(np.mean(x)), float(half)


def _fmt(mean: float, half: float, spec: str) -> str:
    if not math.isfinite(mean):
        return "–"
    text = format(mean, spec)
    return text if not math.isfinite(half) else f"{text} ± {format(half, spec)}"


def cell_label(row: dict) -> str:
    """The row's cell as ``Cell.label`` names it: scenario/setup/driver/fidelity, then /vehicle unless it is the
    large_suv."""
    base = f"{row['scenario']}/{row['setup']}/{row['driver']}/{row['fidelity']}"
    vehicle = row_vehicle(row)
    return base if vehicle == DEFAULT_VEHICLE else f"{base}/{vehicle}"


def per_vehicle_headlines(scored: list[dict], score: str = "score") -> list[str]:
    """With more than one vehicle, the headline again on each vehicle's rows alone (as lines of Markdown); else
    nothing."""
    labels = vehicles(scored)
    if len(labels) < 2:
        return []
    lines = []
    for label in labels:
        rows = [r for r in scored if row_vehicle(r) == label]
        lines += [f"#### Vehicle {label}", "", headline_markdown(summary(rows, score=score)), ""]
    return lines


def summarize(rows: list[dict]) -> dict:
    """{cell: {policy: {"status", "error", "seeds", <kpi>: (mean, half), "ratio_passive", "ratio_clairvoyant",
    "terminated"}}}, policies in the order they first appear."""
    by_cell: dict = defaultdict(lambda: defaultdict(list))
    for row in rows:
        by_cell[cell_label(row)][row["policy"]].append(row)
    out = {}
    for cell, by_policy in by_cell.items():
        cost = {p: {r["seed"]: r["penalised_cost"] for r in rs if r["status"] == "ok"} for p, rs in by_policy.items()}
        table = {}
        for policy, rs in by_policy.items():
            ok = [r for r in rs if r["status"] == "ok"]
            entry = {"status": "ok" if ok else rs[0]["status"], "error": "" if ok else rs[0]["error"], "seeds": len(ok)}
            for key, _, _ in COLUMNS:
                entry[key] = interval([r[key] for r in ok])
            for name, reference in (("ratio_passive", REFERENCE), ("ratio_clairvoyant", ORACLE)):
                base = cost.get(reference, {})
                entry[name] = interval([r["penalised_cost"] / base[r["seed"]] for r in ok
                                        if r["seed"] in base and base[r["seed"]] > 0])
            entry["terminated"] = sum(bool(r["terminated"]) for r in ok)
            table[policy] = entry
        realisable = [p for p, e in table.items() if p != ORACLE and e["status"] == "ok"]
        best = min(realisable, key=lambda p: table[p]["penalised_cost"][0], default=None)
        for p, e in table.items():
            e["best"] = p == best
        out[cell] = table
    return out


def summary_table(summary: dict) -> tuple[list[str], list[str], dict]:
    """(groups, policies, {(policy, group): (geometric mean of penalised cost / clairvoyant, cells, best count, episodes
    ended early, episodes)})."""
    groups = sorted({"/".join(cell.split("/")[2:]) for cell in summary}, key=lambda g: (g.split("/")[0], g))
    groups.append("all")
    policies = list(dict.fromkeys(p for table in summary.values() for p in table))
    values = {}
    for policy in policies:
        for group in groups:
            ratios, best, early, episodes = [], 0, 0, 0
            for cell, table in summary.items():
                if group != "all" and "/".join(cell.split("/")[2:]) != group:
                    continue
                entry = table.get(policy)
                if entry is None or entry["status"] != "ok":
                    continue
                ratio = entry["ratio_clairvoyant"][0]
                if math.isfinite(ratio) and ratio > 0:
                    ratios.append(ratio)
                best += entry["best"]
                early += entry["terminated"]
                episodes += entry["seeds"]
            geo = float(np.exp(np.mean(np.log(ratios)))) if ratios else math.nan
            values[(policy, group)] = (geo, len(ratios), best, early, episodes)
    return groups, policies, values


def summary_markdown(summary: dict) -> str:
    groups, policies, values = summary_table(summary)
    rows = []
    for policy in policies:
        cells = []
        for group in groups:
            geo, n = values[(policy, group)][:2]
            cells.append("–" if not n else f"{geo:.3g} ({n})")
        _, _, best, early, episodes = values[(policy, "all")]
        rows.append([policy, *cells, str(best), f"{early}/{episodes}"])
    return "\n".join(markdown_table(["policy", *groups, "best in", "ended early"], rows))


DISCRIMINATION = 1.3
"""A cell discriminates when the passive car costs at least this many times the clairvoyant floor and not
every realisable policy ends every episode early."""


def discrimination(summary: dict) -> list[tuple[str, float, bool, bool]]:
    """Per cell with both the passive car and the floor: (cell, passive penalised cost / floor, whether every realisable
    policy ended every episode early, whether the cell discriminates)."""
    out = []
    for cell, table in summary.items():
        passive, oracle = table.get(REFERENCE), table.get(ORACLE)
        if not (passive and oracle and passive["status"] == oracle["status"] == "ok"):
            continue  # a suite without both cannot say
        ratio = passive["ratio_clairvoyant"][0]
        realisable = [e for p, e in table.items() if p != ORACLE and e["status"] == "ok"]
        all_ended = bool(realisable) and all(e["terminated"] == e["seeds"] for e in realisable)
        out.append((cell, ratio, all_ended, bool(ratio >= DISCRIMINATION) and not all_ended))
    return out


def discrimination_markdown(summary: dict) -> str:
    """The table of ``discrimination``, and a line naming the cells that do not discriminate."""
    rows = [[cell, f"{ratio:.3g}", "yes" if ended else "no", "yes" if ok else "**no**"]
            for cell, ratio, ended, ok in discrimination(summary)]
    lines = markdown_table(["cell", "passive / floor", "every policy ended early", "discriminates"], rows)
    return "\n".join(lines) + "\n\n" + discrimination_line(summary)


def discrimination_line(summary: dict) -> str:
    rows = discrimination(summary)
    if not rows:
        return f"discrimination not assessed: no cell has both {REFERENCE} and {ORACLE}"
    weak = [f"{cell} ({ratio:.3g}{', all ended' if ended else ''})" for cell, ratio, ended, ok in rows if not ok]
    return (f"{len(rows) - len(weak)} of {len(rows)} cells discriminate (passive >= {DISCRIMINATION}x the floor, "
            f"not every policy ended early)" + (f"; not: {', '.join(weak)}" if weak else ""))


def cell_markdown(cell: str, table: dict, figure: str | None) -> str:
    header = ["policy", *[label for _, label, _ in COLUMNS], "penalised cost / passive",
              "penalised cost / clairvoyant", "ended early"]
    rows = []
    for policy, e in table.items():
        name = f"**{policy}**" if e["best"] else policy
        if e["status"] != "ok":
            # the status and error, then the row's other columns as bare empty cells ("| |")
            rows.append([name, f"{e['status']}: {e['error']}" + " |" * (len(header) - 2)])
            continue
        values = [_fmt(*e[key], spec) for key, _, spec in COLUMNS]
        values += [_fmt(*e["ratio_passive"], ".3g"), _fmt(*e["ratio_clairvoyant"], ".3g"),
                   f"{e['terminated']}/{e['seeds']}"]
        rows.append([name, *values])
    lines = [f"### {cell}", "", *markdown_table(header, rows)]
    if figure:
        lines += ["", f"![{cell}]({figure})"]
    return "\n".join(lines + [""])


def common_setups(rows: list[dict]) -> list[str]:
    """The kinematic setups every policy drives (a learned agent may be trained for fewer than the suite has)."""
    by_policy: dict = defaultdict(set)
    for row in rows:
        if row["status"] == "ok":
            by_policy[row["policy"]].add(row["setup"])
    return sorted(set.intersection(*by_policy.values())) if by_policy else []


def _like_for_like(scored: list[dict]) -> list[str]:
    """The headline again on the setups every policy drives, when some policy drives fewer than the suite."""
    setups, every = common_setups(scored), sorted({r["setup"] for r in scored})
    if not setups or setups == every:
        return []
    kept = [r for r in scored if r["setup"] in setups]
    return [f"Like for like - only the cells of {', '.join(setups)}, which every policy drives (the groups above "
            f"hold {', '.join(s for s in every if s not in setups)} for the classical policies only):", "",
            headline_markdown(summary(kept)), ""]


def protocol_text(rows: list[dict]) -> str:
    """The headline table and the probabilities of improvement (over all cells), as printed after a run."""
    scored = rows if rows and "score" in rows[0] else score_rows(rows)
    text = ["IQM [95 % CI] of the normalised score (0 passive, 1 clairvoyant):", "",
            headline_markdown(summary(scored)), "", *per_vehicle_headlines(scored), *_like_for_like(scored)]
    gains = improvement(scored)
    if gains:
        text += ["", improvement_markdown(gains).split("\n\nP(agent > baseline), driver")[0]]
    return "\n".join(text)


def write_report(out_dir: str | Path, rows: list[dict], series: dict, suite, title: str = "aarb-gym evaluation",
                 preamble: str = "", histories: dict | None = None) -> Path:
    """report.md, protocol.json and figures/ in ``out_dir``, from the rows (scored by ``score_rows``
    if they are not yet), the series ({cell label: {policy: {signal: array}}}) and the suite of an evaluation,
    and the validation histories of trained agents ({panel: {label: [history per training seed]}}, for the
    learning curves)."""
    out_dir = Path(out_dir)
    scored = rows if rows and "score" in rows[0] else score_rows(rows)
    cells = summarize(scored)
    headline, log_headline = summary(scored), summary(scored, score="log_score")
    gains = improvement(scored)
    performance, log_performance = profiles(scored), profiles(scored, score="log_score")
    curves = {panel: learning_curves(by_label) for panel, by_label in (histories or {}).items()}
    write_atomic_bytes(out_dir / "figures" / "performance_profiles.png", profile_figure(performance))
    write_atomic_bytes(out_dir / "figures" / "performance_profiles_log.png",
                       profile_figure(log_performance, "log-gap score τ (0 passive, 1 clairvoyant)"))
    stability = {panel: training_stability(by_label) for panel, by_label in (histories or {}).items()}
    if curves:
        write_atomic_bytes(out_dir / "figures" / "learning_curves.png", learning_figure(curves))
        write_atomic_bytes(out_dir / "figures" / "learning_curves_seeds.png", seed_curves_figure(histories))
    write_atomic_bytes(out_dir / "protocol.json", json.dumps(jsonable(
        {"summary": headline, "log_summary": log_headline, "improvement": gains, "learning_curves": curves,
         "training_stability": stability}),
        indent=1).encode())
    suite = suite.to_dict()
    lines = [f"# {title}", "", preamble, "",
             f"Suite: scenarios {', '.join(suite['scenarios'])}"
             + (f" and {suite['heldout']} held-out mixed episodes" if suite.get("heldout") else "")
             + (f"; vehicles {', '.join(vehicles(scored))}" if len(vehicles(scored)) > 1 else "")
             + f"; setups {', '.join(suite['setups'])}; drivers {', '.join(suite['drivers'])}; fidelities "
             f"{', '.join(suite['fidelities'])}; seeds {suite['seeds']}; env {suite['env']}.", "",
             "## Headline: the normalised score", "",
             "Per episode s = (J_passive - J) / (J_passive - J_floor) of the penalised costs (the running cost plus "
             "any early-termination penalty) on the same cell and seed: the fraction of the passive-to-floor gap a "
             "policy closes (passive 0, clairvoyant 1, negative: worse than passive). A task is a thesis scenario "
             "cell or one held-out episode; its runs are a learned agent's training seeds (each the mean over the "
             "evaluation seeds) or a classical policy's evaluation seeds, and every task weighs the same whatever "
             "its number of runs (rliable's runs x tasks matrix). IQM over the equal-weight runs with 95 % "
             "stratified-bootstrap intervals that resample the tasks and the runs within them (Agarwal et al., "
             "NeurIPS 2021; rliable's task_bootstrap; 2000 resamples); the interval over runs only is beside it "
             "below. Tasks whose gap is too small are left out (listed below).", "",
             headline_markdown(headline), "",
             *(["### Per vehicle", "", "The same on each vehicle's cells alone (the tables above pool the vehicles):",
                ""] if len(vehicles(scored)) > 1 else []),
             *per_vehicle_headlines(scored),
             *_like_for_like(scored),
             "### The log-gap score", "",
             "s_log = 1 - log(J / J_floor) / log(J_passive / J_floor): 0 passive, 1 clairvoyant, and a decade of cost "
             "weighs the same at every distance from the floor. Hands off, where the passive car costs thousands of "
             "times the floor, the linear score is near 1 for a policy still far above the floor; this one is not.",
             "", headline_markdown(log_headline), "",
             "### Over all cells", "",
             aggregates_markdown(headline), "",
             "### The task cut-off", "",
             "The headline's IQM (all tasks pooled, linear score) with the tasks whose median passive / floor is "
             f"below each cut-off left out (the protocol's is {MIN_GAP_RATIO:g}):", "",
             sensitivity_markdown(sensitivity(scored)), ""]
    if gains:
        lines += ["## Probability of improvement", "",
                  "P(learned > classical) paired on the same episodes: each episode of an agent's training seed "
                  "against the classical policy's on the same cell and evaluation seed (ties 0.5), averaged over "
                  "the tasks both drive; 95 % bootstrap interval resampling the tasks and, within each, the agent's "
                  "training seeds (the independent unit: a seed's episodes go together).", "",
                  improvement_markdown(gains), ""]
    lines += ["## Performance profiles", "",
              "Fraction of a policy's episodes (every task weighing the same) with a normalised score above tau, with "
              "bootstrap bands.", "",
              "![performance profiles](figures/performance_profiles.png)", "",
              "The same on the log-gap score:", "",
              "![performance profiles, log-gap score](figures/performance_profiles_log.png)", ""]
    if curves:
        lines += ["## Sample efficiency", "",
                  "Validation IQM (the frozen validation split, never the test) against environment steps, over all "
                  "training seeds, with 95 % intervals.", "", "![learning curves](figures/learning_curves.png)", "",
                  "Every seed's curve:", "", "![learning curves per seed](figures/learning_curves_seeds.png)", "",
                  "### Training stability", "",
                  "Per training seed: its best validation IQM, its last, and how far it fell below its best for the "
                  f"rest of its training (a seed is stable if it falls at most {STABILITY_DROP:g}).", "",
                  stability_markdown(stability, STABILITY_DROP), ""]
    lines += ["## Tasks left out", "", flagged_markdown(headline["flagged"]), "",
              "## Cost ratios", "",
              "Geometric mean over the cells of each group of the episode's penalised cost as a ratio to the "
              "clairvoyant floor's (1 = optimal; the number of cells in brackets), the number of cells where the "
              "policy is the best realisable one (the clairvoyant oracle excluded), and how many of its episodes "
              "left the lane or rolled past 10 deg.", "",
              summary_markdown(cells), "",
              "## Does each cell discriminate?", "",
              "The passive car's penalised cost as a ratio to the floor (taken per seed, then averaged): near 1 a cell "
              "cannot tell policies apart; so too where every policy leaves the lane.", "",
              discrimination_markdown(cells), "",
              "## Cells", "",
              "Mean ± 95 % interval over the seeds (Student's t; a learned agent's over its training x evaluation "
              "seeds; a held-out cell's over its episodes). Penalised cost: the running cost plus any "
              "early-termination penalty (results.csv has both); the ratios are taken per seed (paired) and "
              "averaged. Bold: the best realisable policy.", ""]
    for cell, table in cells.items():
        figure = None
        if cell in series:
            figure = f"figures/{cell.replace('/', '_')}.png"
            write_atomic_bytes(out_dir / figure, cell_figure(cell, series[cell]))
        lines.append(cell_markdown(cell, table, figure))
    path = out_dir / "report.md"
    write_atomic_bytes(path, "\n".join(lines).encode())
    return path
