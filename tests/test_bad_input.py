"""Bad input to the commands and the envs: one clear line naming the bad value and what is allowed, exit status 2,
no traceback, no secret printed - and nothing started before the input is known to be good."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_runs import run_cli

from agents.scale_out.studies import check_url, redact, scrub, secrets

REPO = Path(__file__).resolve().parents[1]
PASSWORDS = {
    "postgresql://u@127.0.0.1:1/db?password=secret": "secret",
    "postgresql://u:pa@ssw0rd@127.0.0.1:1/db": "ssw0rd",
    "postgresql://u:hunter2@127.0.0.1:1/db?sslmode=disable": "hunter2",
    "postgresql://u:p%40ss@127.0.0.1:1/db?sslpassword=zz9": "zz9",
}


@pytest.mark.parametrize("url, password", PASSWORDS.items())
def test_redact_leaves_no_part_of_a_password(url, password):
    assert password not in redact(url) and "***" in redact(url)
    assert redact(url).startswith("postgresql://u")
    assert password in secrets(url) or any(password in s for s in secrets(url))
    assert password not in scrub(f"could not connect with {url}; host {password}@127.0.0.1", url)


def test_redact_keeps_what_is_not_secret():
    assert redact("postgresql://u@h:5432/db?sslmode=require") == "postgresql://u@h:5432/db?sslmode=require"
    assert redact("postgresql://u:x@h/db?password=y&sslmode=require") == \
        "postgresql://u:***@h/db?password=***&sslmode=require"
    assert secrets("journal:runs/optuna.journal") == []


def test_a_raw_at_in_the_password_is_refused_before_connecting():
    with pytest.raises(Exception, match="percent-encode") as error:
        check_url("postgresql://u:pa@ssw0rd@127.0.0.1:1/db")
    assert "ssw0rd" not in str(error.value)
    assert check_url("postgresql://u:pa%40ssw0rd@127.0.0.1:1/db")


@pytest.mark.parametrize("url, password", PASSWORDS.items())
def test_no_command_prints_a_password_of_an_unreachable_server(capsys, url, password):
    status, out = run_cli(capsys, "sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "2", "--storage", url)
    assert status == 2
    assert password not in out, out
    assert "Traceback" not in out and "--storage" in out


@pytest.mark.parametrize("argv", [
    ["train", "ppo_bump", "--set", "output_dir={file}", "--set", "total_timesteps=64"],
    ["bench", "--quick", "--output-dir", "{file}"],
    ["bench", "--quick", "--output-dir", "{file}/below"],
    ["eval", "--policies", "passive", "--out-dir", "{file}"],
    ["analyze", "--out-dir", "{file}"],
    ["reproduce", "--out-dir", "{file}", "--cases", "5.1.1", "--no-figures"],
    ["sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "1", "--output-dir", "{file}"],
    ["sweep", "--export", "s", "--output", "{dir}"],
    ["train", "--resume", "{file}"],
    ["sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "1", "--storage", "journal:{file}/x.journal"],
    ["bench", "--status", "{file}"],
    ["bench", "--resume", "{dir}/missing"],
])
def test_an_output_path_that_is_a_file_is_refused(tmp_path, capsys, argv):
    (tmp_path / "afile").write_text("not a directory")
    argv = [a.format(file=tmp_path / "afile", dir=tmp_path) for a in argv]
    status, out = run_cli(capsys, *argv)
    assert status == 2, out
    assert "error:" in out and "Traceback" not in out
    assert str(tmp_path) in out
    assert (tmp_path / "afile").read_text() == "not a directory"


@pytest.mark.parametrize("argv, value", [
    (["sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "0"], "0"),
    (["sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "-1"], "-1"),
    (["sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "three"], "three"),
    (["sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "2", "--seeds", "0"], "0"),
    (["bench", "--quick", "--seeds", "0"], "0"),
    (["sweep", "ppo_bump", "--space", "ppo_in_loop", "--trials", "2", "--heartbeat", "0"], "0"),
    (["eval", "--seeds", "0"], "0"),
    (["eval", "--heldout", "-2"], "-2"),
    (["eval", "--workers", "0"], "0"),
])
def test_counts_below_their_minimum_are_refused(tmp_path, capsys, monkeypatch, argv, value):
    monkeypatch.chdir(tmp_path)
    status, out = run_cli(capsys, *argv)
    assert status == 2 and value in out and "allowed: an integer >=" in out, out
    assert not (tmp_path / "runs").exists()  # no study, no run directory


def test_a_benchmark_with_an_unknown_policy_is_refused_before_training(tmp_path, capsys):
    benchmark = tmp_path / "bench.yaml"
    benchmark.write_text(
        f"seeds: 1\nvalidation: {{episodes: 2}}\noutput_dir: {tmp_path / 'runs'}\n"
        "suite: {scenarios: [bump], heldout: 0, setups: [setup1], drivers: [hands_off], fidelities: [design], "
        "seeds: 1, policies: [passive, no_such_policy]}\n"
        f"agents:\n  - {{label: ppo, config: {REPO / 'configs' / 'ppo_bump.yaml'}, total_timesteps: 64}}\n")
    status, out = run_cli(capsys, "bench", str(benchmark))
    assert status == 2 and "no_such_policy" in out and "suite.policies" in out, out
    assert not (tmp_path / "runs").exists()


def test_an_agent_label_that_is_a_suite_policy_is_refused(tmp_path, capsys):
    benchmark = tmp_path / "bench.yaml"
    benchmark.write_text(
        "seeds: 1\nvalidation: {episodes: 2}\n"
        "suite: {scenarios: [bump], heldout: 0, setups: [setup1], drivers: [hands_off], fidelities: [design], "
        f"seeds: 1, policies: [passive, 'mine={tmp_path}']}}\n"
        f"agents:\n  - {{label: mine, config: {REPO / 'configs' / 'ppo_bump.yaml'}, total_timesteps: 64}}\n")
    status, out = run_cli(capsys, "bench", str(benchmark))
    assert status == 2 and "mine" in out, out


@pytest.fixture
def vector():
    from aarb_env.envs.vector import AARBVectorEnv

    env = AARBVectorEnv(num_envs=2, fidelity="design")
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("action", ["x", ["left", "right"], [[1.0], [None]], np.zeros((2, 1), dtype=complex)])
def test_a_vector_action_that_is_not_numbers_is_named(vector, action):
    with pytest.raises(ValueError, match=r"action must be real numbers, got .* allowed: floats in \[-1, 1\]"):
        vector.step(action)


@pytest.mark.parametrize("seed", [1.5, "7", -1, True, [1, 2.5], [0]])
def test_a_vector_seed_that_is_not_a_seed_is_named(vector, seed):
    with pytest.raises(ValueError, match=r"reset\(seed=.*allowed: None, an integer >= 0|got 1 seeds for 2 envs"):
        vector.reset(seed=seed)


def test_a_vector_seed_list_may_leave_cars_unseeded(vector):
    vector.reset(seed=[3, None])


@pytest.mark.parametrize("action", ["x", "0.5", [None]])
def test_a_scalar_action_that_is_not_numbers_is_named(action):
    import gymnasium as gym

    import aarb_env  # noqa: F401  (registers the ids)

    env = gym.make("AARB/Bump-v2")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be real numbers"):
        env.step(action)


def test_the_command_line_never_shows_a_traceback_for_an_os_error(tmp_path):
    """As a user runs it: a subprocess, an output directory under a file."""
    (tmp_path / "afile").write_text("")
    result = subprocess.run([sys.executable, "-m", "agents.cli", "analyze", "--out-dir", str(tmp_path / "afile" / "x")],
                            capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "is a file" in result.stderr
