"""aarb sweep on the embedded journal: the search space's validation, the study's identity, the budget of
trials, a dead worker's trial retried, --status and --export."""

import json
import os
import signal
import time

import numpy as np
import optuna
import pytest
import yaml
from distributed import aarb, finish, output, write_sweep_files

from agents.config.experiment import load, parse
from agents.config.files import read_config
from agents.errors import ConfigError
from agents.scale_out import studies
from agents.scale_out.search_space import decode, encode, load_space, parse_space
from agents.scale_out.sweep import export, pooled_score, status_table
from agents.scale_out.sweep import load as load_study

CONFIG = "configs/ppo_mixed_in_loop.yaml"


def _space(params, **extra):
    return parse_space({"params": params, **extra}, "space.yaml", read_config(CONFIG))


def test_the_shipped_space_validates_and_its_first_trial_is_the_shipped_config():
    space = load_space("configs/sweeps/ppo_in_loop.yaml", read_config(CONFIG))
    values = space.config_values(read_config(CONFIG))
    config = load(CONFIG)
    assert values["algo.learning_rate"] == config.algo.params["learning_rate"]
    assert decode(values["policy.net_arch"]) == config.policy.net_arch
    assert values["policy.log_std_init"] == config.policy.log_std_init
    assert space.seeds >= 2 and space.enqueue_config


@pytest.mark.parametrize("params, extra, message", [
    ({"algo.learning_rate": {"type": "float", "low": 1e-3, "high": 1e-4}}, {}, r"low 0.001 >= high 0.0001"),
    ({"algo.learning_rate": {"type": "float", "low": 0.0, "high": 1e-3, "log": True}}, {}, r"low > 0 on a log scale"),
    ({"algo.learning_rate": {"type": "float", "low": 1e-4, "high": 2.0}}, {},
     r"params.algo.learning_rate: the value 2.0 does not make a valid config: .*out of range"),
    ({"algo.warp": {"type": "int", "low": 1, "high": 2}}, {}, r"algo.warp: unknown key"),
    ({"algo.n_epochs": {"type": "integer", "low": 1, "high": 2}}, {},
     r"params.algo.n_epochs.type: 'integer' is not allowed"),
    ({"policy.net_arch": {"type": "categorical", "choices": []}}, {}, r"choices: is empty"),
    ({"policy.net_arch": {"type": "categorical", "choices": [[64], [64]]}}, {}, r"repeats a value"),
    ({"seed": {"type": "int", "low": 0, "high": 9}}, {}, r"params.seed: is not a hyperparameter"),
    ({"eval.validation_episodes": {"type": "int", "low": 4, "high": 8}}, {}, r"is not a hyperparameter"),
    ({"algo.n_epochs": {"type": "int", "low": 1, "high": 4}}, {"pruner": {"name": "asha"}}, r"pruner.name: 'asha'"),
    ({"algo.n_epochs": {"type": "int", "low": 1, "high": 4}}, {"seeds": 0}, r"seeds: 0 is out of range"),
    ({}, {}, r"params: is empty"),
])
def test_a_malformed_search_space_names_the_key_and_what_is_allowed(params, extra, message):
    with pytest.raises(ConfigError, match=message):
        _space(params, **extra)


def test_categorical_choices_that_are_lists_reach_the_config_as_lists():
    assert encode([64, 64]) == "[64, 64]" and decode("[64, 64]") == [64, 64]
    assert encode(2048) == 2048 and decode(2048) == 2048
    space = _space({"policy.net_arch": {"type": "categorical", "choices": [[16], [32, 32]]}})
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
    trial = study.ask()
    value = space.params[0].suggest(trial)
    assert value in ([16], [32, 32]) and space.overrides(trial.params) == {"policy.net_arch": value}


def test_the_pooled_score_is_the_iqm_of_every_seed_and_episode_with_an_interval():
    scores = [np.array([0.1, 0.5, np.nan, 0.9]), np.array([0.2, 0.6, 0.3, 1.0])]
    value, interval = pooled_score(scores)
    pooled = [0.1, 0.5, 0.9, 0.2, 0.6, 1.0]  # episode 2 is not scored for seed 0: left out for both seeds
    assert interval.low <= value <= interval.high < 1.0
    from agents.protocol.aggregates import iqm

    assert value == pytest.approx(iqm(pooled))


def test_storage_errors_name_the_storage(tmp_path):
    with pytest.raises(ConfigError, match=r"unknown storage; allowed: a postgresql://"):
        studies.open_storage("redis://localhost/0")
    with pytest.raises(ConfigError, match=r"--storage postgresql://u:\*\*\*@127.0.0.1:1/x: cannot open the storage"):
        studies.open_storage("postgresql://u:secret@127.0.0.1:1/x")


def test_a_study_defined_otherwise_or_of_another_project_is_refused(tmp_path):
    storage = studies.open_storage(f"journal:{tmp_path / 's.journal'}")
    study, created = studies.open_study(storage, "s", {"kind": "sweep", "space_sha256": "a"})
    assert created
    again, created = studies.open_study(storage, "s", {"kind": "sweep", "space_sha256": "a"})
    assert not created and again.study_name == "s"
    with pytest.raises(ConfigError, match=r"exists with another space_sha256 \('a', this worker 'b'\)"):
        studies.open_study(storage, "s", {"kind": "sweep", "space_sha256": "b"})
    optuna.create_study(study_name="theirs", storage=storage)
    with pytest.raises(ConfigError, match=r"'theirs' is not an aarb-gym study"):
        studies.check_identity(optuna.load_study(study_name="theirs", storage=storage), {"kind": "sweep"}, wait_s=0.1)


def test_a_worker_takes_only_queued_slots_and_a_dead_workers_trial_is_queued_again(tmp_path):
    storage = studies.open_storage(f"journal:{tmp_path / 's.journal'}")
    study, _ = studies.open_study(storage, "s", {"kind": "test"})
    studies.queue_slots(study, 2)
    # a trial claimed by a process that no longer exists (a pid past the kernel's limit)
    trial = study.ask()
    studies.claim(trial)
    trial.suggest_float("x", 0.0, 1.0)
    trial.set_user_attr(studies.WORKER, {**studies.worker_record(trial.number), "pid": 2**22 + 7, "start": None})
    assert studies.retry_dead(study, log=lambda line: None) == 1
    states = [t.state.name for t in study.get_trials()]
    assert states == ["FAIL", "WAITING", "WAITING"]
    retried = study.get_trials()[2]
    assert retried.params == study.get_trials()[0].params and retried.user_attrs[studies.ORIGIN] == 0
    seen = []

    def objective(t):
        origin = studies.claim(t)
        seen.append((t.number, origin, t.suggest_float("x", 0.0, 1.0)))
        return 1.0

    assert studies.work(study, objective, log=lambda line: None) == 2
    assert sorted(n for n, _, _ in seen) == [1, 2]
    assert dict((n, o) for n, o, _ in seen)[2] == 0  # the retry keeps its origin (and its run directory)
    assert dict((n, x) for n, _, x in seen)[2] == study.get_trials()[0].params["x"]
    assert studies.progress(study) == {"fail": 1, "complete": 2}
    surplus = study.ask()  # past the budget: a trial that is not a slot is failed, never run
    with pytest.raises(studies.Surplus):
        studies.claim(surplus)


def test_a_trial_whose_worker_died_before_recording_itself_is_queued_again(tmp_path, monkeypatch):
    """Killed between taking its trial and claiming it: the trial runs with no worker record; after UNRECORDED_S it
    is failed and queued again (found by the fault matrix: the next worker waited for it for ever)."""
    storage = studies.open_storage(f"journal:{tmp_path / 's.journal'}")
    study, _ = studies.open_study(storage, "s", {"kind": "test"})
    studies.queue_slots(study, 1)
    study.ask()  # RUNNING, unclaimed
    assert studies.retry_dead(study, log=lambda line: None) == 0  # it may be recording itself this moment
    monkeypatch.setattr(studies, "UNRECORDED_S", 0.0)
    assert studies.retry_dead(study, log=lambda line: None) == 1
    assert [t.state.name for t in study.get_trials()] == ["FAIL", "WAITING"]


@pytest.mark.slow
@pytest.mark.integration
@pytest.mark.long
def test_two_journal_workers_finish_the_budget_once_and_a_killed_workers_trial_is_retried(tmp_path):
    config, space = write_sweep_files(tmp_path, steps=4096)
    journal = f"journal:{tmp_path / 'sweep.journal'}"
    first = aarb("sweep", str(config), "--space", str(space), "--trials", "4", "--storage", journal, cwd=tmp_path)
    handle = None
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:  # kill the first worker in the middle of its first trial
        time.sleep(0.5)
        try:
            handle = load_study(journal, "tiny--space")
        except ConfigError:
            continue
        running = handle.get_trials(states=(optuna.trial.TrialState.RUNNING,))
        if running and studies.WORKER in running[0].user_attrs \
                and list(tmp_path.glob("runs/sweep-*/trial-*/seed-0/checkpoints/latest.json")):
            break
    assert handle is not None, "the first worker never started a trial"
    os.kill(first.pid, signal.SIGKILL)
    first.wait()
    second = aarb("sweep", str(config), "--space", str(space), "--storage", journal, cwd=tmp_path)
    log = finish(second)
    assert "its worker (pid" in log and "queued again" in log
    study = load_study(journal, "tiny--space")
    complete = study.get_trials(states=(optuna.trial.TrialState.COMPLETE,))
    origins = [t.user_attrs[studies.ORIGIN] for t in complete]
    assert len(complete) == 4 and sorted(origins) == [0, 1, 2, 3]  # each slot once: none lost, none twice
    failed = study.get_trials(states=(optuna.trial.TrialState.FAIL,))
    assert len(failed) == 1 and failed[0].number in origins
    for t in complete:
        v = t.user_attrs["validation"]
        assert v["low"] <= t.value <= v["high"] and np.isfinite(t.value)
        run = tmp_path / "runs" / "sweep-tiny--space" / f"trial-{t.user_attrs[studies.ORIGIN]:04d}" / "seed-0"
        assert (run / "best" / "model.zip").is_file() and (run / "config.yaml").is_file()  # a normal run directory
    table = status_table(study)
    assert "| 0 | fail |" in table and "best: trial" in table
    out = export(study, tmp_path / "best.yaml")
    best = max(complete, key=lambda t: t.value)
    exported = parse(yaml.safe_load(out.read_text()), str(out))
    assert exported.algo.params["learning_rate"] == pytest.approx(best.params["algo.learning_rate"])
    assert out.read_text().startswith(f"# The best trial ({best.number})")
    assert json.loads(json.dumps(exported.to_dict()))  # a complete config, ready to train


@pytest.mark.long
@pytest.mark.integration
def test_the_sweep_command_reports_bad_input_without_a_traceback(tmp_path):
    config, space = write_sweep_files(tmp_path)
    bad = tmp_path / "bad_space.yaml"
    bad.write_text("params: {algo.learning_rate: {type: float, low: 1, high: 0}}\n")
    journal = f"journal:{tmp_path / 'j.journal'}"
    for args, message in (
        ([str(config), "--space", str(bad), "--trials", "2", "--storage", journal], "low 1 >= high 0"),
        ([str(config), "--space", str(space), "--storage", journal], "is new: give its budget with --trials N"),
        ([str(config), "--space", str(space), "--trials", "2", "--storage", "postgresql://a:b@127.0.0.1:1/x"],
         "cannot open the storage"),
        (["--export", "nope", "--storage", journal], "no study 'nope'"),
    ):
        process = aarb("sweep", *args, cwd=tmp_path)
        text = output(process, timeout=120)
        assert process.returncode == 2 and message in text and "Traceback" not in text, text
