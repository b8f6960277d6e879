"""Training from configs: TensorBoard tags, checkpoints, interrupt and resume, config errors."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from aarb_env.episode.observation import observation_names
from agents.config.experiment import ConfigError, load
from agents.config.shipped import is_base
from agents.protocol.splits import Split
from agents.training.features import observation_indices
from agents.training.policy import AgentPolicy
from agents.training.train import resume, train

TINY = ["total_timesteps=2048", "num_envs=8", "eval.every_steps=1024", "eval.scenarios=[bump]",
        "eval.baselines=[passive, lqr]", "eval.figure_scenario=bump", "checkpoint_every_steps=1024",
        "eval.validation_episodes=4"]
TINY_PPO = TINY + ["algo.n_steps=64", "algo.batch_size=256", "algo.n_epochs=2"]
TINY_SAC = TINY + ["algo.learning_starts=256", "algo.batch_size=64", "algo.buffer_size=5000", "num_envs=4"]


def _tags(folder: Path) -> set[str]:
    tags = set()
    for events in folder.glob("events.out.tfevents.*"):
        accumulator = EventAccumulator(str(events))
        accumulator.Reload()
        tags |= set(accumulator.Tags()["scalars"])
    return tags


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.parametrize("config_file, overrides", [("configs/ppo_mixed_hands_off.yaml", TINY_PPO),
                                                    ("configs/sac_mixed_in_loop.yaml", TINY_SAC)])
@pytest.mark.long
def test_tiny_run_writes_kpis_and_reference_lines(tmp_path, config_file, overrides):
    config = load(config_file, overrides + [f"output_dir={tmp_path}"])
    run_dir = train(config, progress_bar=False, log=lambda line: None)
    agent_tags = _tags(run_dir / "tb" / "agent")
    for tag in ("eval/bump/peak_roll_deg", "eval/bump/rms_yaw_rate_error_degps", "eval/bump/peak_lateral_deviation_m",
                "eval/bump/rms_steering_wheel_torque_nm", "eval/bump/roll_torque_energy_kn2m2s", "eval/bump/return",
                "eval/monitor_ratio", "validation/iqm"):
        assert tag in agent_tags
    assert any(t.startswith("rewards/bump/") for t in agent_tags)
    for reference in ("passive", "lqr", "clairvoyant"):
        assert "eval/bump/peak_roll_deg" in _tags(run_dir / "tb" / f"reference_{reference}")
    ratios, validation = {}, {}
    for reference in ("passive", "clairvoyant"):
        accumulator = EventAccumulator(str(next((run_dir / "tb" / f"reference_{reference}").glob("events.*"))))
        accumulator.Reload()
        ratios[reference] = accumulator.Scalars("eval/monitor_ratio")[0].value
        validation[reference] = accumulator.Scalars("validation/iqm")[0].value
    assert ratios["clairvoyant"] == pytest.approx(1.0) and ratios["passive"] > 1.0  # ratios to the floor
    assert validation == {"passive": pytest.approx(0.0), "clairvoyant": pytest.approx(1.0)}  # normalised scores
    assert (run_dir / "final" / "model.zip").is_file() and (run_dir / "best" / "model.zip").is_file()
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["steps"] >= 2048 and summary["env_steps_per_s"] > 0
    split = Split("validation", 4)
    assert summary["validation_sha256"] == split.sha256
    # the checkpoint is chosen on the validation split, recorded with its hash; every evaluation is kept
    selection = json.loads((run_dir / "best" / "selection.json").read_text())
    history = json.loads((run_dir / "validation.json").read_text())
    assert selection["split_sha256"] == history["split_sha256"] == split.sha256
    assert (selection["validation_iqm"] == max(e["iqm"] for e in history["evaluations"])
            == summary["best_validation_iqm"])
    assert len(history["evaluations"]) >= 3 and all(len(e["scores"]) == 4 for e in history["evaluations"])
    assert json.loads((run_dir / "splits.json").read_text())["validation"]["episodes"] == split.manifest()["episodes"]
    AgentPolicy.load(run_dir)  # loadable as a policy


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_resume_continues_from_the_saved_step_count(tmp_path):
    config = load("configs/sac_mixed_hands_off.yaml", TINY_SAC + [f"output_dir={tmp_path}", "total_timesteps=1024"])
    run_dir = train(config, progress_bar=False, log=lambda line: None)
    first = json.loads((run_dir / "checkpoints" / "latest.json").read_text())
    assert first["steps"] >= 1024 and "replay_buffer" in first
    # ask for more steps in the resolved config, then resume
    text = (run_dir / "config.yaml").read_text().replace("total_timesteps: 1024", "total_timesteps: 2048")
    (run_dir / "config.yaml").write_text(text)
    resume(run_dir, progress_bar=False, log=lambda line: None)
    second = json.loads((run_dir / "checkpoints" / "latest.json").read_text())
    assert second["steps"] >= 2048 > first["steps"]
    assert (json.loads((run_dir / "best" / "selection.json").read_text())["split_sha256"]
            == Split("validation", 4).sha256)


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_a_resumed_run_does_not_keep_a_best_model_chosen_on_another_split(tmp_path):
    config = load("configs/sac_mixed_hands_off.yaml", TINY_SAC + [f"output_dir={tmp_path}", "total_timesteps=1024"])
    run_dir = train(config, progress_bar=False, log=lambda line: None)
    other = Split("validation", 4, seed=2**33)
    text = (run_dir / "config.yaml").read_text().replace("total_timesteps: 1024", "total_timesteps: 1536")
    (run_dir / "config.yaml").write_text(text.replace("validation_episodes: 4",
                                                      f"validation_episodes: 4\n  validation_seed: {other.seed}"))
    lines = []
    resume(run_dir, progress_bar=False, log=lines.append)
    assert any("chosen on another split" in line for line in lines)
    selection = json.loads((run_dir / "best" / "selection.json").read_text())
    history = json.loads((run_dir / "validation.json").read_text())
    assert selection["split_sha256"] == history["split_sha256"] == other.sha256 != Split("validation", 4).sha256
    assert [e["step"] for e in history["evaluations"]] == [1536]  # the other split's history starts afresh


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_sigint_leaves_a_loadable_checkpoint(tmp_path):
    args = [sys.executable, "-m", "agents.cli", "train", "configs/ppo_mixed_hands_off.yaml",
            *[f"--set={o}" for o in TINY_PPO], "--set=total_timesteps=10000000", f"--set=output_dir={tmp_path}"]
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env={**os.environ, "PYTHONUNBUFFERED": "1"})
    deadline = time.time() + 120
    while time.time() < deadline and not list(tmp_path.glob("*/checkpoints/latest.json")):
        time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "interrupted at step" in out and "Traceback" not in err
    run_dir = next(tmp_path.iterdir())
    entry = json.loads((run_dir / "checkpoints" / "latest.json").read_text())
    AgentPolicy.load(run_dir / "checkpoints" / entry["model"])


@pytest.mark.parametrize("overrides, message", [
    (["algo.learnin_rate=0.1"], r"algo\.learnin_rate: unknown key; allowed:"),
    (["algo.learning_rate=fast"], r"algo\.learning_rate: must be int or float, got str 'fast'"),
    (["num_envs=0"], r"num_envs: 0 is out of range; allowed \[1, 4096\]"),
    (["env.kwargs.driver=robot"], r"env\.kwargs: driver='robot' is not allowed"),
    (["eval.scenarios=[moon]"], r"eval\.scenarios\[0\]: 'moon' is not allowed"),
])
def test_bad_configs_name_the_key(overrides, message):
    with pytest.raises(ConfigError, match=r"configs/ppo_mixed_hands_off\.yaml: " + message):
        load("configs/ppo_mixed_hands_off.yaml", overrides)


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_policy_observation_feeds_the_network_a_subset(tmp_path):
    names = ["roll", "yaw_rate", "steering_wheel_torque"]
    config = load("configs/ppo_mixed_in_loop.yaml",
                  TINY_PPO + [f"output_dir={tmp_path}", f"policy.observation={names}"])
    assert config.to_dict()["policy"]["observation"] == names
    run_dir = train(config, progress_bar=False, log=lambda line: None)
    assert "eval/monitor_ratio" in _tags(run_dir / "tb" / "reference_lqr")  # the env still observes every state
    agent = AgentPolicy.load(run_dir)
    extractor = agent.model.policy.features_extractor
    full = observation_names(config.env)
    assert extractor.indices == [full.index(n) for n in names] and extractor.features_dim == 3
    obs = np.zeros(len(full), dtype=np.float32)
    changed = obs.copy()
    changed[full.index("z")] = 5.0  # an entry the network does not see
    assert agent.predict(obs)[0] == agent.predict(changed)[0]
    with pytest.raises(ConfigError, match=r"policy\.observation\[0\]: 'warp' is not allowed"):
        load("configs/ppo_mixed_in_loop.yaml", ["policy.observation=[warp]"])
    preview = load("configs/ppo_mixed_hands_off_preview.yaml", ["policy.observation=[roll, preview]"])
    assert len(observation_indices(preview.env, preview.policy.observation)) == 1 + 20


def test_overrides_parse_numbers_the_way_users_type_them():
    config = load("configs/ppo_mixed_hands_off.yaml", ["algo.learning_rate=1e-4", "eval.scenarios=[bump, bank]"])
    assert config.algo.params["learning_rate"] == 1e-4 and config.eval.scenarios == ["bump", "bank"]


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_cli_reports_bad_configs_without_a_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("env: {id: AARB/Bump-v2}\nalgo: {name: ppo, n_stepz: 4}\n")
    for args in ([str(bad)], ["does/not/exist.yaml"]):
        out = subprocess.run([sys.executable, "-m", "agents.cli", "train", *args], capture_output=True, text=True)
        assert out.returncode == 2
        assert "Traceback" not in out.stderr
        assert ("algo.n_stepz: unknown key" in out.stderr) or ("no such config file" in out.stderr)


def test_every_shipped_config_validates():
    for path in Path("configs").glob("*.yaml"):
        if path.name.startswith("benchmark") or is_base(path.stem):
            continue
        config = load(path)
        assert config.total_timesteps > 0 and config.eval.scenarios


@pytest.mark.integration
@pytest.mark.slow
def test_a_checkpoint_holds_the_update_of_the_experience_before_it(tmp_path):
    """A checkpoint is taken after the update that used the steps before it: the 1024-step checkpoint of a longer
    run is the model of a run that stopped at 1024 steps, so a run resumed from its last checkpoint skips no update
    (SB3's CheckpointCallback saved before that update: this test failed with it)."""
    import torch

    from agents.io import checkpoint_file

    tiny = [o for o in TINY_PPO if not o.startswith(("total_timesteps", "checkpoint_every_steps", "eval."))] + [
        "eval.every_steps=100000", "eval.scenarios=[bump]", "eval.baselines=[passive]", "eval.figure_scenario=bump",
        "eval.validation_episodes=2", "checkpoint_every_steps=1024", "seed=5"]

    def weights(model_zip):
        from stable_baselines3 import PPO

        return {k: v.clone() for k, v in PPO.load(str(model_zip), device="cpu").policy.state_dict().items()}

    short = train(load("configs/ppo_bump.yaml", tiny + ["total_timesteps=1024", f"output_dir={tmp_path / 'a'}"]))
    long = train(load("configs/ppo_bump.yaml", tiny + ["total_timesteps=1536", f"output_dir={tmp_path / 'b'}"]))
    expected = weights(short / "final" / "model.zip")
    got = weights(checkpoint_file(long / "checkpoints", "", 1024, "zip"))
    assert expected.keys() == got.keys()
    assert all(torch.equal(expected[k], got[k]) for k in expected)
