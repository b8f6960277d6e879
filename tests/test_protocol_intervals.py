"""The protocol's intervals are the bootstraps they state: the summary's, the improvement's and the profiles' entries
equal the aggregates computed directly on the same tasks with the same replicates and seed (and the documented
defaults), on either score; and the paired statistics' refusals name what they refuse."""

import hashlib
import json

import numpy as np
import pytest
from test_protocol import _cost, _references, _row

from aarb_env.physics.scenarios import describe, make_scenario
from agents.protocol import aggregates
from agents.protocol.scores import score_rows, task_scores
from agents.protocol.splits import fixed_manifest
from agents.protocol.statistics import improvement, profiles, summary

HANDS_OFF = ("bump", "setup1", "hands_off", "design", "large_suv")
IN_LOOP = ("bank", "setup1", "in_loop", "design", "large_suv")
SEEDS = (0, 1, 2, 3)
LQR = {HANDS_OFF: (0.5, 0.2, 0.7, 0.4), IN_LOOP: (0.1, 0.3, 0.25, 0.6)}
PPO = {HANDS_OFF: {0: (0.8, 0.6, 0.3, 0.9), 1: (0.2, 0.5, 0.45, 0.7)}}  # a learned agent of one driver mode
PASSIVE, FLOOR = 10.0, 0.5


def _rows():
    rows = []
    for cell in (HANDS_OFF, IN_LOOP):
        rows += _references(cell, SEEDS, PASSIVE, FLOOR)
        rows += [_row("lqr", cell, s, _cost(v, PASSIVE, FLOOR)) for s, v in zip(SEEDS, LQR[cell])]
    for cell, by_train in PPO.items():
        rows += [_row("ppo", cell, s, _cost(v, PASSIVE, FLOOR), train_seed=t)
                 for t, values in by_train.items() for s, v in zip(SEEDS, values)]
    return score_rows(rows)


@pytest.mark.parametrize("score", ["score", "log_score"])
def test_the_summary_entries_are_their_bootstraps(score):
    scored = _rows()
    s = summary(scored, reps=300, seed=5, score=score)
    for policy in ("lqr", "ppo"):
        tasks = list(task_scores(scored, policy, score=score).values())
        entry = s["policies"][policy]["groups"]["all"]
        expected = aggregates.aggregate(tasks, reps=300, seed=5, task_bootstrap=True)
        assert {k: entry[k] for k in expected} == expected
        assert entry["iqm_runs"] == aggregates.stratified_bootstrap(tasks, "iqm", reps=300, seed=5)
        assert s["policies"][policy]["thesis"]["iqm"] == aggregates.stratified_bootstrap(
            tasks, "iqm", reps=300, seed=5, task_bootstrap=True)
    ppo = task_scores(scored, "ppo", score=score)
    assert [t.shape for t in ppo.values()] == [(2, 4)]  # learned: a run per training seed
    if score == "log_score":
        assert not np.allclose(ppo[next(iter(ppo))], np.array(list(PPO[HANDS_OFF].values())))


def _pairs(scored, score):
    """PPO against LQR on the hands-off task by hand: every (train_seed, seed) episode with LQR's at that seed."""
    value = {(r["policy"], r["train_seed"], r["seed"]): r[score] for r in scored if r["driver"] == "hands_off"}
    x = {(t, s): value[("ppo", t, s)] for t in PPO[HANDS_OFF] for s in SEEDS}
    return [x], [{(t, s): value[("lqr", None, s)] for t, s in x}]


@pytest.mark.parametrize("score", ["score", "log_score"])
def test_the_improvement_entries_are_their_paired_bootstraps(score):
    scored = _rows()
    result = improvement(scored, reps=300, seed=5, score=score)[("ppo", "lqr")]
    xs, ys = _pairs(scored, score)
    assert result["all"]["probability"] == aggregates.probability_of_improvement(xs, ys, reps=300, seed=5)
    assert result["all"]["difference"] == aggregates.paired_difference(xs, ys, reps=300, seed=5)
    assert result["hands_off"] == result["all"] and result["in_loop"] is None
    assert (result["all"]["tasks"], result["all"]["pairs"]) == (1, 8)
    assert improvement(scored, score=score) == improvement(scored, reps=2000, seed=0, score=score)


def test_the_paired_statistics_resample_the_tasks_and_repeat_with_their_seed():
    rng = np.random.default_rng(0)
    keys = [(unit, episode) for unit in range(5) for episode in range(3)]
    xs = [dict(zip(keys, rng.uniform(0, 1, len(keys)))) for _ in range(3)]
    ys = [dict(zip(keys, rng.uniform(0, 1, len(keys)))) for _ in range(3)]
    for f in (aggregates.probability_of_improvement, aggregates.paired_difference):
        assert f(xs, ys, seed=3) == f(xs, ys, seed=3)
        assert f(xs, ys) == f(xs, ys, reps=2000, seed=0, task_bootstrap=True)
    difference = aggregates.paired_difference
    assert difference(xs, ys, seed=4) != difference(xs, ys, seed=3) != difference(xs, ys, seed=3, task_bootstrap=False)
    assert aggregates.performance_profile([np.array([0.2, 0.6])], [0.2])[0].tolist() == [0.5]


def test_a_profile_is_each_driver_modes_own_and_counts_the_runs():
    scored = _rows()
    taus = np.array([0.15, 0.35, 0.55])
    prof = profiles(scored, taus=taus, reps=200, seed=4, score="log_score")
    assert set(prof["drivers"]["hands_off"]) == {"passive", "clairvoyant", "lqr", "ppo"}
    assert set(prof["drivers"]["in_loop"]) == {"passive", "clairvoyant", "lqr"}  # ppo drives hands off only
    for driver in ("hands_off", "in_loop"):
        tasks = [x for t, x in task_scores(scored, "lqr", score="log_score").items() if t[2] == driver]
        fraction, low, high = aggregates.performance_profile(tasks, taus, reps=200, seed=4)
        entry = prof["drivers"][driver]["lqr"]
        assert set(entry) == {"fraction", "low", "high", "tasks", "runs", "kind"}
        np.testing.assert_array_equal(entry["fraction"], fraction)
        np.testing.assert_array_equal(entry["low"], low)
        np.testing.assert_array_equal(entry["high"], high)
        assert (entry["tasks"], entry["runs"], entry["kind"]) == (1, 4, "classical")
    ppo = prof["drivers"]["hands_off"]["ppo"]
    assert (ppo["runs"], ppo["kind"]) == (2, "learned")  # its training seeds are its runs
    again = profiles(scored, taus=taus, reps=200, seed=4, score="log_score")
    np.testing.assert_array_equal(again["drivers"]["hands_off"]["ppo"]["low"], ppo["low"])


def test_a_profile_band_counts_a_run_at_tau_as_not_above_it():
    fraction, low, high = aggregates.performance_profile([np.array([0.5, 0.5])], [0.5], reps=50)
    assert (fraction[0], low[0], high[0]) == (0.0, 0.0, 0.0)


def test_unpaired_scores_are_refused_by_what_is_wrong():
    with pytest.raises(ValueError, match=r"^x_tasks is empty: need at least one task of paired scores$"):
        aggregates.probability_of_improvement([], [])
    with pytest.raises(ValueError, match=r"^task 0: x and y must be dicts \{\(unit, episode\): score\} with the same "
                                         r"keys, so that the pairing is explicit; got dict and list$"):
        aggregates.probability_of_improvement([{(0, 0): 1.0}], [[1.0]])
    with pytest.raises(ValueError, match=r"got list and dict$"):
        aggregates.paired_difference([[1.0]], [{(0, 0): 1.0}])
    with pytest.raises(ValueError, match=r"^task 0: pair \(1, 0\) is in only one of x and y: the scores are not "
                                         r"paired$"):
        aggregates.probability_of_improvement([{(None, 0): 1.0, (1, 0): 2.0}], [{}])
    with pytest.raises(ValueError, match=r"^task 0: no pair$"):
        aggregates.probability_of_improvement([{}], [{}])


def test_the_fixed_manifest_names_its_fields_and_hashes_them():
    manifest = fixed_manifest(["bump", "bank"])
    episodes = [f"{n}: {describe(make_scenario(n))}" for n in ("bump", "bank")]
    assert manifest == {"name": "test_fixed", "episodes": episodes, "sha256": manifest["sha256"]}
    body = {"name": "test_fixed", "episodes": manifest["episodes"]}
    assert manifest["sha256"] == hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
