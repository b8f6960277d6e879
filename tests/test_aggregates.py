"""The evaluation statistics (agents/protocol/aggregates.py, after Agarwal et al. 2021) against hand-computed cases,
the coverage of the stratified-bootstrap interval, and the errors on bad input."""

import numpy as np
import pytest
from scipy.stats import trim_mean

from agents.protocol.aggregates import (
    STATISTICS,
    Interval,
    aggregate,
    gap_ok,
    iqm,
    mean,
    median,
    normalised_score,
    optimality_gap,
    performance_profile,
    probability_of_improvement,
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


def test_bootstrap_point_is_the_statistic_of_all_runs():
    tasks = [np.array([0.0, 1.0]), np.array([2.0, 3.0, 4.0, 10.0])]
    result = stratified_bootstrap(tasks, mean, reps=200)
    assert result.point == pytest.approx(20.0 / 6) and result.low <= result.point <= result.high
    constant = stratified_bootstrap([np.full(3, 0.7), np.full(5, 0.7)], iqm, reps=100)
    assert (constant.point, constant.low, constant.high) == pytest.approx((0.7, 0.7, 0.7))


def test_bootstrap_resamples_within_tasks():
    # Each task constant: stratified resampling never changes the mix, so the interval collapses to the point.
    tasks = [np.zeros(4), np.ones(4)]
    result = stratified_bootstrap(tasks, mean, reps=500)
    assert (result.point, result.low, result.high) == pytest.approx((0.5, 0.5, 0.5))


def test_bootstrap_interval_of_the_mean_covers_the_true_mean():
    # 30 runs a task: the bootstrap's within-task variance is the plug-in one, (n - 1) / n of the unbiased, so
    # with 10 runs a task the 95 % interval covers about 93 % (3000 trials of 20 x 10: 93.0 %) and a >= 93 %
    # check would be a coin toss; with 30 runs it covers about 94.6 %.
    true_mean, covered, trials = 0.3, 0, 200
    for trial in range(trials):
        rng = np.random.default_rng(1000 + trial)
        tasks = [rng.normal(true_mean, 1.0, 30) for _ in range(10)]
        interval = stratified_bootstrap(tasks, mean, reps=1000, seed=trial)
        covered += interval.low <= true_mean <= interval.high
    assert 0.93 <= covered / trials <= 0.99, covered


def test_same_seed_same_interval():
    rng = np.random.default_rng(3)
    tasks = [rng.normal(0.5, 0.2, n) for n in (3, 10, 7)]
    assert aggregate(tasks, reps=300, seed=5) == aggregate(tasks, reps=300, seed=5)
    assert stratified_bootstrap(tasks, iqm, reps=300, seed=5) != stratified_bootstrap(tasks, iqm, reps=300, seed=6)


def test_aggregate_has_every_statistic():
    tasks = [np.array([0.1, 0.4, 0.9]), np.array([0.5, 1.1])]
    result = aggregate(tasks, reps=200)
    assert set(result) == set(STATISTICS)
    assert result["mean"].point == pytest.approx(3.0 / 5)
    assert result["median"].point == pytest.approx(0.5)
    assert result["optimality_gap"].point == pytest.approx((0.9 + 0.6 + 0.1 + 0.5 + 0.0) / 5)


def test_probability_of_improvement_hand_cases():
    above = probability_of_improvement([np.array([2.0, 3.0])], [np.array([1.0, 2.5])], reps=200)
    assert (above.point, above.low, above.high) == (1.0, 1.0, 1.0)
    ties = probability_of_improvement([np.array([1.0, 2.0])], [np.array([1.0, 2.0])], reps=200)
    assert (ties.point, ties.low, ties.high) == (0.5, 0.5, 0.5)
    # task 0: both pairs x > y -> 1.0; task 1: one win, one loss -> 0.5; mean over tasks 0.75
    two = probability_of_improvement([np.array([2.0, 3.0]), np.array([1.0, 2.0])],
                                     [np.array([1.0, 1.0]), np.array([2.0, 1.0])], reps=500)
    assert two.point == pytest.approx(0.75) and 0.5 <= two.low <= two.high <= 1.0
    # a tie, a loss, a win and a tie: (0.5 + 0 + 1 + 0.5) / 4; tasks weigh equally whatever their runs
    mixed = probability_of_improvement([np.array([1.0, 1.0, 3.0, 0.0]), np.array([5.0])],
                                       [np.array([1.0, 2.0, 2.0, 0.0]), np.array([4.0])], reps=200)
    assert mixed.point == pytest.approx((0.5 + 1.0) / 2)


def test_probability_of_improvement_is_paired():
    # x beats y on both episodes; unpaired, 1 would lose to 2 and P(X > Y) would be 0.75
    result = probability_of_improvement([np.array([1.0, 3.0])], [np.array([0.0, 2.0])], reps=200)
    assert (result.point, result.low, result.high) == (1.0, 1.0, 1.0)


def test_performance_profile_hand_case():
    tasks = [np.array([0.1, 0.5]), np.array([0.9, 1.2, -3.0])]
    fraction, low, high = performance_profile(tasks, [0.0, 0.5, 1.0], reps=500)
    np.testing.assert_allclose(fraction, [0.8, 0.4, 0.2])  # of all 5 runs: > tau, strictly
    assert fraction.shape == low.shape == high.shape == (3,)
    assert np.all(low <= high) and np.all(np.diff(low) <= 0) and np.all(np.diff(high) <= 0)
    assert np.all((0 <= low) & (high <= 1))
    fraction, low, high = performance_profile([np.full(4, 0.5)], [0.4, 0.6], reps=100)
    for array in (fraction, low, high):
        np.testing.assert_array_equal(array, [1.0, 0.0])


GOOD = [np.array([0.1, 0.2])]


@pytest.mark.parametrize("call, message", [
    (lambda: stratified_bootstrap([], mean), "tasks is empty"),
    (lambda: stratified_bootstrap([np.array([0.1]), np.array([])], mean), r"tasks\[1\] is empty"),
    (lambda: stratified_bootstrap([np.array([0.1, np.nan])], mean), r"tasks\[0\]\[1\] is nan"),
    (lambda: stratified_bootstrap([np.ones((2, 2))], mean), r"tasks\[0\] has shape \(2, 2\)"),
    (lambda: stratified_bootstrap(GOOD, mean, confidence=1.0), "confidence=1.0: must be in"),
    (lambda: stratified_bootstrap(GOOD, mean, confidence=0), "confidence=0: must be in"),
    (lambda: stratified_bootstrap(GOOD, mean, reps=0), "reps=0: need an int >= 1"),
    (lambda: aggregate(GOOD, reps=2.5), "reps=2.5"),
    (lambda: aggregate([]), "tasks is empty"),
    (lambda: iqm([]), "values is empty"),
    (lambda: mean([1.0, np.nan]), r"values\[1\] is nan"),
    (lambda: median([np.inf]), r"values\[0\] is inf"),
    (lambda: probability_of_improvement([], GOOD), "x_tasks is empty"),
    (lambda: probability_of_improvement(GOOD, [np.array([np.nan, 0.0])]), r"y_tasks\[0\]\[0\] is nan"),
    (lambda: probability_of_improvement(GOOD, [np.array([0.1, 0.2, 0.3])]), "task 0: x has 2 runs but y has 3"),
    (lambda: probability_of_improvement(GOOD, GOOD * 2), "x_tasks has 1 tasks but y_tasks has 2"),
    (lambda: probability_of_improvement(GOOD, GOOD, confidence=-0.5), "confidence=-0.5"),
    (lambda: performance_profile([], [0.5]), "tasks is empty"),
    (lambda: performance_profile(GOOD, [0.5], reps=-1), "reps=-1"),
    (lambda: performance_profile(GOOD, []), "taus="),
    (lambda: performance_profile(GOOD, [0.0, np.nan]), "taus="),
])
def test_bad_input_raises_value_error_naming_it(call, message):
    with pytest.raises(ValueError, match=message):
        call()
