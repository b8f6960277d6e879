"""``aarb reproduce``: every quantitative claim of the thesis's chapters 2, 4 and 5, recomputed on our model.

Thesis: A. B. Birur Satish, "Steering Effects of Active Suspensions", Master's thesis 2019:98, Chalmers
University of Technology; line numbers cite its OCR'd text (``THESIS_TEXT``). Every "ours" value is computed by
the run; the thesis's values are its printed numbers or words. The room owns the rows, one per claim, by chapter
(``plant_rows``: ch. 2 and 3.2; ``kc_rows``: ch. 4; ``scenario_rows``: ch. 5), the simulation runs they share
(``runs``), the row record and its verdicts (``checks``), the report (``report``: reproduction.md,
reproduction.json, the figures) and the entry points (``run``)."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "checks": ["CONTRADICTED", "Check", "NOT_COMPARABLE", "REPRODUCED", "Row", "THESIS_TEXT", "VERDICTS"],
    "report": ["Reproduction"],
    "run": ["ReproduceError", "main_args", "reproduce"],
    "runs": ["CASES", "CASE_KEYS", "Case", "DEFAULT_FIDELITY"],
})
