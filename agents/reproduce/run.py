"""The entry points: ``reproduce`` (every row, check and figure into an output directory) and ``main_args``, the
``aarb reproduce`` command of ``agents.cli``."""

from __future__ import annotations

import json
import os
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path

from threadpoolctl import threadpool_limits

from aarb_env.physics.fidelities import FIDELITIES
from agents.io import exclusive, write_atomic_bytes
from agents.reproduce.checks import friction_checks
from agents.reproduce.kc_rows import corner_constant_torque_row, fig44_rows, kc_rows
from agents.reproduce.plant_rows import a1_rows, dc_rows, norm_rows, stability_rows, understeer_row
from agents.reproduce.report import Reproduction, contradicted_group, json_default, markdown, plot_case, plot_fig44
from agents.reproduce.runs import CASE_KEYS, CASES, DEFAULT_FIDELITY, Runs, constant_torque_runs, run_case
from agents.reproduce.scenario_rows import CASE_ROWS


class ReproduceError(ValueError):
    """Bad input to ``aarb reproduce`` (names the value and what is allowed)."""


def prepare_out_dir(out_dir: str | os.PathLike) -> Path:
    """Create ``out_dir`` (parents too) and check that it can be written; ReproduceError if not."""
    path = Path(out_dir)
    if path.exists() and not path.is_dir():
        raise ReproduceError(f"--out-dir {str(path)!r} exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-"):
            pass
    except OSError as error:
        raise ReproduceError(f"--out-dir {str(path)!r} is not writable: {error.strerror or error}") from None
    return path


def earlier_verdicts(path: str | os.PathLike) -> dict[tuple[str, str], str]:
    """Verdict by (section, claim) of an earlier run's reproduction.json; ReproduceError naming the file if it is
    not one."""
    try:
        rows = json.loads(Path(path).read_text())["rows"]
        return {(str(r["section"]), str(r["claim"])): str(r["verdict"]) for r in rows}
    except OSError as error:
        raise ReproduceError(f"--compare {str(path)!r} cannot be read: {error.strerror or error}") from None
    except (ValueError, KeyError, TypeError):
        raise ReproduceError(f"--compare {str(path)!r} is not a reproduction.json (rows with claim and verdict "
                             "expected)") from None


def reproduce(out_dir: str | os.PathLike, cases: tuple[str, ...] = CASE_KEYS, fidelity: str = DEFAULT_FIDELITY,
              figures: bool = True, progress: Callable[[str], None] | None = None,
              compare: str | os.PathLike | None = None) -> Path:
    """Run every claim and write reproduction.md (+ .json, + figures) into ``out_dir``; returns the .md path.
    ``compare``: an earlier run's reproduction.json, whose verdicts the table shows beside ours."""
    before = None if compare is None else earlier_verdicts(compare)
    if fidelity not in FIDELITIES:
        raise ReproduceError(f"fidelity {fidelity!r} is not allowed; allowed: {list(FIDELITIES)}")
    unknown = [c for c in cases if c not in CASE_KEYS]
    if unknown:
        raise ReproduceError(f"unknown case(s) {unknown}; allowed: {list(CASE_KEYS)}")
    out = prepare_out_dir(out_dir)
    with threadpool_limits(limits=1):  # small matrices: BLAS threads only contend (40 s -> 32 s on 2 cores)
        rep = run_all(out, cases, fidelity, figures, progress or (lambda message: None))
    if before is not None:
        rep = replace(rep, before=before, before_label=str(compare))
    path = out / "reproduction.md"
    write_atomic_bytes(path, markdown(rep).encode())
    payload = {"fidelity": fidelity, "cases": list(cases), "wall_time_s": rep.wall_time_s, "figures": list(rep.figures),
               "rows": [asdict(r) | dict(zip(("group", "cause"), contradicted_group(r))) for r in rep.rows],
               "checks": [asdict(c) for c in rep.checks]}
    write_atomic_bytes(out / "reproduction.json", json.dumps(payload, indent=1, default=json_default).encode())
    return path


def run_all(out: Path, cases: tuple[str, ...], fidelity: str, figures: bool,
            say: Callable[[str], None]) -> Reproduction:
    """Every row and check; the figures go to ``out``."""
    start = time.perf_counter()
    say("plant (chapter 2, 3.2)")
    rows = a1_rows() + stability_rows() + norm_rows() + dc_rows() + [understeer_row()]
    say("K&C (4.4)")
    rows += kc_rows()
    say("fig. 4.4 (4.3)")
    constant = constant_torque_runs(fidelity)
    nonlinear = constant if fidelity == "nonlinear" else constant_torque_runs("nonlinear")
    rows += fig44_rows(constant, fidelity, nonlinear) + [corner_constant_torque_row(fidelity)]
    written = [str(plot_fig44(constant, out / "fig4_4ef.png", fidelity))] if figures else []
    hands_off: dict[str, Runs] = {}
    for case in (c for c in CASES if c.section in cases):
        say(f"{case.section} {case.title}")
        runs = run_case(case, fidelity)
        rows += CASE_ROWS[case.section](runs, case, fidelity)
        if case.driver == "hands_off":
            hands_off[case.section] = runs
        if figures:
            name = f"ch{case.section.replace('.', '_')}_{case.scenario}_{case.driver}.png"
            written.append(str(plot_case(case, runs, out / name, fidelity)))
    say("model checks (rack friction, against the nonlinear fidelity)")
    checks = friction_checks(fidelity, constant, nonlinear, hands_off)
    return Reproduction(tuple(rows), tuple(written), fidelity, tuple(cases), time.perf_counter() - start, tuple(checks))


def main_args(args) -> int:
    """The ``aarb reproduce`` command (``agents.cli``)."""
    out_dir = args.out_dir or str(Path("runs") / f"reproduce-{time.strftime('%Y%m%d-%H%M%S')}")
    with exclusive(out_dir, "aarb reproduce"):
        path = reproduce(out_dir, tuple(args.cases or CASE_KEYS), args.fidelity, figures=not args.no_figures,
                         progress=lambda message: print(f"aarb reproduce: {message}", flush=True),
                         compare=args.compare)
    print(path.read_text())
    print(f"report: {path}")
    return 0
