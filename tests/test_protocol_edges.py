"""The protocol's verdict at its edges: a floor at zero, a diverged cost, a gap exactly at the cut-off, a missing
reference, a row without a log score, a learned agent missing an episode, held-out tasks; the statistics' replicates,
seeds and cut-offs passed through (on runs enough for their intervals to move with them) and their defaults."""

import inspect
import math

import numpy as np
import pytest
from test_protocol import _cost, _references, _row

import baselines
from aarb_env.envs.metrics import run_episodes
from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.episode.config import make_config
from agents.envspec import env_kwargs
from agents.protocol import aggregates, validation
from agents.protocol.scores import flagged_tasks, group, score_rows, scored, task_scores
from agents.protocol.splits import Split
from agents.protocol.statistics import improvement, learning_curves, profiles, sensitivity, summary

HANDS_OFF = ("bump", "setup1", "hands_off", "design", "large_suv")
IN_LOOP = ("bank", "setup1", "in_loop", "design", "large_suv")
HELDOUT = ("heldout", "setup1", "hands_off", "design", "large_suv")
SEEDS = tuple(range(8))
RNG = np.random.default_rng(11)


def _rich_rows():
    """Two thesis cells and two held-out episodes; LQR on each seed, PPO of 6 training seeds hands off, LQI in the
    loop only; scores drawn."""
    rows = []
    for cell in (HANDS_OFF, IN_LOOP):
        rows += _references(cell, SEEDS)
        rows += [_row("lqr", cell, s, _cost(RNG.uniform(0, 1))) for s in SEEDS]
    rows += [_row("lqi", IN_LOOP, s, _cost(RNG.uniform(0, 1))) for s in SEEDS]
    rows += [_row("ppo", HANDS_OFF, s, _cost(RNG.uniform(0, 1)), train_seed=t) for t in range(6) for s in SEEDS]
    for s in range(100, 106):
        rows += _references(HELDOUT, [s])
        rows += [_row("lqr", HELDOUT, s, _cost(RNG.uniform(0, 1)))]
        rows += [_row("ppo", HELDOUT, s, _cost(RNG.uniform(0, 1)), train_seed=t) for t in range(6)]
    return score_rows(rows)


RICH = _rich_rows()


def test_the_statistics_pass_their_replicates_and_seed_through_and_keep_their_defaults():
    s = summary(RICH, reps=200, seed=3)
    assert (s["group_by"], s["reps"], s["seed"], s["score"]) == (("driver", "fidelity"), 200, 3, "score")
    lqr = list(task_scores(RICH, "lqr").values())
    heldout = [x for t, x in task_scores(RICH, "lqr").items() if t[0].startswith("heldout#")]
    entry = s["policies"]["lqr"]
    assert set(entry["thesis"]) == {"iqm", "tasks", "runs"} and set(entry["heldout"]) == {"iqm", "tasks", "runs"}
    assert entry["heldout"]["iqm"] == aggregates.stratified_bootstrap(heldout, "iqm", reps=200, seed=3,
                                                                      task_bootstrap=True)
    assert entry["groups"]["all"]["iqm"] == aggregates.aggregate(lqr, reps=200, seed=3)["iqm"]
    assert summary(RICH, reps=200, seed=4)["policies"]["lqr"]["heldout"] != entry["heldout"]
    assert summary(RICH, reps=200, seed=4)["policies"]["lqr"]["groups"]["all"] != entry["groups"]["all"]
    for f, reps in ((summary, 2000), (improvement, 2000), (profiles, 1000), (learning_curves, 1000)):
        parameters = inspect.signature(f).parameters
        assert (parameters["reps"].default, parameters["seed"].default) == (reps, 0)
    pair = improvement(RICH, reps=200, seed=3)[("ppo", "lqr")]["all"]
    other = improvement(RICH, reps=300, seed=4)[("ppo", "lqr")]["all"]
    assert pair["difference"] != other["difference"] and pair["probability"] != other["probability"]
    low = profiles(RICH, reps=200, seed=3)["drivers"]["hands_off"]["lqr"]["low"]
    assert not np.array_equal(low, profiles(RICH, reps=300, seed=4)["drivers"]["hands_off"]["lqr"]["low"])


def test_a_profile_lists_a_policy_of_a_later_driver_mode_only():
    assert "lqi" in profiles(RICH, reps=50)["drivers"]["in_loop"]
    assert "lqi" not in profiles(RICH, reps=50)["drivers"]["hands_off"]


def test_the_aggregates_keep_their_defaults_and_their_task_bootstrap():
    tasks = [RNG.uniform(0, 1, 5) for _ in range(4)]
    assert aggregates.stratified_bootstrap(tasks) == aggregates.stratified_bootstrap(tasks, "iqm", reps=2000, seed=0)
    assert aggregates.aggregate(tasks) == aggregates.aggregate(tasks, reps=2000, seed=0, task_bootstrap=True)
    for name, interval in aggregates.aggregate(tasks, reps=300, seed=2).items():
        assert interval == aggregates.stratified_bootstrap(tasks, name, reps=300, seed=2, task_bootstrap=True)
    profile = aggregates.performance_profile(tasks, [0.3, 0.6])
    again = aggregates.performance_profile(tasks, [0.3, 0.6], reps=2000, seed=0, task_bootstrap=False)
    for a, b in zip(profile, again):
        np.testing.assert_array_equal(a, b)
    one = [{(u, 0): v for u, v in enumerate(RNG.uniform(0, 1, 6))}]
    other = [{(u, 0): v for u, v in enumerate(RNG.uniform(0, 1, 6))}]
    # one task: drawing the tasks again changes nothing
    assert aggregates.paired_difference(one, other) == aggregates.paired_difference(one, other, task_bootstrap=False)


def test_learning_curves_pass_their_replicates_and_seed_through():
    seeds = [[{"step": 1000, "iqm": 0.0, "scores": list(RNG.uniform(0, 1, 4))}] for _ in range(6)]
    curve = learning_curves({"a": seeds})["a"]
    tasks = [np.array([h[0]["scores"][k] for h in seeds]) for k in range(4)]
    expected = aggregates.stratified_bootstrap(tasks, "iqm", reps=1000, seed=0)
    assert (curve["low"][0], curve["high"][0]) == (expected.low, expected.high)
    moved = learning_curves({"a": seeds}, reps=300, seed=5)["a"]
    expected = aggregates.stratified_bootstrap(tasks, "iqm", reps=300, seed=5)
    assert (moved["low"][0], moved["high"][0]) == (expected.low, expected.high) != (curve["low"][0], curve["high"][0])


def test_log_gap_score_divides_by_the_floor():
    assert aggregates.log_gap_score(2.0, 8.0, 0.5) == pytest.approx(0.5, rel=1e-12)  # 1 - log(4) / log(16)
    assert isinstance(aggregates.log_gap_score(2.0, 8.0, 0.5), float)


def test_rows_at_the_edges_score_as_documented():
    cell, cut = HANDS_OFF, 1.5
    rows = [_row("passive", cell, 0, 10.0), _row("clairvoyant", cell, 0, 0.0),  # a floor at 0: no ratio, no score
            _row("lqr", cell, 0, 5.0),
            _row("passive", cell, 1, 1.4), _row("clairvoyant", cell, 1, 1.0),  # a gap of 1.4: below the cut
            _row("lqr", cell, 1, 1.2),
            _row("passive", cell, 2, 10.0), _row("clairvoyant", cell, 2, 2.0),
            _row("lqr", cell, 2, math.inf), _row("lqi", cell, 2, 0.0), _row("ppo", cell, 2, None, status="failed"),
            _row("passive", IN_LOOP, 0, 1.4), _row("clairvoyant", IN_LOOP, 0, 1.0)]  # flagged at 1.5, not at 1.3
    out = {(r["policy"], r["seed"]): r for r in score_rows(rows, cut) if r["driver"] == "hands_off"}
    assert out[("passive", 0)]["gap_ratio"] is None and out[("lqr", 0)]["score"] is None
    assert out[("lqr", 1)]["score"] is None and out[("lqr", 1)]["gap_ratio"] == pytest.approx(1.4)
    assert score_rows(rows)[5]["score"] == pytest.approx(0.5)  # at the default cut 1.3 it is scored
    assert out[("lqr", 2)]["score"] is None and out[("lqr", 2)]["log_score"] is None  # a diverged cost
    assert out[("lqi", 2)]["score"] == pytest.approx(1.25) and out[("lqi", 2)]["log_score"] is None
    assert out[("ppo", 2)]["score"] is None
    scored_rows = score_rows(rows, cut)
    (task, ratio), (other, gap) = flagged_tasks(scored_rows, cut)
    assert (task, other, gap) == (HANDS_OFF, IN_LOOP, pytest.approx(1.4)) and math.isnan(ratio)
    assert len(summary(scored_rows, min_gap_ratio=cut, reps=20)["flagged"]) == 2
    with pytest.raises(ValueError, match=r"^score 'cost' is not known; allowed: \['score', 'log_score'\]$"):
        scored(scored_rows, cut, "cost")


def test_a_task_is_flagged_below_the_cut_and_kept_at_it():
    def task(passive, floor, first=None):
        rows = [first] if first else []
        return score_rows(rows + [_row("passive", HANDS_OFF, 0, passive), _row("clairvoyant", HANDS_OFF, 0, floor),
                                  _row("lqr", HANDS_OFF, 0, floor)])

    assert flagged_tasks(task(1.3, 1.0)) == []  # exactly at MIN_GAP_RATIO: kept
    assert [r for _, r in flagged_tasks(task(1.29, 1.0))] == [pytest.approx(1.29)]
    failed_first = _row("lqr", HANDS_OFF, 1, 3.0, status="failed")
    assert [r for _, r in flagged_tasks(task(1.2, 1.0, failed_first))] == [pytest.approx(1.2)]
    no_passive = score_rows([_row("clairvoyant", HANDS_OFF, 0, 1.0), _row("lqr", HANDS_OFF, 0, 2.0)])
    assert math.isnan(flagged_tasks(no_passive)[0][1])


def test_a_log_score_statistic_reads_only_rows_with_a_log_score():
    rows = []
    for cell in (HANDS_OFF, IN_LOOP):
        rows += _references(cell, (0, 1, 2))
        rows += [_row("lqr", cell, s, c) for s, c in zip((0, 1, 2), (0.0, 4.0, 6.0))]  # cost 0: no log score
        rows += [_row("ppo", cell, s, c, train_seed=t) for t in (0, 1) for s, c in zip((0, 1, 2), (3.0, 5.0, 0.0))]
    scored_rows = score_rows(rows)
    assert all(t.size == 2 for t in task_scores(scored_rows, "lqr", score="log_score").values())
    assert summary(scored_rows, reps=20, score="log_score")["policies"]["lqr"]["groups"]["all"]["runs"] == 4
    assert improvement(scored_rows, reps=20, score="log_score")[("ppo", "lqr")]["all"]["pairs"] == 4  # seed 1
    assert profiles(scored_rows, reps=20, score="log_score")["drivers"]["in_loop"]["lqr"]["runs"] == 2
    assert sensitivity(scored_rows, score="log_score")[1.3]["iqm"]["lqr"] == aggregates.aggregate_statistic(
        list(task_scores(scored_rows, "lqr", score="log_score").values()), "iqm")


def test_sensitivity_rescores_at_each_cut_and_pools_a_learned_agents_common_episodes():
    rows = _references(HANDS_OFF, (0, 1, 2), passive=1.25, floor=1.0)  # kept at 1.2 only
    rows += [_row("lqr", HANDS_OFF, s, c) for s, c in zip((0, 1, 2), (1.2, 1.1, 1.05))]
    rows += _references(IN_LOOP, (0, 1, 2))
    rows += [_row("ppo", IN_LOOP, s, _cost(v), train_seed=0) for s, v in zip((0, 1, 2), (0.1, 0.2, 0.9))]
    rows += [_row("ppo", IN_LOOP, s, _cost(v), train_seed=1) for s, v in zip((0, 1), (0.3, 0.8))]  # no seed 2
    line = sensitivity(score_rows(rows), ratios=(1.2, 1.3))
    iqm = aggregates.aggregate_statistic
    assert line[1.2]["flagged"] == 0 and line[1.2]["iqm"]["lqr"] == pytest.approx(iqm([[0.2, 0.6, 0.8]], "iqm"))
    assert line[1.3]["flagged"] == 1 and line[1.3]["iqm"]["lqr"] is None
    # the learned agent's runs: its training seeds at the evaluation seeds both have (0, 1)
    assert line[1.3]["iqm"]["ppo"] == pytest.approx(iqm([np.array([[0.1, 0.2], [0.3, 0.8]])], "iqm"))


def test_a_heldout_task_groups_as_heldout():
    task = ("heldout#3", "setup1", "hands_off", "design", "large_suv")
    assert group(task, ("scenario", "driver")) == "heldout/hands_off"
    assert group(task, ("vehicle", "fidelity")) == "large_suv/design"


def test_episode_k_drives_the_episode_env_with_seed_SEED_plus_k():
    noisy = make_config(scenario="bump", driver="in_loop", setup="setup1", fidelity="design", sensor_noise=0.05)
    scenario = Split("validation", 1).scenarios()[0]
    costs = validation.penalised_costs(noisy, lambda venv: baselines.make("lqr", venv), [scenario, scenario])
    venv = AARBVectorEnv(num_envs=2, **env_kwargs(validation.episode_env(noisy)))
    kpis = run_episodes(venv, baselines.make("lqr", venv), [validation.SEED, validation.SEED + 1],
                        scenarios=[scenario, scenario])
    np.testing.assert_array_equal(costs, [k["penalised_cost"] for k in kpis])
    assert costs[0] != costs[1]  # the noise is the seed's
