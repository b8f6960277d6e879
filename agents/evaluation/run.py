"""An evaluation from the suite to its report, the one path of ``aarb eval`` and of the benchmark: evaluate every cell
(``agents.evaluation.evaluate``, its cache in ``<out_dir>/cells``), score the rows against the references, write
results.csv/json, submission.json (``agents.protocol.submission``: what ``aarb leaderboard`` merges) and report.md
(``agents.protocol``)."""

from __future__ import annotations

import time
from pathlib import Path

from agents.evaluation.evaluate import evaluate
from agents.io import exclusive
from agents.protocol.report import write_report
from agents.protocol.results import write_results
from agents.protocol.scores import score_rows
from agents.protocol.splits import write_manifests
from agents.protocol.submission import write_submission


def write_evaluation(out_dir: Path, suite, specs: list, rows: list[dict], series: dict, meta: dict,
                     **report_options) -> tuple[Path, list[dict]]:
    """Score ``rows`` and write results.csv/json (with ``meta``), submission.json (every policy of ``specs`` but the
    references, with the split hashes ``meta["splits"]``) and report.md (``report_options``: title, preamble,
    histories of ``agents.protocol.report.write_report``); returns the report's path and the scored rows."""
    rows = score_rows(rows)
    write_results(out_dir, suite, specs, rows, series, meta=meta)
    write_submission(out_dir, suite, specs, rows, meta.get("splits", {}))
    return write_report(out_dir, rows, series, suite, **report_options), rows


def run_eval(suite, specs: list, out_dir: Path, workers: int = 1, log=print) -> tuple[Path, list[dict]]:
    """Evaluate ``specs`` on every cell of ``suite`` into ``out_dir`` (an interrupted run continues from its cell
    cache) and write its splits, results and report; returns the report's path and the scored rows."""
    start = time.perf_counter()
    with exclusive(out_dir, "aarb eval"):
        rows, series = evaluate(suite, specs, workers=workers, log=log, cache_dir=Path(out_dir) / "cells")
        manifests = suite.manifests()
        write_manifests(out_dir, manifests)
        meta = {"wall_time_s": time.perf_counter() - start,
                "splits": {n: m["sha256"] for n, m in manifests.items()}}
        return write_evaluation(out_dir, suite, specs, rows, series, meta)
