"""What decides the protocol's verdict besides the statistics' arithmetic: the splits' bounds and manifests, the
clash messages, the validation references per episode (real episodes on the design fidelity), their cache's
bookkeeping, and the training curves' and stability's edge cases."""

import hashlib
import json
import math
import re

import numpy as np
import pytest

import baselines
from aarb_env.episode.config import make_config
from agents.evaluation import tuning
from agents.protocol import aggregates, splits, validation
from agents.protocol.splits import MAX_EPISODES, TRAINING_ENTROPY_BOUND, Split, check_disjoint, write_manifests
from agents.protocol.statistics import learning_curves, training_stability

ENV = make_config(scenario="bump", driver="hands_off", setup="setup1", fidelity="design")


def test_a_splits_count_and_seed_are_integers_in_their_ranges():
    assert Split("validation", MAX_EPISODES).count == MAX_EPISODES
    assert Split("test", 1, seed=TRAINING_ENTROPY_BOUND).entropy == TRAINING_ENTROPY_BOUND
    assert Split("test", 1, seed=2**64 - 1).entropy == 2**64 - 1
    for count in (MAX_EPISODES + 1, 3.0, True):
        with pytest.raises(ValueError, match=re.escape(f"split 'validation': count {count!r}; allowed: an integer "
                                                       f"in [1, {MAX_EPISODES}]")):
            Split("validation", count)
    for seed in (2**64, float(2**33), True, TRAINING_ENTROPY_BOUND - 1):
        with pytest.raises(ValueError, match=re.escape(f"split 'test': seed {seed!r} clashes with the training seeds")):
            Split("test", 1, seed=seed)


def test_a_manifest_names_its_fields_and_hashes_them():
    manifest = Split("validation", 2).manifest()
    assert list(manifest) == ["name", "entropy", "count", "scenario", "episodes", "sha256"]
    assert (manifest["name"], manifest["count"], manifest["scenario"]) == ("validation", 2, "mixed")
    body = {k: v for k, v in manifest.items() if k != "sha256"}
    assert manifest["sha256"] == hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def test_write_manifests_writes_splits_json(tmp_path):
    manifests = {"validation": Split("validation", 2).manifest(), "test_fixed": splits.fixed_manifest(["bump"])}
    path = write_manifests(tmp_path, manifests)
    assert path == tmp_path / "splits.json" and [p.name for p in tmp_path.iterdir()] == ["splits.json"]
    assert json.loads(path.read_text()) == manifests
    assert path.read_text() == json.dumps(manifests, indent=1)


def test_clashes_are_refused_with_their_message(monkeypatch):
    same = Split("validation", 2)
    with pytest.raises(ValueError, match=r"^the validation and the test split are both 'validation': they must "
                                         r"differ$"):
        check_disjoint(same, same)
    with pytest.raises(ValueError, match=r"^the validation split's seed 4294967297 is the test split's: the validation "
                                         r"set would hold the first 2 test episodes; give them distinct seeds$"):
        check_disjoint(same, Split("test", 3, seed=same.entropy))
    check_disjoint(same, Split("test", 2), training_seeds=[0, 2**31 - 1])
    for seed in (2**31, -1):
        with pytest.raises(ValueError, match=rf"^training seed {seed} is out of range \[0, 2\*\*31 - 1\]: its "
                                             r"generators could reach the splits' entropies$"):
            check_disjoint(same, Split("test", 2), training_seeds=[seed])
    episodes = {"validation": ["a", "c", "b"], "test": ["d", "c", "b"]}
    monkeypatch.setattr(Split, "manifest", lambda self: {"episodes": episodes[self.name]})
    with pytest.raises(ValueError, match=r"^the validation and the test split share 2 episode\(s\), e\.g\. 'b'$"):
        check_disjoint(same, Split("test", 2))


def test_the_references_are_each_episodes_passive_and_floor_costs():
    """Real episodes: the passive car costs more than the clairvoyant floor; episode k's costs are its own, whichever
    cars drive beside it (a split's episodes are a prefix of a larger one's: episode 0 of both is the same)."""
    first = validation.reference_costs(ENV, Split("validation", 1))
    split = Split("validation", 2)
    second = validation.reference_costs(ENV, split, indices=[1])
    for refs in (first, second):
        assert set(refs) == {"passive", "clairvoyant"} and all(v.shape == (1,) for v in refs.values())
        assert 0 < refs["clairvoyant"][0] < refs["passive"][0]
    costs = validation.penalised_costs(ENV, lambda venv: baselines.make("passive", venv), split.scenarios()[::-1])
    np.testing.assert_allclose(costs, [second["passive"][0], first["passive"][0]], rtol=1e-9)
    assert costs[0] != costs[1]


def test_the_reference_tasks_pass_their_split_and_merge_each_envs_own_parts(tmp_path, monkeypatch):
    other = Split("validation", 2, seed=2**40)
    seen = []

    def reference_costs(env, split_, indices=None):
        seen.append(split_)
        offset = 100.0 if env.fidelity == "nonlinear" else 0.0
        return {"passive": 10.0 + offset + np.array(indices, float), "clairvoyant": 1.0 + np.array(indices, float)}

    monkeypatch.setattr(validation, "reference_costs", reference_costs)
    nonlinear = make_config(scenario="bump", driver="hands_off", setup="setup1", fidelity="nonlinear")
    logs = []
    validation.prepare_references([nonlinear, ENV], other, tmp_path, log=logs.append)
    assert seen == [other] * 3
    np.testing.assert_array_equal(validation.load_references(nonlinear, other, tmp_path)["passive"], [110.0, 111.0])
    np.testing.assert_array_equal(validation.load_references(ENV, other, tmp_path)["passive"], [10.0, 11.0])
    assert float(re.fullmatch(r"validation references: 2 env\(s\), 3 task\(s\) in (\d+) s", logs[0])[1]) < 600


def test_each_group_is_tuned_on_the_split_it_is_given(monkeypatch):
    seen = []
    monkeypatch.setattr(tuning, "tune", lambda name, env, split, cache_dir=None: seen.append(split) or {
        "option": "torque_weight_scale", "best": 1.0})
    split = Split("validation", 3, seed=2**40)
    tuning.tune_all(["lqr"], {"hands_off/setup1": ENV}, split)
    assert seen == [split]


def test_values_must_be_given():
    with pytest.raises(ValueError, match=r"^values is empty: need at least one score$"):
        aggregates.iqm([])


def _history(iqms, scores=None):
    return [{"step": 1000 * (i + 1), "iqm": v, "scores": (scores or [[]] * len(iqms))[i]} for i, v in enumerate(iqms)]


def test_training_stability_counts_a_missing_iqm_as_a_fall_and_skips_empty_histories():
    result = training_stability({"a": [[], _history([0.5, None, 0.6]), _history([1.0, 0.75])]}, drop=0.25)["a"]
    assert result["seeds_count"] == 2 and result["stable"] == 2  # a fall of exactly the drop is stable
    first, second = result["seeds"]
    assert (first["best"], first["best_step"], first["final"], first["fall"]) == (0.6, 3000, 0.6, 0.0)
    assert (second["best"], second["fall"]) == (1.0, 0.25)
    fallen = training_stability({"a": [_history([0.5, None])]})["a"]["seeds"][0]
    assert fallen["best"] == 0.5 and fallen["fall"] == math.inf and fallen["final"] == -math.inf


def test_learning_curves_pool_the_seeds_scores_per_episode():
    """At each common step: tasks = validation episodes (the seeds' finite scores of each), the IQM with a
    1000-replicate bootstrap of seed 0; a step with no score is NaN; a label without seeds has no steps."""
    seeds = [_history([0.0, 0.0], [[0.2, 0.4, None], [0.5, math.nan]]),
             _history([0.0, 0.0, 0.0], [[0.3, 0.1], [None, None], [0.9]])]
    curve = learning_curves({"ppo": seeds, "none": []})
    np.testing.assert_array_equal(curve["ppo"]["steps"], [1000, 2000])
    expected = aggregates.stratified_bootstrap([np.array([0.2, 0.3]), np.array([0.4, 0.1])], "iqm", reps=1000, seed=0)
    got = curve["ppo"]
    assert (got["iqm"][0], got["low"][0], got["high"][0]) == (expected.point, expected.low, expected.high)
    np.testing.assert_array_equal(curve["ppo"]["iqm"][1], aggregates.stratified_bootstrap(
        [np.array([0.5])], "iqm", reps=1000, seed=0).point)
    assert math.isnan(learning_curves({"x": [_history([0.0], [[None]])]})["x"]["iqm"][0])
    assert curve["none"]["steps"].size == 0
