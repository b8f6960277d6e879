"""Sweeps on a real PostgreSQL server (.ci/run starts one and sets AARB_TEST_POSTGRES): two workers share one
study, and a worker killed mid-trial has its trial retried by the other through Optuna's heartbeat."""

import os
import signal
import time
import uuid

import optuna
import pytest
from distributed import aarb, finish, postgres_url, write_sweep_files

from agents.scale_out import studies
from agents.scale_out.sweep import load as load_study

pytestmark = [pytest.mark.slow, pytest.mark.integration]


@pytest.fixture
def url():
    return postgres_url()


def _complete(study):
    return study.get_trials(states=(optuna.trial.TrialState.COMPLETE,))


def test_two_workers_finish_the_budget_with_no_trial_lost_or_run_twice(tmp_path, url):
    config, space = write_sweep_files(tmp_path)
    name = f"pair-{uuid.uuid4().hex[:8]}"
    args = ("sweep", str(config), "--space", str(space), "--storage", url, "--study", name)
    first = aarb(*args, "--trials", "6", cwd=tmp_path)
    time.sleep(1.0)
    second = aarb(*args, "--trials", "6", cwd=tmp_path)  # the same budget given again is accepted
    logs = finish(first), finish(second)
    study = load_study(url, name)
    complete = _complete(study)
    assert len(complete) == 6 and sorted(t.user_attrs[studies.ORIGIN] for t in complete) == list(range(6))
    workers = {t.user_attrs[studies.WORKER]["pid"] for t in complete}
    assert workers == {first.pid, second.pid}, "both workers ran trials"
    assert all("surplus" not in t.user_attrs for t in complete) and all("worker done" in log for log in logs)


def test_a_worker_killed_mid_trial_has_its_trial_retried_by_the_other(tmp_path, url):
    config, space = write_sweep_files(tmp_path, steps=4096)
    name = f"kill-{uuid.uuid4().hex[:8]}"
    args = ("sweep", str(config), "--space", str(space), "--storage", url, "--study", name, "--heartbeat", "1")
    victim = aarb(*args, "--trials", "3", cwd=tmp_path)
    storage = studies.open_storage(url, 1)  # one connection pool for the whole wait, disposed at the end
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        time.sleep(0.5)
        try:
            running = optuna.load_study(study_name=name, storage=storage).get_trials(
                states=(optuna.trial.TrialState.RUNNING,))
        except KeyError:  # not created yet
            continue
        checkpoints = list(tmp_path.glob("runs/sweep-*/trial-*/seed-0/checkpoints/latest.json"))
        if running and studies.WORKER in running[0].user_attrs and checkpoints:
            break  # in the middle of its first trial's training
    else:
        pytest.fail("the first worker never started a trial")
    storage.engine.dispose()
    os.kill(victim.pid, signal.SIGKILL)  # no chance to clean up: only the heartbeat tells
    victim.wait()
    survivor = aarb(*args, cwd=tmp_path)
    finish(survivor)
    study = load_study(url, name, heartbeat_s=1)
    complete = _complete(study)
    failed = study.get_trials(states=(optuna.trial.TrialState.FAIL,))
    assert len(complete) == 3 and sorted(t.user_attrs[studies.ORIGIN] for t in complete) == [0, 1, 2]
    assert [t.user_attrs[studies.WORKER]["pid"] for t in failed] == [victim.pid]
    retry = next(t for t in complete if t.user_attrs[studies.ORIGIN] == failed[0].number)
    assert retry.number != failed[0].number and retry.params == failed[0].params
    assert retry.user_attrs[studies.WORKER]["pid"] == survivor.pid
