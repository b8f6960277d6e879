"""The evaluation statistics (agents/protocol/aggregates.py, after Agarwal et al. 2021) against hand-computed cases,
rliable's definitions on a rectangular matrix, equal task weights, the coverage of the intervals (runs, tasks and
runs, the probability of improvement by its independent unit), the log-gap score, and the errors on bad input."""

import numpy as np
import pytest
from scipy.stats import trim_mean

from agents.protocol.aggregates import (
    STATISTICS,
    Interval,
    aggregate,
    aggregate_statistic,
    gap_ok,
    iqm,
    log_gap_score,
    mean,
    median,
    normalised_score,
    optimality_gap,
    paired_difference,
    performance_profile,
    probability_of_improvement,
    runs_matrix,
    stratified_bootstrap,
)


def test_iqm_hand_cases():
    assert iqm(np.arange(1, 9)) == pytest.approx(4.5)
    assert iqm([-1e9, 1, 2, 3, 4, 5, 6, 1e9]) == pytest.approx(3.5)  # 2 of 8 cut at each end: mean of 2..5
    assert iqm([100.0, 3, 1, 2, 4, -50, 5, 6, 7, 8, -1e6, 1e6]) == pytest.approx(4.5)  # 3 of 12 cut: 3..6
    assert iqm(np.arange(10)) == pytest.approx(4.5)  # int(2.5) = 2 of 10 cut at each end: mean of 2..7
    assert iqm([[1, 2], [3, 4]]) == pytest.approx(2.5)  # flattened
    assert iqm([7.0]) == 7.0


def test_iqm_is_scipy_trim_mean():
    rng = np.random.default_rng(0)
    for n in (1, 2, 3, 4, 5, 7, 10, 101, 1000):
        x = rng.standard_cauchy(n)
        assert iqm(x) == pytest.approx(trim_mean(x, 0.25), rel=1e-12, abs=1e-12)


def test_median_mean_optimality_gap_hand_cases():
    assert median([3, 1, 2]) == 2.0 and median([4, 1, 2, 3]) == 2.5
    assert mean([1, 2, 6]) == 3.0 and mean([[1, 2], [3, 6]]) == 3.0
    assert optimality_gap([0.5, 1.2]) == pytest.approx(0.25)
    assert optimality_gap([0.5, 1.2], target=2.0) == pytest.approx((1.5 + 0.8) / 2)
    assert optimality_gap([-1.0, 1.0]) == pytest.approx(1.0)
    assert set(STATISTICS) == {"iqm", "median", "mean", "optimality_gap"}


def test_normalised_score():
    assert normalised_score(6.0, 10.0, 2.0) == pytest.approx(0.5)
    assert normalised_score(10.0, 10.0, 2.0) == 0.0 and normalised_score(2.0, 10.0, 2.0) == 1.0
    assert normalised_score(18.0, 10.0, 2.0) == pytest.approx(-1.0)  # worse than passive: negative
    assert normalised_score(1.6, 10.0, 2.0) == pytest.approx(1.05)  # slightly better than the floor
    assert isinstance(normalised_score(6.0, 10.0, 2.0), float)
    np.testing.assert_allclose(normalised_score(np.array([6.0, 10.0, 2.0]), 10.0, 2.0), [0.5, 0.0, 1.0])
    np.testing.assert_allclose(normalised_score(6.0, np.array([10.0, 14.0]), np.array([2.0, 6.0])), [0.5, 1.0])


def test_gap_ok():
    assert gap_ok(13.0, 10.0) is True and gap_ok(12.9, 10.0) is False
    assert gap_ok(2.0, 1.0, min_ratio=2.0) and not gap_ok(1.9, 1.0, min_ratio=2.0)
    assert not gap_ok(10.0, 0.0) and not gap_ok(10.0, -1.0)  # the floor must be > 0
    assert not gap_ok(np.inf, 1.0) and not gap_ok(10.0, np.nan) and not gap_ok(np.nan, 1.0)
    np.testing.assert_array_equal(gap_ok(np.array([13.0, 12.0, 5.0]), np.array([10.0, 10.0, 0.0])),
                                  [True, False, False])


def test_interval_str_and_dict():
    interval = Interval(0.51234, 0.40081, 0.59777)
    assert str(interval) == "0.512 [0.401, 0.598]"
    assert interval.to_dict() == {"point": 0.51234, "low": 0.40081, "high": 0.59777}
    with pytest.raises(AttributeError):
        interval.point = 1.0  # frozen


def test_bootstrap_point_is_the_statistic_of_equal_weight_tasks():
    tasks = [np.array([0.0, 1.0]), np.array([2.0, 3.0, 4.0, 10.0])]
    result = stratified_bootstrap(tasks, "mean", reps=200)
    assert result.point == pytest.approx((0.5 + 4.75) / 2) and result.low <= result.point <= result.high
    constant = stratified_bootstrap([np.full(3, 0.7), np.full(5, 0.7)], "iqm", reps=100, task_bootstrap=True)
    assert (constant.point, constant.low, constant.high) == pytest.approx((0.7, 0.7, 0.7))


def test_every_task_weighs_the_same_whatever_its_runs():
    # a task of 1 run and its clone of 3 identical runs are the same task: the statistics must not move
    rng = np.random.default_rng(4)
    thesis = [rng.normal(0.5, 0.3, 3) for _ in range(4)]
    heldout = [rng.normal(-0.2, 0.5, 1) for _ in range(6)]
    cloned = [np.repeat(x, 3) for x in heldout]
    for name in STATISTICS:
        assert aggregate_statistic(thesis + heldout, name) == pytest.approx(aggregate_statistic(thesis + cloned, name))
    np.testing.assert_array_equal(runs_matrix([np.array([1.0]), np.array([2.0, 3.0])]), [[1.0, 1.0], [2.0, 3.0]])
    # a learned agent's task: 3 training seeds x 3 evaluation episodes; the same episodes as a classical policy's
    # 3 evaluation seeds, each driven by 3 identical seeds: the same statistics
    episodes = rng.normal(0.4, 0.3, 3)
    for name in STATISTICS:
        assert aggregate_statistic([np.tile(episodes, (3, 1))], name) == pytest.approx(
            aggregate_statistic([episodes], name))


def test_the_bootstrap_resamples_runs_with_their_episodes():
    # two runs, each with two episodes: resampling the runs can only give the runs' own means or their mix
    task = np.array([[0.0, 0.0], [1.0, 1.0]])
    replicates = {stratified_bootstrap([task], "mean", reps=1, seed=s).low for s in range(40)}
    assert replicates <= {0.0, 0.5, 1.0} and len(replicates) == 3


def test_aggregates_match_rliable_on_a_rectangular_matrix():
    # rliable: IQM = trim_mean(scores, 0.25, axis=None) (ours where runs x tasks is a multiple of 4; elsewhere ours
    # trims fractions of the edge values: test_every_task_weighs_the_same_whatever_its_runs); median / mean over the
    # per-task means
    rng = np.random.default_rng(5)
    for runs_per_task, n_tasks in ((3, 8), (5, 4), (10, 14)):
        matrix = rng.normal(0.4, 0.6, (runs_per_task, n_tasks))
        tasks = list(matrix.T)
        assert aggregate_statistic(tasks, "iqm") == pytest.approx(trim_mean(matrix, 0.25, axis=None))
        assert aggregate_statistic(tasks, "median") == pytest.approx(np.median(matrix.mean(axis=0)))
        assert aggregate_statistic(tasks, "mean") == pytest.approx(matrix.mean())
        assert aggregate_statistic(tasks, "optimality_gap") == pytest.approx(np.mean(1 - np.minimum(matrix, 1)))


def test_run_only_resampling_keeps_the_mix_the_task_bootstrap_does_not():
    # Each task constant: resampling runs within tasks never changes the mix (a zero-width interval); resampling the
    # tasks too gives the spread between them.
    tasks = [np.zeros(4), np.ones(4)]
    runs_only = stratified_bootstrap(tasks, "mean", reps=500)
    assert (runs_only.point, runs_only.low, runs_only.high) == pytest.approx((0.5, 0.5, 0.5))
    both = stratified_bootstrap(tasks, "mean", reps=500, task_bootstrap=True)
    assert (both.point, both.low, both.high) == pytest.approx((0.5, 0.0, 1.0))


def test_bootstrap_interval_of_the_mean_covers_the_true_mean():
    # 30 runs a task: the bootstrap's within-task variance is the plug-in one, (n - 1) / n of the unbiased, so
    # with 10 runs a task the 95 % interval covers about 93 % (3000 trials of 20 x 10: 93.0 %) and a >= 93 %
    # check would be a coin toss; with 30 runs it covers about 94.6 %.
    true_mean, covered, trials = 0.3, 0, 200
    for trial in range(trials):
        rng = np.random.default_rng(1000 + trial)
        tasks = [rng.normal(true_mean, 1.0, 30) for _ in range(10)]
        interval = stratified_bootstrap(tasks, "mean", reps=1000, seed=trial)
        covered += interval.low <= true_mean <= interval.high
    assert 0.93 <= covered / trials <= 0.99, covered


def task_population_coverage(task_bootstrap: bool, trials: int = 100) -> int:
    """Of ``trials`` synthetic evaluations (10 tasks whose means scatter with sd 1 around 0.3, 3 runs of sd 1 each),
    how many 95 % intervals of the mean cover the population's 0.3."""
    covered = 0
    for trial in range(trials):
        rng = np.random.default_rng(5000 + trial)
        tasks = [rng.normal(rng.normal(0.3, 1.0), 1.0, 3) for _ in range(10)]
        interval = stratified_bootstrap(tasks, "mean", reps=1000, seed=trial, task_bootstrap=task_bootstrap)
        covered += interval.low <= 0.3 <= interval.high
    return covered


def test_the_task_bootstrap_covers_the_task_population_runs_alone_do_not():
    assert task_population_coverage(task_bootstrap=True) >= 90
    assert task_population_coverage(task_bootstrap=False) < 80


def test_same_seed_same_interval():
    rng = np.random.default_rng(3)
    tasks = [rng.normal(0.5, 0.2, n) for n in (3, 10, 7)]
    assert aggregate(tasks, reps=300, seed=5) == aggregate(tasks, reps=300, seed=5)
    assert stratified_bootstrap(tasks, "iqm", reps=300, seed=5) != stratified_bootstrap(tasks, "iqm", reps=300, seed=6)


def test_aggregate_has_every_statistic():
    tasks = [np.array([0.1, 0.4, 0.9]), np.array([0.5, 1.1])]
    result = aggregate(tasks, reps=200)
    assert set(result) == set(STATISTICS)
    assert result["mean"].point == pytest.approx((1.4 / 3 + 1.6 / 2) / 2)  # the mean of the task means
    assert result["median"].point == pytest.approx((1.4 / 3 + 0.8) / 2)  # of the two task means
    assert result["optimality_gap"].point == pytest.approx(((0.9 + 0.6 + 0.1) / 3 + (0.5 + 0.0) / 2) / 2)
    # runs repeated to 6 a task: 0.1 0.1 0.4 0.4 0.9 0.9 | 0.5 0.5 0.5 1.1 1.1 1.1; 3 of 12 cut at each end
    assert result["iqm"].point == pytest.approx((0.4 + 0.5 + 0.5 + 0.5 + 0.9 + 0.9) / 6)
    # 3 runs, 1/3 of the mass each: [0.25, 0.75] holds 1/12 of the first, all of the middle, 1/12 of the last
    assert aggregate_statistic([np.array([0.0, 1.0, 5.0])], "iqm") == pytest.approx((0 / 12 + 1 / 3 + 5 / 12) / 0.5)


def pairs(*scores) -> dict:
    """{(unit, episode): score}: one unit, episodes 0, 1, ..."""
    return {(0, k): float(v) for k, v in enumerate(scores)}


def test_probability_of_improvement_hand_cases():
    above = probability_of_improvement([pairs(2.0, 3.0)], [pairs(1.0, 2.5)], reps=200)
    assert (above.point, above.low, above.high) == (1.0, 1.0, 1.0)
    ties = probability_of_improvement([pairs(1.0, 2.0)], [pairs(1.0, 2.0)], reps=200)
    assert (ties.point, ties.low, ties.high) == (0.5, 0.5, 0.5)
    # task 0: both pairs x > y -> 1.0; task 1: one win, one loss -> 0.5; mean over tasks 0.75
    two = probability_of_improvement([pairs(2.0, 3.0), pairs(1.0, 2.0)], [pairs(1.0, 1.0), pairs(2.0, 1.0)], reps=500)
    assert two.point == pytest.approx(0.75) and 0.5 <= two.low <= two.high <= 1.0
    # a tie, a loss, a win and a tie: (0.5 + 0 + 1 + 0.5) / 4; tasks weigh equally whatever their pairs
    mixed = probability_of_improvement([pairs(1.0, 1.0, 3.0, 0.0), pairs(5.0)], [pairs(1.0, 2.0, 2.0, 0.0), pairs(4.0)],
                                       reps=200)
    assert mixed.point == pytest.approx((0.5 + 1.0) / 2)
    difference = paired_difference([pairs(2.0, 3.0), pairs(1.0)], [pairs(1.0, 2.5), pairs(2.0)], reps=200)
    assert difference.point == pytest.approx((0.75 - 1.0) / 2)


def test_probability_of_improvement_is_paired_and_refuses_what_is_not():
    # x beats y on both episodes; unpaired, 1 would lose to 2 and P(X > Y) would be 0.75
    result = probability_of_improvement([pairs(1.0, 3.0)], [pairs(0.0, 2.0)], reps=200)
    assert (result.point, result.low, result.high) == (1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match=r"pair \(0, 2\) is in only one of x and y"):
        probability_of_improvement([pairs(1.0, 3.0, 4.0)], [pairs(0.0, 2.0)])
    with pytest.raises(ValueError, match="must be dicts"):
        probability_of_improvement([np.array([1.0, 3.0])], [np.array([0.0, 2.0])])


def improvement_coverage(task_bootstrap: bool, trials: int = 100) -> int:
    """Of ``trials`` synthetic comparisons with P(X > Y) = 0.5 - 8 tasks, 3 training seeds each with an effect of
    its own (sd 1), 3 evaluation seeds whose episode (sd 1) both policies drive, noise of sd 1 - how many 95 %
    intervals cover 0.5."""
    covered = 0
    for trial in range(trials):
        rng = np.random.default_rng(7000 + trial)
        xs, ys = [], []
        for _ in range(8):
            episode, seed_effect = rng.normal(size=3), rng.normal(size=3)
            xs.append({(s, k): seed_effect[s] + episode[k] + rng.normal() for s in range(3) for k in range(3)})
            y = episode + rng.normal(size=3)
            ys.append({(s, k): y[k] for s in range(3) for k in range(3)})
        interval = probability_of_improvement(xs, ys, reps=1000, seed=trial, task_bootstrap=task_bootstrap)
        covered += interval.low <= 0.5 <= interval.high
    return covered


def test_the_probability_of_improvement_interval_covers_what_it_claims():
    assert improvement_coverage(task_bootstrap=True) >= 90


def test_log_gap_score():
    assert log_gap_score(10.0, 10.0, 1.0) == pytest.approx(0.0)
    assert log_gap_score(1.0, 10.0, 1.0) == pytest.approx(1.0)
    assert log_gap_score(100.0, 10.0, 1.0) == pytest.approx(-1.0)  # a decade worse than passive
    # hands off: passive 3000x the floor; a policy at 300x closes 90 % of the linear gap but a third of the decades
    assert normalised_score(300.0, 3000.0, 1.0) == pytest.approx(0.9003, abs=1e-4)
    assert log_gap_score(300.0, 3000.0, 1.0) == pytest.approx(1 - np.log(300) / np.log(3000))
    np.testing.assert_allclose(log_gap_score(np.array([1.0, 10.0]), 10.0, 1.0), [1.0, 0.0])


def test_performance_profile_hand_case():
    tasks = [np.array([0.1, 0.5]), np.array([0.9, 1.2, -3.0])]
    fraction, low, high = performance_profile(tasks, [0.0, 0.5, 1.0], reps=500)
    # equal-weight runs (each task repeated to 6): > tau, strictly
    np.testing.assert_allclose(fraction, [(1.0 + 2 / 3) / 2, (0.0 + 2 / 3) / 2, (0.0 + 1 / 3) / 2])
    assert fraction.shape == low.shape == high.shape == (3,)
    assert np.all(low <= high) and np.all(np.diff(low) <= 0) and np.all(np.diff(high) <= 0)
    assert np.all((0 <= low) & (high <= 1))
    fraction, low, high = performance_profile([np.full(4, 0.5)], [0.4, 0.6], reps=100)
    for array in (fraction, low, high):
        np.testing.assert_array_equal(array, [1.0, 0.0])


GOOD = [np.array([0.1, 0.2])]


@pytest.mark.parametrize("call, message", [
    (lambda: stratified_bootstrap([], "mean"), "tasks is empty"),
    (lambda: stratified_bootstrap([np.array([0.1]), np.array([])], "mean"), r"tasks\[1\] is empty"),
    (lambda: stratified_bootstrap([np.array([0.1, np.nan])], "mean"), r"tasks\[0\]\[1\] is nan"),
    (lambda: stratified_bootstrap([np.ones((2, 2, 2))], "mean"), r"tasks\[0\] has shape \(2, 2, 2\)"),
    (lambda: stratified_bootstrap(GOOD, "mean", confidence=1.0), "confidence=1.0: must be in"),
    (lambda: stratified_bootstrap(GOOD, "mean", confidence=0), "confidence=0: must be in"),
    (lambda: stratified_bootstrap(GOOD, "mean", reps=0), "reps=0: need an int >= 1"),
    (lambda: stratified_bootstrap(GOOD, "mode"), "statistic 'mode' is not known; allowed"),
    (lambda: runs_matrix([np.ones(n) for n in (997, 991)]), "episode counts .*multiple 988027 exceeds 1000"),
    (lambda: aggregate(GOOD, reps=2.5), "reps=2.5"),
    (lambda: aggregate([]), "tasks is empty"),
    (lambda: iqm([]), "values is empty"),
    (lambda: mean([1.0, np.nan]), r"values\[1\] is nan"),
    (lambda: median([np.inf]), r"values\[0\] is inf"),
    (lambda: probability_of_improvement([], [pairs(0.1)]), "x_tasks is empty"),
    (lambda: probability_of_improvement([pairs(0.1)], [pairs(np.nan)]), "task 0: scores must be finite"),
    (lambda: probability_of_improvement([pairs(0.1)], [pairs(0.1)] * 2), "x_tasks has 1 tasks but y_tasks has 2"),
    (lambda: probability_of_improvement([pairs(0.1)], [pairs(0.1)], confidence=-0.5), "confidence=-0.5"),
    (lambda: performance_profile([], [0.5]), "tasks is empty"),
    (lambda: performance_profile(GOOD, [0.5], reps=-1), "reps=-1"),
    (lambda: performance_profile(GOOD, []), "taus="),
    (lambda: performance_profile(GOOD, [0.0, np.nan]), "taus="),
])
def test_bad_input_raises_value_error_naming_it(call, message):
    with pytest.raises(ValueError, match=message):
        call()
