"""Aggregate statistics of the evaluation protocol, after Agarwal et al., "Deep Reinforcement Learning at the
Edge of the Statistical Precipice", NeurIPS 2021, and its library rliable (``metrics.py``, ``library.py``): the
interquartile mean and its companions, stratified bootstrap confidence intervals (over runs, and over tasks and runs),
the probability of improvement and the run-score performance profile.

The scores of one policy are a list of arrays, one per task (one evaluation cell): a task's rows are its independent
runs (training seeds for learned agents, evaluation seeds for baselines), its columns the episodes of a run (a
learned agent's evaluation seeds; one for a baseline); a 1-D task is one episode a run. The unit of every statistic
is the episode, each task weighing the same whatever its number of runs and episodes (``runs_matrix``), as the
columns of rliable's runs x tasks matrix do; the bootstrap resamples runs, the independent unit, with their episodes.
Scores are normalised: 0 is the passive car, 1 the clairvoyant optimum (``normalised_score``, ``log_gap_score``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np


def normalised_score(cost, passive_cost, floor_cost):
    """``(passive - cost) / (passive - floor)``: 0 at the passive cost, 1 at the floor (broadcasting numpy).
    Check ``gap_ok`` first: a gap of zero divides by zero."""
    score = (np.asarray(passive_cost, float) - cost) / (np.asarray(passive_cost, float) - floor_cost)
    return float(score) if np.ndim(score) == 0 else score


def log_gap_score(cost, passive_cost, floor_cost):
    """``1 - log(cost / floor) / log(passive / floor)``: 0 at the passive cost, 1 at the floor, and a decade of cost
    weighs the same at every distance from the floor (a hands-off cell's passive car costs 1e3-1e4 times the floor,
    an in-loop one's about 2 times: on the linear score a policy 3000 times the floor still scores 0.92 there). Check
    ``gap_ok`` first; cost must be positive."""
    cost, passive, floor = (np.asarray(v, float) for v in (cost, passive_cost, floor_cost))
    score = 1.0 - np.log(cost / floor) / np.log(passive / floor)
    return float(score) if np.ndim(score) == 0 else score


SCORES = ("score", "log_score")
"""The two normalised scores of an episode: linear (``normalised_score``) and log-gap (``log_gap_score``)."""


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
    """The tasks as a list of 2-D float arrays (runs, episodes per run), each non-empty and finite; a 1-D task is
    one episode a run."""
    if len(tasks) == 0:
        raise ValueError(f"{name} is empty: need at least one task (a list of score arrays)")
    checked = []
    for t, task in enumerate(tasks):
        x = np.asarray(task, dtype=float)
        if x.ndim not in (1, 2):
            raise ValueError(f"{name}[{t}] has shape {x.shape}: each task must be a 1-D array of run scores or a "
                             "2-D array (runs, episodes per run)")
        if x.size == 0:
            raise ValueError(f"{name}[{t}] is empty: each task needs at least one run")
        if not np.isfinite(x).all():
            i = int(np.flatnonzero(~np.isfinite(x.ravel()))[0])
            raise ValueError(f"{name}[{t}][{i}] is {x.ravel()[i]}: scores must be finite")
        checked.append(x[:, None] if x.ndim == 1 else x)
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


MAX_RUNS_PER_TASK = 1000
"""The most runs a task may be repeated to when the run counts differ (their least common multiple)."""


def runs_matrix(tasks) -> np.ndarray:
    """The (tasks, L) matrix of rliable's runs x tasks (transposed): each task's episodes repeated to L, the least
    common multiple of the tasks' episode counts, so that every task weighs the same in a pooled statistic whatever its
    number of runs and episodes (a classical policy's 3 evaluation seeds on a thesis cell and 1 on a held-out episode,
    a learned agent's 3 training seeds x 3 evaluation seeds and 3 x 1); on tasks of equal size it is the tasks stacked.
    A task is a 1-D array of runs or a 2-D array (runs, episodes per run)."""
    tasks = _check_tasks(tasks)
    size = _common_size(tasks)
    return np.stack([np.repeat(x.ravel(), size // x.size) for x in tasks])


def _common_size(tasks) -> int:
    size = math.lcm(*(x.size for x in tasks))
    if size > MAX_RUNS_PER_TASK:
        raise ValueError(f"episode counts {sorted({x.size for x in tasks})}: their least common multiple {size} "
                         f"exceeds {MAX_RUNS_PER_TASK}; give the tasks counts with a smaller common multiple")
    return size


def _iqm_rows(m: np.ndarray) -> np.ndarray:
    """The IQM of each replicate's pooled runs, m (reps, tasks, L) -> (reps,): the mean of the middle half of the
    probability mass, each value weighted by how much of its 1/n lies inside [0.25, 0.75]. It is rliable's
    ``trim_mean(x, 0.25)`` where n is a multiple of 4, and it does not move when every value is repeated k times
    (scipy's drops int(n / 4) whole values at each end, so it does)."""
    flat = np.sort(m.reshape(m.shape[0], -1), axis=1)
    n = flat.shape[1]
    edges = np.arange(n + 1) / n
    inside = np.clip(np.minimum(edges[1:], 0.75) - np.maximum(edges[:-1], 0.25), 0.0, None)
    return flat @ (inside / 0.5)


STATISTICS = {
    "iqm": _iqm_rows,
    "median": lambda m: np.median(m.mean(axis=2), axis=1),
    "mean": lambda m: m.mean(axis=(1, 2)),
    "optimality_gap": lambda m: (1.0 - np.minimum(m, 1.0)).mean(axis=(1, 2)),
}
"""rliable's aggregates (``metrics.aggregate_iqm``, ``_median``, ``_mean``, ``_optimality_gap``) of a (reps, tasks, L)
array of equal-weight runs (``runs_matrix``), one value per replicate: the IQM and the optimality gap (target 1) over
all runs, the median and the mean over the per-task means."""


def aggregate_statistic(tasks, statistic: str) -> float:
    """One of ``STATISTICS`` over tasks (1-D arrays of run scores), each task weighing the same."""
    return float(_statistic(statistic)(runs_matrix(tasks)[None])[0])


def _statistic(name):
    if name not in STATISTICS:
        raise ValueError(f"statistic {name!r} is not known; allowed: {sorted(STATISTICS)}")
    return STATISTICS[name]


def _replicates(tasks, reps: int, rng, task_bootstrap: bool) -> np.ndarray:
    """(reps, tasks, L) bootstrap replicates of ``runs_matrix(tasks)``: each task's runs (the rows: its independent
    units, their episodes together) drawn with replacement, as many as it has, then repeated to L; with
    ``task_bootstrap`` the tasks are drawn with replacement first."""
    units = np.array([x.shape[0] for x in tasks])
    episodes = np.array([x.shape[1] for x in tasks])
    size = _common_size(tasks)
    padded = np.zeros((len(tasks), units.max(), episodes.max()))
    for t, x in enumerate(tasks):
        padded[t, :x.shape[0], :x.shape[1]] = x
    chosen = (rng.integers(0, len(tasks), size=(reps, len(tasks))) if task_bootstrap
              else np.broadcast_to(np.arange(len(tasks)), (reps, len(tasks))))
    u, e = units[chosen], episodes[chosen]  # (reps, tasks): the drawn task's runs and episodes per run
    draws = np.floor(rng.random((reps, len(tasks), units.max())) * u[..., None]).astype(int)
    flat = np.arange(size)[None, None, :] // (size // (u * e))[..., None]  # position k of L -> its entry k // (L/n)
    run = np.take_along_axis(draws, flat // e[..., None], axis=2)
    return padded[chosen[..., None], run, flat % e[..., None]]


def stratified_bootstrap(tasks, statistic: str = "iqm", reps=2000, confidence=0.95, seed=0,
                         task_bootstrap: bool = False) -> Interval:
    """One of ``STATISTICS`` over equal-weight tasks with a percentile interval of ``reps`` bootstrap replicates:
    the runs resampled within each task (rliable's ``StratifiedBootstrap``), and with ``task_bootstrap`` the tasks
    too (its ``task_bootstrap=True``), so that the interval also holds the spread between tasks."""
    tasks = _check_tasks(tasks)
    _check_bootstrap(reps, confidence)
    f = _statistic(statistic)
    boot = f(_replicates(tasks, reps, np.random.default_rng(seed), task_bootstrap))
    low, high = _percentiles(boot, confidence)
    return Interval(aggregate_statistic(tasks, statistic), float(low), float(high))


def aggregate(tasks, reps=2000, confidence=0.95, seed=0, task_bootstrap: bool = True) -> dict[str, Interval]:
    """``{name: Interval}`` for every statistic in STATISTICS, from the same replicates (given the seed)."""
    tasks = _check_tasks(tasks)
    _check_bootstrap(reps, confidence)
    replicates = _replicates(tasks, reps, np.random.default_rng(seed), task_bootstrap)
    out = {}
    for name, f in STATISTICS.items():
        low, high = _percentiles(f(replicates), confidence)
        out[name] = Interval(aggregate_statistic(tasks, name), float(low), float(high))
    return out


def _check_pairs(x_tasks, y_tasks) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per task, (unit labels, x, y) of its pairs in one order: refuse tasks whose keys are not the same pairs."""
    if len(x_tasks) == 0:
        raise ValueError("x_tasks is empty: need at least one task of paired scores")
    if len(x_tasks) != len(y_tasks):
        raise ValueError(f"x_tasks has {len(x_tasks)} tasks but y_tasks has {len(y_tasks)}: they must be paired")
    out = []
    for t, (x, y) in enumerate(zip(x_tasks, y_tasks, strict=True)):
        if not isinstance(x, dict) or not isinstance(y, dict):
            raise ValueError(f"task {t}: x and y must be dicts {{(unit, episode): score}} with the same keys, so that "
                             f"the pairing is explicit; got {type(x).__name__} and {type(y).__name__}")
        if set(x) != set(y):
            missing = sorted(set(x) ^ set(y), key=repr)[0]
            raise ValueError(f"task {t}: pair {missing!r} is in only one of x and y: the scores are not paired")
        if not x:
            raise ValueError(f"task {t}: no pair")
        keys = sorted(x, key=repr)
        xs, ys = np.array([x[k] for k in keys], float), np.array([y[k] for k in keys], float)
        if not (np.isfinite(xs).all() and np.isfinite(ys).all()):
            raise ValueError(f"task {t}: scores must be finite")
        out.append((np.array([repr(k[0]) for k in keys]), xs, ys))
    return out


def _unit_bootstrap(per_pair, units, reps, confidence, seed, task_bootstrap) -> Interval:
    """The mean over tasks of each task's mean per-pair value, with a percentile interval resampling each task's
    independent units (a unit's pairs go together) and, with ``task_bootstrap``, the tasks."""
    rng = np.random.default_rng(seed)
    groups = []
    for values, labels in zip(per_pair, units, strict=True):
        names = list(dict.fromkeys(labels.tolist()))
        sums = np.array([values[labels == u].sum() for u in names])
        counts = np.array([(labels == u).sum() for u in names], float)
        groups.append((sums, counts))
    task_boot = np.empty((reps, len(groups)))
    for t, (sums, counts) in enumerate(groups):
        pick = rng.integers(0, sums.size, size=(reps, sums.size))
        task_boot[:, t] = sums[pick].sum(axis=1) / counts[pick].sum(axis=1)
    if task_bootstrap:
        task_boot = np.take_along_axis(task_boot, rng.integers(0, len(groups), size=(reps, len(groups))), axis=1)
    low, high = _percentiles(task_boot.mean(axis=1), confidence)
    point = np.mean([s.sum() / c.sum() for s, c in groups])
    return Interval(float(point), float(low), float(high))


def probability_of_improvement(x_tasks, y_tasks, reps=2000, confidence=0.95, seed=0,
                               task_bootstrap: bool = True) -> Interval:
    """P(X > Y) of paired scores: the mean over tasks of the fraction of pairs with x > y (ties count 0.5).

    Each task is a pair of dicts ``{(unit, episode): score}`` with the same keys (anything else is refused): the
    unit is what is independent - a learned agent's training seed, a classical policy's evaluation seed - and the
    interval resamples units within each task (their pairs together), and with ``task_bootstrap`` the tasks."""
    _check_bootstrap(reps, confidence)
    checked = _check_pairs(x_tasks, y_tasks)
    wins = [(x > y) + 0.5 * (x == y) for _, x, y in checked]
    return _unit_bootstrap(wins, [u for u, _, _ in checked], reps, confidence, seed, task_bootstrap)


def paired_difference(x_tasks, y_tasks, reps=2000, confidence=0.95, seed=0, task_bootstrap: bool = True) -> Interval:
    """The mean over tasks of the mean paired difference x - y, resampled as ``probability_of_improvement``."""
    _check_bootstrap(reps, confidence)
    checked = _check_pairs(x_tasks, y_tasks)
    return _unit_bootstrap([x - y for _, x, y in checked], [u for u, _, _ in checked], reps, confidence, seed,
                           task_bootstrap)


def performance_profile(tasks, taus, reps=2000, confidence=0.95, seed=0, task_bootstrap: bool = False):
    """``(fraction, low, high)`` arrays over taus: the fraction of the equal-weight runs of all tasks scoring > tau
    (the run-score distribution; ``runs_matrix``), with stratified-bootstrap percentile bands."""
    tasks = _check_tasks(tasks)
    _check_bootstrap(reps, confidence)
    taus = np.asarray(taus, dtype=float)
    if taus.ndim != 1 or taus.size == 0 or np.isnan(taus).any():
        raise ValueError(f"taus={taus!r}: need a non-empty 1-D array of thresholds without NaN")
    replicates = _replicates(tasks, reps, np.random.default_rng(seed), task_bootstrap).reshape(reps, -1)
    boot = np.stack([(replicates > tau).mean(axis=1) for tau in taus], axis=1)
    low, high = _percentiles(boot, confidence)
    pooled = runs_matrix(tasks).ravel()
    fraction = np.array([(pooled > tau).mean() for tau in taus])
    return fraction, low, high
