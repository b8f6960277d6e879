"""Aggregate statistics of the evaluation protocol, after Agarwal et al., "Deep Reinforcement Learning at the
Edge of the Statistical Precipice", NeurIPS 2021: the interquartile mean and its companions, stratified
bootstrap confidence intervals, the probability of improvement and the run-score performance profile.

The scores of one policy are a list of 1-D arrays, one per task (one evaluation cell); the entries of a task
are its independent runs (training seeds for learned agents, evaluation seeds for baselines). Scores are
normalised: 0 is the passive car, 1 the clairvoyant optimum (see ``normalised_score``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


def normalised_score(cost, passive_cost, floor_cost):
    """``(passive - cost) / (passive - floor)``: 0 at the passive cost, 1 at the floor (broadcasting numpy).
    Check ``gap_ok`` first: a gap of zero divides by zero."""
    score = (np.asarray(passive_cost, float) - cost) / (np.asarray(passive_cost, float) - floor_cost)
    return float(score) if np.ndim(score) == 0 else score


MIN_GAP_RATIO = 1.3
"""A gap is normalised only where the passive car costs at least this many times the floor (a smaller gap
would amplify noise: the report's discrimination criterion)."""


def gap_ok(passive_cost, floor_cost, min_ratio=MIN_GAP_RATIO):
    """True where the gap is big enough to normalise: both finite, floor > 0, passive >= min_ratio * floor."""
    passive, floor = np.asarray(passive_cost, float), np.asarray(floor_cost, float)
    ok = np.isfinite(passive) & np.isfinite(floor) & (floor > 0) & (passive >= min_ratio * floor)
    return bool(ok) if ok.ndim == 0 else ok


def _flat(values) -> np.ndarray:
    """The values as a flat float array, refusing an empty one and non-finite entries."""
    x = np.asarray(values, dtype=float).ravel()
    if x.size == 0:
        raise ValueError("values is empty: need at least one score")
    if not np.isfinite(x).all():
        i = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ValueError(f"values[{i}] is {x[i]}: scores must be finite")
    return x


def iqm(values) -> float:
    """The interquartile mean of all values: the mean after trimming 25 % at each end. It is
    ``scipy.stats.trim_mean(x, 0.25)`` in the same steps, without scipy's ~0.2 ms of overhead a call."""
    x = _flat(values)
    cut = int(0.25 * x.size)
    return float(np.partition(x, (cut, x.size - cut - 1))[cut:x.size - cut].mean())


def median(values) -> float:
    """The median of all values."""
    return float(np.median(_flat(values)))


def mean(values) -> float:
    """The mean of all values."""
    return float(np.mean(_flat(values)))


def optimality_gap(values, target=1.0) -> float:
    """The mean shortfall from ``target``: ``mean(target - min(x, target))``; scores above it count 0."""
    return float(np.mean(target - np.minimum(_flat(values), target)))


STATISTICS = {"iqm": iqm, "median": median, "mean": mean, "optimality_gap": optimality_gap}


@dataclass(frozen=True)
class Interval:
    """A point estimate and its confidence interval [low, high]."""

    point: float
    low: float
    high: float

    def __str__(self) -> str:
        return f"{self.point:.3g} [{self.low:.3g}, {self.high:.3g}]"

    def to_dict(self) -> dict[str, float]:
        """``{"point": ..., "low": ..., "high": ...}``."""
        return asdict(self)


def _check_tasks(tasks, name="tasks") -> list[np.ndarray]:
    """The tasks as a list of 1-D float arrays, each non-empty and finite."""
    if len(tasks) == 0:
        raise ValueError(f"{name} is empty: need at least one task (a list of 1-D score arrays)")
    checked = []
    for t, task in enumerate(tasks):
        x = np.asarray(task, dtype=float)
        if x.ndim != 1:
            raise ValueError(f"{name}[{t}] has shape {x.shape}: each task must be a 1-D array of run scores")
        if x.size == 0:
            raise ValueError(f"{name}[{t}] is empty: each task needs at least one run")
        if not np.isfinite(x).all():
            i = int(np.flatnonzero(~np.isfinite(x))[0])
            raise ValueError(f"{name}[{t}][{i}] is {x[i]}: scores must be finite")
        checked.append(x)
    return checked


def _check_bootstrap(reps, confidence) -> None:
    """Refuse reps that are not an int >= 1 and a confidence outside (0, 1)."""
    if isinstance(reps, bool) or not isinstance(reps, (int, np.integer)) or reps < 1:
        raise ValueError(f"reps={reps!r}: need an int >= 1")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence={confidence!r}: must be in (0, 1), e.g. 0.95")


def _percentiles(boot, confidence):
    """The lower and upper percentile-interval bounds of bootstrap replicates (along axis 0)."""
    return np.percentile(boot, [50 * (1 - confidence), 50 * (1 + confidence)], axis=0)


def _resample(tasks, reps, rng) -> np.ndarray:
    """A (reps, total runs) array: each row resamples each task's runs with replacement, concatenated."""
    return np.concatenate([x[rng.integers(0, x.size, size=(reps, x.size))] for x in tasks], axis=1)


def stratified_bootstrap(tasks, statistic, reps=2000, confidence=0.95, seed=0) -> Interval:
    """The statistic of all runs of all tasks, with a stratified-bootstrap percentile interval."""
    tasks = _check_tasks(tasks)
    _check_bootstrap(reps, confidence)
    samples = _resample(tasks, reps, np.random.default_rng(seed))
    boot = np.array([statistic(row) for row in samples])
    low, high = _percentiles(boot, confidence)
    return Interval(float(statistic(np.concatenate(tasks))), float(low), float(high))


def aggregate(tasks, reps=2000, confidence=0.95, seed=0) -> dict[str, Interval]:
    """``{name: Interval}`` for every statistic in STATISTICS (the same resamples for each, given the seed)."""
    return {name: stratified_bootstrap(tasks, f, reps, confidence, seed) for name, f in STATISTICS.items()}


def probability_of_improvement(x_tasks, y_tasks, reps=2000, confidence=0.95, seed=0) -> Interval:
    """P(X > Y) of paired scores: the mean over tasks of the fraction of pairs with x > y (ties count 0.5),
    with a stratified paired-bootstrap interval (pair indices resampled within each task)."""
    x_tasks, y_tasks = _check_tasks(x_tasks, "x_tasks"), _check_tasks(y_tasks, "y_tasks")
    _check_bootstrap(reps, confidence)
    if len(x_tasks) != len(y_tasks):
        raise ValueError(f"x_tasks has {len(x_tasks)} tasks but y_tasks has {len(y_tasks)}: they must be paired")
    for t, (x, y) in enumerate(zip(x_tasks, y_tasks)):
        if x.size != y.size:
            raise ValueError(f"task {t}: x has {x.size} runs but y has {y.size}: paired tasks need equal lengths")
    wins = [(x > y) + 0.5 * (x == y) for x, y in zip(x_tasks, y_tasks)]
    rng = np.random.default_rng(seed)
    boot = np.mean([w[rng.integers(0, w.size, size=(reps, w.size))].mean(axis=1) for w in wins], axis=0)
    low, high = _percentiles(boot, confidence)
    return Interval(float(np.mean([w.mean() for w in wins])), float(low), float(high))


def performance_profile(tasks, taus, reps=2000, confidence=0.95, seed=0):
    """``(fraction, low, high)`` arrays over taus: the fraction of all runs of all tasks scoring > tau (the
    run-score distribution), with stratified-bootstrap percentile bands."""
    tasks = _check_tasks(tasks)
    _check_bootstrap(reps, confidence)
    taus = np.asarray(taus, dtype=float)
    if taus.ndim != 1 or taus.size == 0 or np.isnan(taus).any():
        raise ValueError(f"taus={taus!r}: need a non-empty 1-D array of thresholds without NaN")
    samples = _resample(tasks, reps, np.random.default_rng(seed))
    boot = np.stack([(samples > tau).mean(axis=1) for tau in taus], axis=1)
    low, high = _percentiles(boot, confidence)
    fraction = np.array([(np.concatenate(tasks) > tau).mean() for tau in taus])
    return fraction, low, high
