"""The validation split's score and the tuned baselines' choice, on given references and costs (no episodes): which
episodes are scored, the IQM over them, the references' cache and its key, the grid's best value and its ties."""

import pickle

import numpy as np
import pytest

from aarb_env.episode.config import make_config
from agents.evaluation import tuning
from agents.io import SEAL, read_sealed, write_sealed
from agents.protocol import validation
from agents.protocol.aggregates import iqm
from agents.protocol.splits import Split
from agents.protocol.validation import ValidationSet, load_references, reference_key

ENV = make_config(scenario="bump", driver="hands_off", setup="setup1", fidelity="design")
# passive / floor: 5 (scored), 1.25 (< MIN_GAP_RATIO 1.3: left out), 1.3 (at the bound: scored), floor 0 (left out),
# 3 (scored)
PASSIVE = np.array([10.0, 1.25, 1.3, 4.0, 6.0])
FLOOR = np.array([2.0, 1.0, 1.0, 0.0, 2.0])


def _validation(split=None):
    split = split or Split("validation", 5)
    return ValidationSet(ENV, split, {"passive": PASSIVE.copy(), "clairvoyant": FLOOR.copy()})


def test_episodes_with_too_small_a_gap_are_not_scored():
    v = _validation()
    np.testing.assert_array_equal(v.valid, [True, False, True, False, True])
    costs = np.array([6.0, 1.1, 1.15, 1.0, 2.0])
    scores = v.scores(costs)
    np.testing.assert_allclose(scores[v.valid], [0.5, 0.5, 1.0], rtol=1e-12)
    assert np.isnan(scores[~v.valid]).all()


def test_the_split_score_is_the_iqm_of_the_scored_episodes(monkeypatch):
    costs = np.array([2.0, 1.0, 1.3, 0.5, 5.0])  # scores 1, -, 0, -, 0.25 (the left-out ones would score 1.2, 0.875)
    seen = {}

    def penalised_costs(env, make_policy, scenarios):
        seen.update(env=env, scenarios=scenarios, policy=make_policy("venv"))
        return costs

    monkeypatch.setattr(validation, "penalised_costs", penalised_costs)
    v = _validation()
    score, scores, returned = v.score(lambda venv: ("policy on", venv))
    assert score == pytest.approx(iqm([1.0, 0.0, 0.25])) and score == pytest.approx(1.25 / 3, rel=1e-12)
    np.testing.assert_array_equal(returned, costs)
    assert np.isnan(scores[[1, 3]]).all()
    assert seen["env"] == ENV and seen["policy"] == ("policy on", "venv")
    assert seen["scenarios"] == v.split.scenarios()


def test_the_episode_env_is_the_env_on_mixed_with_raw_costs():
    env = validation.episode_env(make_config(scenario="bump", normalize=True, info_signals=False))
    assert (env.scenario, env.normalize, env.info_signals) == ("mixed", False, True)


def test_a_split_with_no_scored_episode_is_refused(tmp_path):
    split = Split("validation", 2)
    refs = {"passive": np.array([1.0, 1.2]), "clairvoyant": np.array([1.0, 1.0])}
    write_sealed(tmp_path / f"{reference_key(ENV, split)}.pkl", pickle.dumps(refs))
    with pytest.raises(ValueError, match=r"no episode of the validation split \(2 episodes\) has a passive cost "
                                         r">= 1.3 x the floor"):
        ValidationSet.build(ENV, split, tmp_path)
    refs["passive"][1] = 1.3
    write_sealed(tmp_path / f"{reference_key(ENV, split)}.pkl", pickle.dumps(refs))
    built = ValidationSet.build(ENV, split, tmp_path)
    np.testing.assert_array_equal(built.valid, [False, True])
    assert built.split == split and built.env == ENV


def test_references_come_from_the_cache_and_are_written_there(tmp_path, monkeypatch):
    split = Split("validation", 3)
    calls = []

    def reference_costs(env, split_, indices=None):
        calls.append((env, split_, indices))
        return {"passive": np.arange(3.0) + 2, "clairvoyant": np.ones(3)}

    monkeypatch.setattr(validation, "reference_costs", reference_costs)
    first = load_references(ENV, split, tmp_path)
    assert calls == [(ENV, split, None)]
    path = tmp_path / f"{reference_key(ENV, split)}.pkl"
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name, path.name + SEAL]
    np.testing.assert_array_equal(pickle.loads(path.read_bytes())["passive"], [2.0, 3.0, 4.0])
    again = load_references(ENV, split, tmp_path)
    assert len(calls) == 1 and np.array_equal(again["passive"], first["passive"])
    path.write_bytes(b"not a pickle")  # a corrupt entry is computed again
    load_references(ENV, split, tmp_path)
    assert len(calls) == 2 and pickle.loads(path.read_bytes())["clairvoyant"].tolist() == [1.0, 1.0, 1.0]
    data = bytearray(path.read_bytes())
    data[-30] ^= 1  # an edited one too (its checksum)
    path.write_bytes(bytes(data))
    load_references(ENV, split, tmp_path)
    assert len(calls) == 3 and read_sealed(path) is not None
    load_references(ENV, split)  # no cache directory: computed every time
    assert len(calls) == 4


def test_the_reference_key_names_the_episode_env_and_the_split():
    key = reference_key(ENV, Split("validation", 3))
    assert len(key) == 20 and key == reference_key(ENV, Split("validation", 3))
    assert key == reference_key(make_config(scenario="corner", driver="hands_off", setup="setup1",
                                            fidelity="design"), Split("validation", 3))  # the scenario is "mixed"
    others = [reference_key(ENV, Split("validation", 4)), reference_key(ENV, Split("test", 3)),
              reference_key(make_config(scenario="bump", driver="in_loop", setup="setup1", fidelity="design"),
                            Split("validation", 3)),
              reference_key(make_config(scenario="bump", driver="hands_off", setup="setup1", fidelity="full"),
                            Split("validation", 3))]
    assert len({key, *others}) == 5


def test_prepare_references_computes_only_the_missing_envs(tmp_path, monkeypatch):
    split = Split("validation", 2)
    calls = []

    def reference_costs(env, split_, indices=None):
        calls.append((env.fidelity, list(indices)))
        return {"passive": 10.0 + np.array(indices, float), "clairvoyant": 1.0 + np.array(indices, float)}

    monkeypatch.setattr(validation, "reference_costs", reference_costs)
    nonlinear = make_config(scenario="bump", driver="hands_off", setup="setup1", fidelity="nonlinear")
    logs = []
    validation.prepare_references([ENV, nonlinear, ENV], split, tmp_path, log=logs.append)
    # the linear env in one task, the nonlinear one an episode a task
    assert sorted(calls) == [("design", [0, 1]), ("nonlinear", [0]), ("nonlinear", [1])]
    assert len(logs) == 1 and logs[0].startswith("validation references: 2 env(s), 3 task(s)")
    for env in (ENV, nonlinear):
        refs = load_references(env, split, tmp_path)
        np.testing.assert_array_equal(refs["passive"], [10.0, 11.0])
        np.testing.assert_array_equal(refs["clairvoyant"], [1.0, 2.0])
    validation.prepare_references([ENV, nonlinear], split, tmp_path, log=logs.append)
    assert len(calls) == 3 and len(logs) == 1  # all there: nothing computed, nothing logged


class _Table:
    """A validation set whose score is looked up per value of the knob (None: the design fails)."""

    def __init__(self, iqms):
        self.iqms = iqms

    def score(self, make_policy):
        value = make_policy("venv")
        if self.iqms[value] is None:
            raise ValueError(f"design failed at {value}")
        return self.iqms[value], None, None


def _tune(monkeypatch, iqms, name="hinf"):
    built = []

    def build(env, split, cache_dir=None):
        built.append((env, split, cache_dir))
        return _Table(iqms)

    def make(policy, venv, **options):
        assert policy == name and venv == "venv"
        (value,) = options.values()
        assert list(options) == [tuning.GRID[name][0]]
        return value

    monkeypatch.setattr(tuning.ValidationSet, "build", build)
    monkeypatch.setattr(tuning.baselines, "make", make)
    return tuning.tune(name, ENV, Split("validation", 3), "cache"), built


def test_tuning_picks_the_best_iqm_and_records_the_failed_designs(monkeypatch):
    iqms = dict(zip(tuning.SCALES, [0.1, 0.2, 0.3, 0.6, None, 0.4, -1.0]))
    result, built = _tune(monkeypatch, iqms)
    assert built == [(ENV, Split("validation", 3), "cache")]
    assert result["option"] == "performance_weight_scale" and result["values"] == list(tuning.SCALES)
    assert result["iqm"] == [0.1, 0.2, 0.3, 0.6, None, 0.4, -1.0] and result["best"] == 3.0
    assert result["errors"] == ["", "", "", "", "design failed at 10.0", "", ""]


@pytest.mark.parametrize("iqms, best", [
    ([0.5, 0.2, 0.3, 0.3, 0.4, 0.1, 0.0], 0.1),  # the best wins wherever it is
    ([0.3, 0.5, 0.2, 0.1, 0.5, 0.1, 0.0], 0.3),  # a tie: the value nearer the default 1 (by ratio: 0.3 < 10)
    ([0.3, 0.2, 0.2, 0.5, 0.1, 0.5, 0.0], 3.0),  # a tie above 1: 3 before 30
    ([0.2, 0.1, 0.4, 0.4, 0.1, 0.2, 0.4], 1.0),  # a tie with the default: the default
    ([0.2, 0.1, 0.3, 0.1, 0.1, 0.2, 0.4], 100.0),
])
def test_ties_go_to_the_value_nearest_the_default(monkeypatch, iqms, best):
    result, _ = _tune(monkeypatch, dict(zip(tuning.SCALES, iqms)), name="lqr")
    assert result["best"] == best and result["option"] == "torque_weight_scale"


def test_a_grid_with_no_design_and_a_baseline_without_a_grid_are_refused(monkeypatch):
    with pytest.raises(ValueError, match=r"hinf: no value of performance_weight_scale in \[0.1, 0.3, 1.0, 3.0, 10.0, "
                                         r"30.0, 100.0\] could be designed: design failed at 0.1"):
        _tune(monkeypatch, dict.fromkeys(tuning.SCALES))
    with pytest.raises(ValueError, match=r"baseline 'passive' has no tuning grid; tunable: \['lqr', 'lqi', "
                                         r"'preview_lqr', 'hinf'\]"):
        tuning.tune("passive", ENV, Split("validation", 3))


def test_every_group_is_tuned_on_the_tuning_fidelity_and_its_best_value_kept(monkeypatch):
    calls = []

    def tune(name, env, split, cache_dir=None):
        calls.append((name, env.fidelity, env.setup, cache_dir))
        return {"option": tuning.GRID[name][0], "best": {"setup1": 0.3, "setup2": 3.0}[env.setup] * len(name)}

    monkeypatch.setattr(tuning, "tune", tune)
    envs = {"hands_off/setup1": make_config(setup="setup1", fidelity="nonlinear"),
            "hands_off/setup2": make_config(setup="setup2", fidelity="design")}
    result = tuning.tune_all(["lqr", "hinf"], envs, Split("validation", 2), "cache")
    assert calls == [("lqr", "full", "setup1", "cache"), ("lqr", "full", "setup2", "cache"),
                     ("hinf", "full", "setup1", "cache"), ("hinf", "full", "setup2", "cache")]
    assert tuning.tuned_options(result) == {
        "lqr": {"hands_off/setup1": {"torque_weight_scale": 0.3 * 3}, "hands_off/setup2": {"torque_weight_scale": 9.0}},
        "hinf": {"hands_off/setup1": {"performance_weight_scale": 0.3 * 4},
                 "hands_off/setup2": {"performance_weight_scale": 12.0}}}
    assert tuning.tuning_env(envs["hands_off/setup2"]) == make_config(setup="setup2", fidelity="full")


@pytest.mark.slow
def test_an_episode_costed_alone_keeps_its_seed(monkeypatch):
    """Nonlinear references are computed one episode per task: episode k keeps its seed SEED + k, as when the split
    is costed whole (the chunk's first seed, SEED + 0, gave another sensor noise to a policy that reads it)."""
    from dataclasses import replace

    from baselines import make

    env = replace(ENV, scenario="mixed", sensor_noise=0.05)
    scenarios = Split("validation", 3).scenarios()
    whole = validation.penalised_costs(env, lambda venv: make("lqr", venv), scenarios)
    for k in (1, 2):
        alone = validation.penalised_costs(env, lambda venv: make("lqr", venv), [scenarios[k]], episodes=[k])
        assert alone[0] == whole[k]
        first_seed = validation.penalised_costs(env, lambda venv: make("lqr", venv), [scenarios[k]])
        assert first_seed[0] != whole[k]  # the seed matters: the check above can fail
    seen = []
    monkeypatch.setattr(validation, "penalised_costs", lambda e, p, s, episodes=None: seen.append(list(episodes))
                        or np.ones(len(s)))
    validation.reference_costs(env, Split("validation", 3), indices=[2])
    assert seen == [[2], [2]]
