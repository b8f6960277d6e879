"""The evaluation protocol's summary (agents/protocol: scores, statistics, tables, figures, results) on small hand-built
row sets: scores, flagged tasks, task scores, aggregates, the paired probability of improvement, markdown, figures and
learning curves."""

import math

import numpy as np
import pytest

from agents.protocol import (
    aggregates,
    aggregates_markdown,
    flagged_markdown,
    flagged_tasks,
    headline_markdown,
    improvement,
    improvement_markdown,
    jsonable,
    learning_curves,
    learning_figure,
    policy_kinds,
    profile_figure,
    profiles,
    score_rows,
    sensitivity,
    sensitivity_markdown,
    summary,
    task_scores,
)

PNG = b"\x89PNG"
CELLS = (("bump", "setup1", "hands_off", "design", "large_suv"), ("bump", "setup1", "in_loop", "design", "large_suv"))
SEEDS = (0, 1, 2)


def _row(policy, cell, seed, cost, train_seed=None, status="ok"):
    scenario, setup, driver, fidelity, vehicle = cell
    return {"policy": policy, "scenario": scenario, "setup": setup, "driver": driver, "fidelity": fidelity,
            "vehicle": vehicle, "seed": seed, "train_seed": train_seed, "status": status, "penalised_cost": cost,
            "terminated": False, "peak_roll_deg": 1.0}


def _cost(score, passive=10.0, floor=2.0):
    return passive - score * (passive - floor)


def _references(cell, seeds=SEEDS, passive=10.0, floor=2.0):
    return [r for s in seeds for r in (_row("passive", cell, s, passive), _row("clairvoyant", cell, s, floor))]


def base_rows():
    """2 cells x 3 seeds: passive 10, floor 2, lqr 6 (score 0.5), ppo train seed 0 at 4 (0.75), 1 at 8 (0.25)."""
    rows = []
    for cell in CELLS:
        rows += _references(cell)
        rows += [_row("lqr", cell, s, 6.0) for s in SEEDS]
        rows += [_row("ppo", cell, s, 4.0, train_seed=0) for s in SEEDS]
        rows += [_row("ppo", cell, s, 8.0, train_seed=1) for s in SEEDS]
    return rows


def _by(rows, **keys):
    return [r for r in rows if all(r[k] == v for k, v in keys.items())]


def test_score_rows_values():
    rows = base_rows()
    scored = score_rows(rows)
    assert len(scored) == len(rows) and "score" not in rows[0]  # a copy
    assert all(r["score"] == pytest.approx(0.5) for r in _by(scored, policy="lqr"))
    assert all(r["score"] == pytest.approx(0.75) for r in _by(scored, policy="ppo", train_seed=0))
    assert all(r["score"] == pytest.approx(0.25) for r in _by(scored, policy="ppo", train_seed=1))
    assert all(r["score"] == 0.0 for r in _by(scored, policy="passive"))
    assert all(r["score"] == 1.0 for r in _by(scored, policy="clairvoyant"))
    assert all(r["gap_ratio"] == pytest.approx(5.0) for r in scored)
    assert policy_kinds(rows) == {"passive": "reference", "clairvoyant": "reference", "lqr": "classical",
                                  "ppo": "learned"}


def test_references_pair_by_seed_and_scores_are_not_clipped():
    cell = CELLS[0]
    rows = [_row("passive", cell, 0, 10.0), _row("clairvoyant", cell, 0, 2.0),
            _row("passive", cell, 1, 20.0), _row("clairvoyant", cell, 1, 4.0),
            _row("lqr", cell, 0, 6.0), _row("lqr", cell, 1, 1000.0)]
    scored = score_rows(rows)
    lqr = {r["seed"]: r["score"] for r in _by(scored, policy="lqr")}
    assert lqr[0] == pytest.approx(0.5) and lqr[1] == pytest.approx((20 - 1000) / 16)  # left the lane: very negative
    np.testing.assert_allclose(task_scores(scored, "lqr")[cell], [0.5, (20 - 1000) / 16])


def test_small_gap_task_is_flagged_and_excluded():
    small = ("bank", "setup1", "hands_off", "design", "large_suv")
    rows = base_rows() + _references(small, passive=2.2, floor=2.0) + [_row("lqr", small, s, 2.1) for s in SEEDS]
    scored = score_rows(rows)
    assert all(r["score"] is None for r in _by(scored, scenario="bank"))
    assert all(r["gap_ratio"] == pytest.approx(1.1) for r in _by(scored, scenario="bank"))
    flagged = flagged_tasks(scored)
    assert [t for t, _ in flagged] == [small] and flagged[0][1] == pytest.approx(1.1)
    assert set(task_scores(scored, "lqr")) == set(CELLS)
    assert summary(scored, reps=50)["policies"]["lqr"]["groups"]["all"]["tasks"] == 2
    text = flagged_markdown(flagged)
    assert "bank/setup1/hands_off/design" in text and "1.1" in text


def test_median_gap_over_seeds_decides():
    cell = ("bank", "setup1", "hands_off", "design", "large_suv")
    rows = [r for s, p in zip(SEEDS, (2.2, 3.0, 4.0)) for r in _references(cell, seeds=[s], passive=p)]
    rows += [_row("lqr", cell, s, 2.5) for s in SEEDS]
    scored = score_rows(rows)
    assert flagged_tasks(scored) == []  # median 1.5 >= 1.3
    lqr = task_scores(scored, "lqr")[cell]
    assert lqr.size == 2  # seed 0's own gap (1.1) is too small: no score there
    assert flagged_tasks(scored, min_gap_ratio=1.6)[0][1] == pytest.approx(1.5)


def test_missing_reference_flags_the_task():
    cell = ("bank", "setup1", "hands_off", "design", "large_suv")
    rows = base_rows() + [_row("passive", cell, s, 10.0) for s in SEEDS] + [_row("lqr", cell, s, 6.0) for s in SEEDS]
    rows += [_row("clairvoyant", cell, 0, 2.0), _row("clairvoyant", cell, 1, 2.0, status="error")]
    scored = score_rows(rows)
    assert [r["score"] for r in _by(scored, scenario="bank", policy="lqr")] == [0.5, None, None]
    flagged = flagged_tasks(scored)
    assert [t for t, _ in flagged] == [cell] and math.isnan(flagged[0][1])
    assert cell not in task_scores(scored, "lqr")
    assert "reference missing" in flagged_markdown(flagged)
    summary(scored, reps=20)  # no crash


def test_na_rows_are_ignored():
    na_cell = ("crosswind", "setup1", "hands_off", "design", "large_suv")
    rows = base_rows() + [_row("hinf", c, s, math.nan, status="n/a") for c in CELLS for s in SEEDS]
    rows += [_row("lqr", CELLS[0], 5, 0.0, status="n/a")]  # a seed without references, not ok
    rows += [_row(p, na_cell, 0, math.nan, status="n/a") for p in ("passive", "clairvoyant", "lqr")]
    scored = score_rows(rows)
    assert all(r["score"] is None for r in _by(scored, status="n/a"))
    assert flagged_tasks(scored) == []  # the n/a seed and the n/a cell are no task of anyone
    assert task_scores(scored, "hinf") == {}
    np.testing.assert_allclose(task_scores(scored, "lqr")[CELLS[0]], [0.5, 0.5, 0.5])
    s = summary(scored, reps=20)
    assert all(v is None for v in s["policies"]["hinf"]["groups"].values())
    assert s["policies"]["hinf"]["thesis"] is None and s["policies"]["hinf"]["kind"] == "classical"
    assert "| hinf | – |" in headline_markdown(s)


def test_heldout_rows_are_one_task_per_seed():
    rows = []
    for cell in (("heldout", "setup1", "hands_off", "design", "large_suv"),):
        rows += _references(cell)
        rows += [_row("lqr", cell, s, 6.0) for s in SEEDS]
        rows += [_row("ppo", cell, s, c, train_seed=t) for s in SEEDS for t, c in ((0, 4.0), (1, 8.0))]
    scored = score_rows(rows + base_rows())
    lqr, ppo = task_scores(scored, "lqr"), task_scores(scored, "ppo")
    heldout = {t for t in lqr if t[0].startswith("heldout")}
    assert heldout == {(f"heldout#{s}", "setup1", "hands_off", "design", "large_suv") for s in SEEDS}
    for task in heldout:
        np.testing.assert_allclose(lqr[task], [0.5])
        np.testing.assert_allclose(ppo[task], [[0.75], [0.25]])
    s = summary(scored, reps=50)["policies"]["ppo"]
    assert s["heldout"]["tasks"] == 3 and s["heldout"]["runs"] == 6
    assert s["thesis"]["tasks"] == 2 and s["groups"]["all"]["tasks"] == 5


def test_task_scores_of_an_agent_are_its_seeds_episodes():
    rows = base_rows()
    # on the first cell give train seed 0 different costs per eval seed: scores 1.0, 0.5, 0.0
    for r in _by(rows, policy="ppo", train_seed=0, driver="hands_off"):
        r["penalised_cost"] = {0: 2.0, 1: 6.0, 2: 10.0}[r["seed"]]
    scores = task_scores(score_rows(rows), "ppo")
    assert set(scores) == set(CELLS)
    np.testing.assert_allclose(scores[CELLS[0]], [[1.0, 0.5, 0.0], [0.25, 0.25, 0.25]])
    np.testing.assert_allclose(scores[CELLS[1]], [[0.75] * 3, [0.25] * 3])
    np.testing.assert_allclose(task_scores(score_rows(rows), "lqr")[CELLS[1]], [0.5, 0.5, 0.5])


def test_summary_iqm_is_the_iqm_of_the_task_scores_and_deterministic():
    rows = base_rows()
    rng = np.random.default_rng(1)
    for r in rows:
        if r["policy"] in ("lqr", "ppo"):
            r["penalised_cost"] = float(rng.uniform(1.0, 14.0))
    scored = score_rows(rows)
    s = summary(scored, reps=200, seed=3)
    assert s["groups"] == ["hands_off/design", "in_loop/design", "hands_off/all", "in_loop/all", "all"]
    for policy in ("lqr", "ppo", "passive", "clairvoyant"):
        tasks = task_scores(scored, policy)
        entry = s["policies"][policy]["groups"]["all"]
        assert entry["iqm"].point == pytest.approx(aggregates.aggregate_statistic(list(tasks.values()), "iqm"))
        assert entry["mean"].point == pytest.approx(np.mean([x.mean() for x in tasks.values()]))
        assert entry["iqm"].low <= entry["iqm"].point <= entry["iqm"].high
        assert entry["iqm_runs"].point == entry["iqm"].point
        assert entry["iqm_runs"].high - entry["iqm_runs"].low <= entry["iqm"].high - entry["iqm"].low + 1e-12
        assert entry["tasks"] == 2 and entry["runs"] == sum(x.shape[0] for x in tasks.values())
        hands_off = s["policies"][policy]["groups"]["hands_off/design"]
        assert hands_off["iqm"].point == pytest.approx(aggregates.aggregate_statistic([tasks[CELLS[0]]], "iqm"))
        assert s["policies"][policy]["groups"]["hands_off/all"]["iqm"] == hands_off["iqm"]
    assert s["policies"]["ppo"]["groups"]["all"]["runs"] == 4  # 2 tasks x 2 training seeds
    assert s["policies"]["lqr"]["groups"]["all"]["runs"] == 6  # 2 tasks x 3 evaluation seeds
    assert s["policies"]["lqr"]["heldout"] is None
    again = summary(scored, reps=200, seed=3)
    assert jsonable(again) == jsonable(s)
    by_scenario = summary(scored, group_by=("scenario",), reps=20)
    assert by_scenario["groups"] == ["bump", "hands_off/all", "in_loop/all", "all"]


def _improvement_rows():
    """Hands-off: lqr scores 0.5, 0.75, 0.25 by seed, ppo 0.75 (train 0) and 0.25 (train 1) -> P = 3/6.
    In-loop: lqr 0.5, ppo 0.75 and 0.5 -> P = 4.5/6."""
    rows = []
    for cell in CELLS:
        rows += _references(cell)
    rows += [_row("lqr", CELLS[0], s, _cost(v)) for s, v in zip(SEEDS, (0.5, 0.75, 0.25))]
    rows += [_row("lqr", CELLS[1], s, _cost(0.5)) for s in SEEDS]
    rows += [_row("ppo", CELLS[0], s, _cost(v), train_seed=t) for s in SEEDS for t, v in ((0, 0.75), (1, 0.25))]
    rows += [_row("ppo", CELLS[1], s, _cost(v), train_seed=t) for s in SEEDS for t, v in ((0, 0.75), (1, 0.5))]
    rows += [_row("lqi", CELLS[1], s, _cost(0.9)) for s in SEEDS]  # only on the in-loop task
    return rows


def test_a_policy_and_its_relabelled_clone_score_the_same():
    # lqr's own rows relabelled as a learned agent with 3 identical training seeds, on thesis cells (3 evaluation
    # seeds) and held-out episodes (1 each): every task weighs the same and the episode is the unit, so every
    # statistic is the same, and P(clone > lqr) is 0.5 (every pair a tie)
    rng = np.random.default_rng(8)
    rows = []
    for cell in CELLS + tuple(("heldout", "setup1", d, "design", "large_suv") for d in ("hands_off", "in_loop")):
        rows += _references(cell)
        rows += [_row("lqr", cell, s, float(rng.uniform(1.0, 14.0))) for s in SEEDS]
    rows += [{**r, "policy": "clone", "train_seed": t} for r in list(rows) if r["policy"] == "lqr" for t in range(3)]
    scored = score_rows(rows)
    assert policy_kinds(scored)["clone"] == "learned"
    for score in ("score", "log_score"):
        s = summary(scored, reps=100, score=score)["policies"]
        for group, entry in s["lqr"]["groups"].items():
            for name in aggregates.STATISTICS:
                assert s["clone"]["groups"][group][name].point == pytest.approx(entry[name].point), (group, name)
    p = improvement(scored, reps=100)[("clone", "lqr")]["all"]["probability"]
    assert (p.point, p.low, p.high) == (0.5, 0.5, 0.5)


def test_the_sensitivity_line_rescores_at_each_cut_off():
    rows = base_rows()
    for r in _by(rows, policy="passive", driver="in_loop"):
        r["penalised_cost"] = 2.8  # passive / floor = 1.4: kept at 1.2 and 1.3, left out at 1.5
    result = sensitivity(score_rows(rows))
    assert [result[r]["flagged"] for r in (1.2, 1.3, 1.5)] == [0, 0, 1]
    assert result[1.5]["iqm"]["lqr"] == pytest.approx(0.5)  # only the hands-off cell is left
    assert "| 1.5 | 1 |" in sensitivity_markdown(result)


def test_improvement_by_hand():
    result = improvement(score_rows(_improvement_rows()), reps=300)
    assert set(result) == {("ppo", "lqr"), ("ppo", "lqi")}
    lqr = result[("ppo", "lqr")]
    assert set(lqr) == {"all", "hands_off", "in_loop"}
    assert lqr["hands_off"]["probability"].point == pytest.approx(3 / 6)
    assert lqr["in_loop"]["probability"].point == pytest.approx(4.5 / 6)
    assert lqr["all"]["probability"].point == pytest.approx((3 / 6 + 4.5 / 6) / 2)
    assert lqr["all"]["tasks"] == 2 and lqr["all"]["pairs"] == 12 and lqr["hands_off"]["tasks"] == 1
    # differences: hands-off 0.25, 0, 0.5, -0.25, -0.5, 0 (sum 0); in-loop 0.25 x 3, 0 x 3
    assert lqr["all"]["difference"].point == pytest.approx(0.75 / 12)
    assert lqr["hands_off"]["difference"].point == pytest.approx(0.0, abs=1e-12)
    p = lqr["all"]["probability"]
    assert 0 <= p.low <= p.point <= p.high <= 1
    lqi = result[("ppo", "lqi")]
    assert lqi["hands_off"] is None and lqi["all"]["tasks"] == 1
    assert lqi["in_loop"]["probability"].point == pytest.approx(0.0)
    text = improvement_markdown(result)
    assert "ppo" in text and "lqr" in text and "lqi" in text and str(lqr["all"]["probability"]) in text
    assert "hands_off" in text and "in_loop" in text and "–" in text
    assert jsonable(result)["ppo/lqr"]["all"]["tasks"] == 2


def test_markdown_names_policies_and_formats_intervals():
    s = summary(score_rows(base_rows()), reps=50)
    head = headline_markdown(s)
    assert head.splitlines()[:3] == ["Driver hands_off:", "", "| policy | hands_off/design |"]  # one group: not pooled
    assert "| policy | in_loop/design |" in head and "| policy | all |" in head
    assert head.index("Driver in_loop") < head.index("Every task pooled")
    for policy in ("passive", "clairvoyant", "lqr", "ppo"):
        assert f"| {policy} |" in head
    assert str(s["policies"]["lqr"]["groups"]["all"]["iqm"]) in head
    assert "0.5 [0.5, 0.5]" in head  # lqr: every score 0.5
    table = aggregates_markdown(s)
    assert "optimality gap" in table and "| ppo |" in table
    lqr_line = next(line for line in table.splitlines() if line.startswith("| lqr |"))
    assert lqr_line.endswith("| – | 2 | 6 |")  # no held-out tasks; 2 tasks, 6 runs
    assert "IQM, interval over runs only" in table
    assert flagged_markdown([]).startswith("No task flagged")


def test_profiles_and_figure():
    scored = score_rows(base_rows())
    taus = np.linspace(-1, 1.05, 83)
    prof = profiles(scored, taus=taus, reps=50)
    assert set(prof["drivers"]) == {"hands_off", "in_loop"}
    curve = prof["drivers"]["hands_off"]["lqr"]
    np.testing.assert_allclose(curve["fraction"], (0.5 > taus).astype(float))
    passive = prof["drivers"]["in_loop"]["passive"]["fraction"]
    np.testing.assert_allclose(passive, (0.0 > taus).astype(float))
    png = profile_figure(prof)
    assert png.startswith(PNG)


def test_learning_curves_keep_common_steps():
    h0 = [{"step": 100, "iqm": 0.0, "scores": [0.1, 0.2, None, 0.4]},
          {"step": 200, "iqm": 0.0, "scores": [0.5, 0.6, 0.7, 0.8]},
          {"step": 300, "iqm": 0.0, "scores": [0.9, 0.9, 0.9, 0.9]}]
    h1 = [{"step": 100, "iqm": 0.0, "scores": [0.0, -3.0, 0.3, None]},
          {"step": 200, "iqm": 0.0, "scores": [0.2, 0.1, 0.0, 1.0]}]
    curves = learning_curves({"ppo": [h0, h1], "sac": [h0]}, reps=100)
    ppo = curves["ppo"]
    np.testing.assert_array_equal(ppo["steps"], [100, 200])
    # the validation episodes are the tasks, each weighing the same: the two with one seed's score count twice
    assert ppo["iqm"][0] == pytest.approx(aggregates.iqm([0.1, 0.0, 0.2, -3.0, 0.3, 0.3, 0.4, 0.4]))
    assert ppo["iqm"][1] == pytest.approx(aggregates.iqm([0.5, 0.6, 0.7, 0.8, 0.2, 0.1, 0.0, 1.0]))
    assert np.all(ppo["low"] <= ppo["iqm"]) and np.all(ppo["iqm"] <= ppo["high"])
    np.testing.assert_array_equal(curves["sac"]["steps"], [100, 200, 300])
    again = learning_curves({"ppo": [h0, h1]}, reps=100)
    np.testing.assert_array_equal(again["ppo"]["low"], ppo["low"])
    png = learning_figure({"hands_off/design": curves, "in_loop/design": {"ppo": ppo}})
    assert png.startswith(PNG)


def test_improvement_per_driver_and_fidelity_where_a_driver_has_two():
    # the hands-off rows of _improvement_rows again on `full`, where ppo's second seed matches lqr: P = 4.5/6 there
    rows = _improvement_rows()
    full = ("bump", "setup1", "hands_off", "full", "large_suv")
    rows += _references(full)
    rows += [_row("lqr", full, s, _cost(0.5)) for s in SEEDS]
    rows += [_row("ppo", full, s, _cost(v), train_seed=t) for s in SEEDS for t, v in ((0, 0.75), (1, 0.5))]
    lqr = improvement(score_rows(rows), reps=200)[("ppo", "lqr")]
    assert set(lqr) == {"all", "hands_off", "in_loop", "hands_off/design", "hands_off/full"}  # in_loop: one fidelity
    assert lqr["hands_off/design"]["probability"].point == pytest.approx(3 / 6)
    assert lqr["hands_off/full"]["probability"].point == pytest.approx(4.5 / 6)
    assert lqr["hands_off"]["tasks"] == 2 and lqr["hands_off/full"]["tasks"] == 1
    assert "P(agent > baseline), hands_off/full" in improvement_markdown({("ppo", "lqr"): lqr})
