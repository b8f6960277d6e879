"""The stress protocol (``aarb eval --stress``): every policy, designed on the nominal car, on cars that
are not it - one property at a time over a grid, and all at once in random joint draws.

Each perturbation is an env option of the cars (a constant ``randomize`` distribution, so the controllers
are still designed on the nominal vehicle, or the sensor noise); the passive car and the clairvoyant drive
the same perturbed car, so every episode's score s = (J_passive - J) / (J_passive - J_floor) stays the
protocol's (``agents.protocol.scores``). The grid spans the thesis's 30 % K&C uncertainty (ch. 3.2) and what a
vehicle engineer asks first: a loaded car (mass), another speed, worn tyres, a slower actuator, a later
driver, noisier sensors, a stiffer or freer rack. The actuator's bandwidth acts on the ``nonlinear``
fidelity only (the linear ones have an ideal actuator), so on a linear suite it runs on ``nonlinear``.

Outputs: ``stress.md`` (median score [95 % interval over episodes] per perturbation and policy, and the
loss against the nominal car), ``stress.json`` (every per-episode score), ``stress_curves.png`` (the
robustness curve of each policy per property) and ``stress_profile.png`` (the performance profile over
all perturbed episodes).
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aarb_env import plotting
from agents import protocol
from agents.evaluation.evaluate import evaluate_cell_task
from agents.evaluation.suite import Suite
from agents.io import write_atomic_bytes, write_atomic_text
from agents.pool import spawn_map
from agents.protocol import aggregates
from agents.protocol.tables import markdown_table


def _constant(value: float) -> dict:
    return {"distrib": "constant", "args": [value]}


@dataclass(frozen=True)
class Property:
    """One perturbed property: what it is, its nominal value and grid, and the env options of a value."""

    name: str
    label: str
    nominal: float
    grid: tuple[float, ...]
    keys: tuple[str, ...] = ()
    """The ``randomize`` keys the value is given to (a constant); none: ``option`` instead."""
    option: str | None = None
    """The env option the value is given to."""
    drivers: tuple[str, ...] = ("hands_off", "in_loop")
    fidelity: str | None = None
    """The fidelity it must run on (None: the suite's)."""

    def env(self, value: float) -> dict:
        if self.option is not None:
            return {self.option: value}
        return {"randomize": {key: _constant(value) for key in self.keys}}


PROPERTIES = (
    Property("mass", "sprung mass [x nominal]", 1.0, (0.8, 0.9, 1.1, 1.2), ("mass_scale",)),
    Property("speed", "speed [km/h]", 100.0, (60.0, 80.0, 120.0, 140.0), ("speed_kmh",)),
    Property("kc", "K&C gradients (bump steer and camber) [x nominal]", 1.0, (0.7, 0.85, 1.15, 1.3),
             ("bump_steer_scale", "bump_camber_scale")),
    Property("tyres", "tyre cornering stiffness [x nominal]", 1.0, (0.8, 0.9, 1.1, 1.2),
             ("cornering_stiffness_scale",)),
    Property("friction", "steering friction [N m]", 2.0, (1.0, 1.5, 2.5, 3.0), ("steering_friction_nm",)),
    Property("driver_delay", "driver reaction delay [s]", 0.2, (0.1, 0.3, 0.4, 0.5), ("driver_delay_s",),
             drivers=("in_loop",)),
    Property("sensor_noise", "sensor noise [fraction of nominal scale]", 0.0, (0.005, 0.01, 0.02),
             option="sensor_noise"),
    Property("actuator", "actuator bandwidth [Hz]", 10.0, (5.0, 7.5, 15.0, 20.0), ("actuator_bandwidth_hz",),
             fidelity="nonlinear"),
)
"""The one-at-a-time grid (nominal values: ``aarb_env.physics.vehicle`` and ``aarb_env.episode.config`` defaults)."""

JOINT = {"mass_scale": [0.8, 1.2], "speed_kmh": [60.0, 140.0], "bump_steer_scale": [0.7, 1.3],
         "bump_camber_scale": [0.7, 1.3], "cornering_stiffness_scale": [0.8, 1.2],
         "steering_friction_nm": [1.0, 3.0], "driver_delay_s": [0.1, 0.5]}
"""The random joint draw: every property of the grid at once, uniform over its range (one car per seed)."""

STRESS_SUITE = Suite(scenarios=("bump", "double_bump", "bank", "corner"), setups=("setup1",),
                     drivers=("hands_off", "in_loop"), fidelities=("full",), seeds=(0,),
                     policies=("passive", "lqr", "lqi", "hinf", "preview_lqr", "clairvoyant"), env={"preview_s": 1.0})
"""The default base: the thesis's scenarios, setup 1, both driver modes, on ``full`` (the linear model with
the unsprung masses: not the design model), every classical baseline with the 1 s road preview."""


def check_references(suite: Suite) -> None:
    """The scores need the passive car and the clairvoyant among the policies."""
    missing = [p for p in protocol.REFERENCES if p not in suite.policies]
    if missing:
        raise ValueError(f"the stress protocol scores against {list(protocol.REFERENCES)}: add {missing} to the "
                         f"policies (given: {list(suite.policies)})")


@dataclass(frozen=True)
class Perturbation:
    """One point of the protocol: a property at a value (``nominal``: the nominal car; ``joint``: random draws)."""

    name: str
    value: float | None
    env: dict
    drivers: tuple[str, ...]
    fidelity: str | None = None

    @property
    def label(self) -> str:
        if self.value is None:
            return self.name
        return f"{self.name}={self.value:g}"

    @property
    def key(self) -> str:
        """The label, with the fidelity where the point has its own."""
        return self.label + (f" ({self.fidelity})" if self.fidelity else "")


def perturbations(quick: bool = False, fidelities: tuple = ("full",)) -> list[Perturbation]:
    """The protocol's points: the nominal car (on each fidelity a property needs), each property at each
    value of its grid, and the joint draw."""
    linear = all(f != "nonlinear" for f in fidelities)
    out = [Perturbation("nominal", None, {}, ("hands_off", "in_loop"))]
    if linear and not quick:
        out.append(Perturbation("nominal", None, {}, ("hands_off", "in_loop"), "nonlinear"))
    for prop in PROPERTIES:
        fidelity = prop.fidelity if (prop.fidelity and linear) else None
        if fidelity and quick:
            continue  # the nonlinear floor is too slow for a smoke run
        grid = (prop.grid[0], prop.grid[-1]) if quick else prop.grid
        out += [Perturbation(prop.name, value, prop.env(value), prop.drivers, fidelity) for value in grid]
    out.append(Perturbation("joint", None, {"randomize": JOINT}, ("hands_off", "in_loop")))
    return out


def stress_suite(base: Suite, point: Perturbation, joint_seeds: int) -> Suite:
    """The suite of one point: the base suite's cells with the point's env options (and fidelity)."""
    drivers = tuple(d for d in base.drivers if d in point.drivers)
    env = {**base.env, **point.env}
    if "randomize" in base.env and "randomize" in point.env:
        env["randomize"] = {**base.env["randomize"], **point.env["randomize"]}
    seeds = tuple(range(joint_seeds)) if point.name == "joint" else base.seeds
    fidelities = (point.fidelity,) if point.fidelity else base.fidelities
    return dataclasses.replace(base, drivers=drivers, env=env, seeds=seeds, fidelities=fidelities)


def stress_task(args):
    """One cell of one point, in a worker: (the point's index, the cell's rows, seconds)."""
    point, suite, cell, specs = args
    rows, _, seconds = evaluate_cell_task((suite, cell, specs, None))
    return point, rows, seconds


def run(base: Suite, specs: list, quick: bool = False, workers: int = 1, joint_seeds: int | None = None,
        log=print) -> dict:
    """Every point's cells, in worker processes; the rows scored per point. Returns {"points": [...],
    "rows": scored rows with ``perturbation``, ``property`` and ``value``, "seconds": wall time}."""
    start = time.perf_counter()
    joint_seeds = joint_seeds or (2 if quick else 4)
    points = perturbations(quick, tuple(base.fidelities))
    tasks = []
    for i, point in enumerate(points):
        suite = stress_suite(base, point, joint_seeds)
        if suite.drivers:
            tasks += [(i, suite, cell, specs) for cell in suite.cells()]
    log(f"stress: {len(points)} points, {len(tasks)} cells, {len(specs)} policies")
    results = spawn_map(stress_task, tasks, workers)
    by_point: dict = {}
    for i, rows, _ in results:
        by_point.setdefault(i, []).extend(rows)
    scored = []
    for i, rows in sorted(by_point.items()):
        point = points[i]
        for row in protocol.score_rows(rows):
            scored.append({**row, "perturbation": point.key, "property": point.name, "value": point.value})
    return {"points": points, "rows": scored, "seconds": time.perf_counter() - start}


def _episode_scores(rows: list[dict], policy: str, key: str, driver: str) -> np.ndarray:
    """The scores of a policy's episodes at a point in one driver mode (a learned agent's: the mean over its
    training seeds)."""
    by_episode: dict = {}
    for row in rows:
        if (row["policy"] == policy and row["perturbation"] == key and row["driver"] == driver
                and row.get("score") is not None):
            by_episode.setdefault((*protocol.task_of(row), row["seed"]), []).append(row["score"])
    return np.array([np.mean(v) for v in by_episode.values()])


def _median_interval(scores: np.ndarray, reps: int = 2000) -> aggregates.Interval | None:
    if scores.size == 0:
        return None
    # each episode its own task: the tasks are resampled (a plain bootstrap of the episodes' median)
    return aggregates.stratified_bootstrap([[s] for s in scores], "median", reps=reps, seed=0, task_bootstrap=True)


def table(result: dict) -> dict:
    """{"policies": [...], "points": [{"label", "property", "value", "fidelity", "driver", "episodes",
    "scores": {policy: Interval or None}, "all": {policy: [score per episode]}}]}, per point and driver mode."""
    rows = result["rows"]
    policies = [p for p in dict.fromkeys(r["policy"] for r in rows) if p not in protocol.REFERENCES]
    drivers = [d for d in ("hands_off", "in_loop") if any(r["driver"] == d for r in rows)]
    points = []
    for driver in drivers:
        for point in result["points"]:
            if driver not in point.drivers:
                continue
            scores = {p: _episode_scores(rows, p, point.key, driver) for p in policies}
            points.append({"label": point.key, "property": point.name, "value": point.value,
                           "fidelity": point.fidelity, "driver": driver,
                           "episodes": max((s.size for s in scores.values()), default=0),
                           "scores": {p: _median_interval(s) for p, s in scores.items()},
                           "all": {p: s.tolist() for p, s in scores.items()}})
    return {"policies": policies, "drivers": drivers, "points": points}


def _interval(value) -> str:
    return "-" if value is None else f"{value.point:.2f} [{value.low:.2f}, {value.high:.2f}]"


def _nominal(summary: dict, driver: str, fidelity) -> dict | None:
    return next((p for p in summary["points"] if p["property"] == "nominal" and p["driver"] == driver
                 and p["fidelity"] == fidelity), None)


def _cells(cells: list[str]) -> list[str]:
    """The policy cells of a row; one empty cell where no policy but the references ran (as the tables always had)."""
    return cells or [""]


def markdown(result: dict, summary: dict) -> str:
    policies = summary["policies"]
    lines = ["# Stress protocol", "",
             "Every policy is designed on the nominal car and drives cars that are not it. Score per episode "
             "s = (J_passive - J) / (J_passive - J_floor) on the perturbed car (1: the clairvoyant, which knows "
             "the car; 0: passive; below 0: worse than passive). Each cell: the median over the episodes (the "
             "suite's scenarios; seeds where sensors or draws vary) with its 95 % bootstrap interval. "
             "Properties: " + "; ".join(f"`{p.name}` = {p.label}" for p in PROPERTIES)
             + f"; `joint` = every property at once, uniform over {JOINT}."]
    for driver in summary["drivers"]:
        rows = [[point["label"], str(point["episodes"]), *_cells([_interval(point["scores"][p]) for p in policies])]
                for point in summary["points"] if point["driver"] == driver]
        lines += ["", f"## Driver {driver}", "", *markdown_table(["perturbation", "episodes", *policies], rows)]
    lines += ["", "## Loss against the nominal car", "",
              "The median score at each property's worst value of its grid minus the nominal car's (same driver "
              "mode and fidelity): how much of its nominal gain a policy loses where the car is least like its "
              "design.", ""]
    rows = []
    for driver in summary["drivers"]:
        for prop in PROPERTIES:
            at = [p for p in summary["points"] if p["property"] == prop.name and p["driver"] == driver]
            if not at:
                continue
            base = _nominal(summary, driver, at[0]["fidelity"])
            cells = []
            for policy in policies:
                values = [(p["scores"][policy].point, p["value"]) for p in at if p["scores"][policy] is not None]
                if not values or base is None or base["scores"][policy] is None:
                    cells.append("-")
                    continue
                low, value = min(values)
                cells.append(f"{low - base['scores'][policy].point:+.2f} (at {value:g})")
            rows.append([driver, prop.name, *_cells(cells)])
    lines += markdown_table(["driver", "property", *policies], rows)
    lines += ["", f"Wall time: {result['seconds']:.0f} s.", "",
              "![robustness curves](stress_curves.png)", "", "![performance profile](stress_profile.png)", ""]
    return "\n".join(lines)


def curves_figure(summary: dict) -> bytes:
    """PNG: per driver mode and property, each policy's median score (and its interval) against the
    property's value, the nominal car's score at the nominal value."""
    policies = summary["policies"]
    panels = [(d, prop) for d in summary["drivers"] for prop in PROPERTIES
              if any(q["property"] == prop.name and q["driver"] == d for q in summary["points"])]
    figure, axes = plotting.grid(len(panels), width_in=4.2, height_in=3.3, max_cols=4)
    for ax, (driver, prop) in zip(axes, panels):
        at = [p for p in summary["points"] if p["property"] == prop.name and p["driver"] == driver]
        base = _nominal(summary, driver, at[0]["fidelity"])
        for i, policy in enumerate(policies):
            points = [(p["value"], p["scores"][policy]) for p in at if p["scores"][policy] is not None]
            if base is not None and base["scores"][policy] is not None:
                points.append((prop.nominal, base["scores"][policy]))
            if not points:
                continue
            points.sort(key=lambda item: item[0])
            x = [v for v, _ in points]
            ax.plot(x, [s.point for _, s in points], marker="o", markersize=3, color=f"C{i % 10}", label=policy)
            ax.fill_between(x, [s.low for _, s in points], [s.high for _, s in points], color=f"C{i % 10}",
                            alpha=0.12, linewidth=0)
        ax.axvline(prop.nominal, color="0.6", linewidth=0.8, linestyle=":")
        ax.axhline(0.0, color="0.45", linewidth=0.8, linestyle="--")
        ax.set_ylim(max(-1.5, ax.get_ylim()[0]), 1.1)
        ax.set_title(f"{driver}: {prop.name}" + (f" ({at[0]['fidelity']})" if at[0]["fidelity"] else ""),
                     fontsize=9)
        ax.set_xlabel(prop.label, fontsize=8)
        ax.set_ylabel("median score", fontsize=8)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    if labels:
        figure.legend(handles, labels, loc="upper center", ncol=min(8, len(labels)), fontsize=8, frameon=False)
    figure.tight_layout(rect=(0, 0, 1, 0.95 if labels else 1))
    return plotting.png_bytes(figure)


def profile_figure(result: dict) -> bytes:
    """PNG: the performance profile over every perturbed episode (each episode at each point its own task)."""
    rows = [{**r, "scenario": f"{r['scenario']}@{r['perturbation']}"} for r in result["rows"]
            if r["perturbation"] != "nominal"]
    return protocol.profile_figure(protocol.profiles(rows))


def write(out_dir: Path, result: dict) -> Path:
    """stress.md, stress.json and the two figures, each written atomically."""
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = table(result)
    write_atomic_bytes(out_dir / "stress_curves.png", curves_figure(summary))
    write_atomic_bytes(out_dir / "stress_profile.png", profile_figure(result))
    document = protocol.jsonable({
        "seconds": result["seconds"], "points": [dataclasses.asdict(p) for p in result["points"]],
        "summary": [{**p, "scores": {k: (None if v is None else v.to_dict()) for k, v in p["scores"].items()}}
                    for p in summary["points"]],
        "rows": result["rows"]})
    write_atomic_bytes(out_dir / "stress.json", json.dumps(document, indent=1).encode())
    report = out_dir / "stress.md"
    write_atomic_text(report, markdown(result, summary))
    return report
