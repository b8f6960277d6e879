"""The evaluation protocol's splits, validation scores and tuned baselines: frozen, hashed, disjoint."""

import re

import numpy as np
import pytest
import yaml

from aarb_env.episode.config import make_config
from aarb_env.physics.scenarios import describe
from agents.bench.benchmark import load_benchmark
from agents.config.experiment import ConfigError, load
from agents.evaluation.suite import parse_suite
from agents.evaluation.tuning import GRID, tune
from agents.protocol.splits import SPLIT_ENTROPY, TRAINING_ENTROPY_BOUND, Split, check_disjoint
from agents.protocol.validation import ValidationSet, load_references, reference_key
from agents.training.vec_env import FleetVecEnv


def test_a_split_is_frozen_and_its_hash_names_its_episodes():
    a, b = Split("validation", 6), Split("validation", 6)
    assert [describe(s) for s in a.scenarios()] == [describe(s) for s in b.scenarios()]
    assert a.sha256 == b.sha256 and len(a.sha256) == 64
    assert Split("validation", 7).sha256 != a.sha256  # one more episode, another hash
    assert Split("validation", 7).manifest()["episodes"][:6] == a.manifest()["episodes"]  # a prefix: the same episodes
    assert len(set(a.manifest()["episodes"])) == 6  # distinct episodes


def test_validation_test_and_training_episodes_are_disjoint():
    validation, test = Split("validation", 64), Split("test", 64)
    check_disjoint(validation, test, training_seeds=range(10))
    assert not set(validation.manifest()["episodes"]) & set(test.manifest()["episodes"])
    # training car i of a run with seed s draws from SeedSequence(s + i): below every split's entropy
    assert max(SPLIT_ENTROPY.values()) > min(SPLIT_ENTROPY.values()) >= TRAINING_ENTROPY_BOUND > (2**31 - 1) + 4095
    venv = FleetVecEnv(make_config(scenario="mixed"), num_envs=4, seed=2**31 - 1 - 3)
    entropies = [rng.bit_generator.seed_seq.entropy for rng in venv._rngs]
    assert max(entropies) < TRAINING_ENTROPY_BOUND
    # and what training cars draw is not in the splits (their first episodes, as EpisodeSource draws them)
    from aarb_env.physics.scenarios import make_scenario

    drawn = {describe(make_scenario("mixed", np.random.default_rng(s).spawn(1)[0])) for s in range(200)}
    assert not drawn & set(validation.manifest()["episodes"]) and not drawn & set(test.manifest()["episodes"])


def test_overlapping_or_clashing_splits_are_refused_by_name():
    validation = Split("validation", 8)
    with pytest.raises(ValueError, match=r"validation split's seed 4294967297 is the test split's"):
        check_disjoint(validation, Split("test", 8, seed=validation.entropy))
    with pytest.raises(ValueError, match=r"seed 12 clashes with the training seeds; "
                                         r"allowed: an integer in \[2147487744"):
        Split("test", 8, seed=12)
    with pytest.raises(ValueError, match=r"count 0; allowed: an integer in \[1, 4096\]"):
        Split("validation", 0)
    with pytest.raises(ValueError, match=r"split 'train'; allowed: \['validation', 'test'\]"):
        Split("train", 3)


def _bench_file(tmp_path, **changes):
    data = yaml.safe_load(open("configs/benchmark.yaml"))
    data.update(changes)
    path = tmp_path / "bench.yaml"
    path.write_text(yaml.safe_dump(data))
    for name in ("ppo_mixed_hands_off.yaml", "ppo_mixed_in_loop.yaml", "sac_mixed_hands_off.yaml",
                 "sac_mixed_in_loop.yaml", "ppo_mixed_hands_off_preview.yaml", "base_ppo.yaml"):
        (tmp_path / name).write_text(open(f"configs/{name}").read())
    return path


def test_a_benchmark_whose_validation_set_overlaps_the_test_set_is_refused(tmp_path):
    suite = yaml.safe_load(open("configs/benchmark.yaml"))["suite"]
    path = _bench_file(tmp_path, validation={"episodes": 12, "seed": 2**32 + 9},
                       suite={**suite, "heldout_seed": 2**32 + 9})
    with pytest.raises(ConfigError, match=re.escape("validation: the validation split's seed 4294967305 "
                                                    "is the test split's")):
        load_benchmark(path)
    with pytest.raises(ConfigError, match=re.escape("validation.seed: split 'validation': seed 3 clashes "
                                                    "with the training seeds")):
        load_benchmark(_bench_file(tmp_path, validation={"episodes": 12, "seed": 3}))


@pytest.mark.parametrize("seeds, message", [(0, "--seeds: seeds: 0; allowed: a number of training seeds in [1, 1000]"),
                                            (-2, "--seeds: seeds: -2; allowed")])
def test_bad_seed_counts_name_the_value(seeds, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        load_benchmark("configs/benchmark.yaml", seeds=seeds)


def test_the_default_benchmark_trains_three_seeds_per_agent_and_tunes_on_validation():
    bench = load_benchmark("configs/benchmark.yaml")
    assert len(bench.seeds) >= 3 and bench.suite.heldout >= 1 and set(bench.tune) == set(GRID)
    for label_setup in {(t.label, t.env.driver, t.env.setup) for t in bench.trainings}:
        runs = [t for t in bench.trainings if (t.label, t.env.driver, t.env.setup) == label_setup]
        assert sorted(t.seed for t in runs) == list(bench.seeds)
        assert all(t.config["seed"] == t.seed and t.name.endswith(f"_s{t.seed}") for t in runs)
        assert all(t.config["eval"]["validation_episodes"] == bench.validation.count for t in runs)
    check_disjoint(bench.validation, bench.suite.test_split, bench.seeds)
    assert len(load_benchmark("configs/benchmark.yaml", seeds=10).seeds) == 10  # aarb bench --seeds 10


def test_a_suite_with_heldout_episodes_drives_the_test_split():
    suite = parse_suite({"scenarios": ["bump"], "setups": ["setup1"], "drivers": ["in_loop"], "fidelities": ["design"],
                         "heldout": 3})
    cells = suite.cells()
    assert [c.scenario for c in cells] == ["bump", "heldout"]
    assert suite.cell_seeds(cells[1]) == [0, 1, 2] and suite.cell_scenarios(cells[1]) == Split("test", 3).scenarios()
    assert suite.manifests()["test_heldout"]["sha256"] == Split("test", 3).sha256
    with pytest.raises(ConfigError, match="heldout_seed: split 'test': seed 5 clashes"):
        parse_suite({"heldout": 2, "heldout_seed": 5})


def test_training_configs_validate_the_validation_split():
    with pytest.raises(ConfigError, match="eval.validation_seed: split 'validation': seed 7 clashes"):
        load("configs/ppo_mixed_in_loop.yaml", ["eval.validation_seed=7"])
    with pytest.raises(ConfigError, match=r"eval.validation_episodes: 0 is out of range; allowed \[1, 4096\]"):
        load("configs/ppo_mixed_in_loop.yaml", ["eval.validation_episodes=0"])


@pytest.mark.long
@pytest.mark.slow
def test_validation_scores_put_passive_at_0_and_the_floor_at_1_and_cache_the_references(tmp_path):
    env = make_config(scenario="mixed", driver="hands_off", setup="setup1")
    split = Split("validation", 4)
    validation = ValidationSet.build(env, split, tmp_path)
    assert (tmp_path / f"{reference_key(env, split)}.pkl").is_file()
    import baselines

    passive, scores, _ = validation.score(lambda venv: baselines.make("passive", venv))
    floor, floor_scores, _ = validation.score(lambda venv: baselines.make("clairvoyant", venv))
    assert passive == pytest.approx(0.0, abs=1e-12) and floor == pytest.approx(1.0, abs=1e-9)
    assert np.isnan(scores[~validation.valid]).all()
    again = load_references(env, split, tmp_path)  # from the cache: the same numbers
    assert all(np.array_equal(again[k], validation.references[k]) for k in again)


@pytest.mark.long
@pytest.mark.slow
def test_tuning_picks_the_best_validation_iqm_of_the_grid(tmp_path):
    env = make_config(scenario="mixed", driver="hands_off", setup="setup1", fidelity="full")
    result = tune("lqr", env, Split("validation", 4), tmp_path)
    assert result["option"] == "torque_weight_scale" and len(result["iqm"]) == len(result["values"])
    best = max(s for s in result["iqm"] if s is not None)
    assert result["iqm"][result["values"].index(result["best"])] == best
    with pytest.raises(ValueError, match=r"baseline 'passive' has no tuning grid; tunable: \['lqr'"):
        tune("passive", env, Split("validation", 4))
