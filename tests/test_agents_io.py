"""agents.io: atomic writes, run-directory names, checkpoint manifests; a run killed with SIGKILL in the middle of
writing a checkpoint resumes from the previous complete one."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from agents.io import (
    CHECKPOINTS,
    MANIFEST,
    discard_partial_writes,
    new_run_dir,
    read_checkpoint,
    save_checkpoint,
    write_atomic,
    write_atomic_text,
)


class FakeModel:
    """What save_checkpoint uses of a stable-baselines3 model (the step count, save, its buffer)."""

    def __init__(self, steps: int, buffer: bool = True):
        self.num_timesteps, self.replay_buffer = steps, (object() if buffer else None)

    def save(self, handle) -> None:
        handle.write(f"model at {self.num_timesteps}".encode())

    def save_replay_buffer(self, handle) -> None:
        handle.write(f"buffer at {self.num_timesteps}".encode())

    def get_vec_normalize_env(self):
        return None


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "a" / "file.txt"
    write_atomic_text(path, "old")

    def half_then_fail(tmp: Path) -> None:
        tmp.write_text("new, half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomic(path, half_then_fail)
    assert path.read_text() == "old" and sorted(p.name for p in path.parent.iterdir()) == ["file.txt"]


def test_run_directories_get_a_timestamp_a_tag_and_a_suffix_when_taken(tmp_path, monkeypatch):
    first = new_run_dir(tmp_path / "runs", "ppo")
    assert re.fullmatch(r"ppo-\d{8}-\d{6}", first.name) and first.is_dir()
    monkeypatch.setattr(time, "strftime", lambda fmt: "20260102-030405")  # one second for every call below
    names = [new_run_dir(tmp_path / "runs", "bench", tag="quick").name for _ in range(3)]
    assert names == ["bench-20260102-030405-quick", "bench-20260102-030405-quick-2", "bench-20260102-030405-quick-3"]
    for name in ("", "a/b"):
        with pytest.raises(ValueError, match="run name"):
            new_run_dir(tmp_path, name)


def test_the_manifest_names_the_newest_complete_checkpoint_and_old_buffers_go(tmp_path):
    first = save_checkpoint(FakeModel(100), tmp_path)
    second = save_checkpoint(FakeModel(200), tmp_path)
    assert read_checkpoint(tmp_path) == second and second.steps == 200
    assert second.model.name == "model_200_steps.zip" and second.model.read_bytes() == b"model at 200"
    assert second.replay_buffer.name == "model_replay_buffer_200_steps.pkl" and second.vecnormalize is None
    assert first.model.is_file() and not first.replay_buffer.exists()  # models stay, superseded buffers go
    folder = tmp_path / CHECKPOINTS
    assert not [p for p in folder.iterdir() if p.name.startswith(".")]  # no temporaries left


def test_a_manifest_naming_a_missing_file_or_unreadable_is_an_error_naming_it(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        read_checkpoint(tmp_path)
    checkpoint = save_checkpoint(FakeModel(100, buffer=False), tmp_path)
    checkpoint.model.unlink()
    with pytest.raises(ValueError, match=r"latest\.json: names files that are missing: .*model_100_steps\.zip"):
        read_checkpoint(tmp_path)
    (tmp_path / CHECKPOINTS / MANIFEST).write_text("{not json")
    with pytest.raises(ValueError, match=r"latest\.json: not a checkpoint manifest"):
        read_checkpoint(tmp_path)


def test_partial_writes_of_a_killed_process_are_discarded(tmp_path):
    (tmp_path / ".model_5_steps.zip.tmp-123").write_bytes(b"PK half")
    os.mkfifo(tmp_path / ".model_6_steps.zip.tmp-124")
    (tmp_path / "model_4_steps.zip").write_bytes(b"complete")
    gone = discard_partial_writes(tmp_path)
    assert [p.name for p in gone] == [".model_5_steps.zip.tmp-123", ".model_6_steps.zip.tmp-124"]
    assert [p.name for p in tmp_path.iterdir()] == ["model_4_steps.zip"]
    assert discard_partial_writes(tmp_path / "missing") == []


TINY_RUN = ["total_timesteps=2048", "num_envs=8", "algo.n_steps=64", "algo.batch_size=256", "algo.n_epochs=2",
            "checkpoint_every_steps=512", "eval.every_steps=100000", "eval.scenarios=[bump]",
            "eval.baselines=[passive]", "eval.figure_scenario=bump"]


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.long
def test_a_run_killed_while_writing_a_checkpoint_resumes_from_the_previous_complete_one(tmp_path):
    """The second checkpoint's temporary file is a FIFO: the trainer blocks in the middle of writing it (the
    test reads its first bytes, then stops reading), and is killed there with SIGKILL."""
    args = [sys.executable, "-m", "agents.cli", "train", "configs/ppo_bump.yaml", *[f"--set={o}" for o in TINY_RUN],
            f"--set=output_dir={tmp_path}"]
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and not list(tmp_path.glob("*/config.yaml")):
            time.sleep(0.05)
        run_dir = next(tmp_path.glob("*/config.yaml")).parent
        (run_dir / CHECKPOINTS).mkdir(exist_ok=True)
        fifo = run_dir / CHECKPOINTS / f".model_1024_steps.zip.tmp-{process.pid}"
        os.mkfifo(fifo)
        reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
        head = b""
        while time.time() < deadline and not head and process.poll() is None:
            try:
                head = os.read(reader, 2)
            except BlockingIOError:
                pass
            time.sleep(0.01)
        assert head == b"PK", "the trainer did not start writing its second checkpoint"  # a zip archive begins
        assert read_checkpoint(run_dir).steps == 512  # the first checkpoint is complete
        os.kill(process.pid, signal.SIGKILL)
        process.communicate(timeout=60)
        os.close(reader)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == -signal.SIGKILL
    assert read_checkpoint(run_dir).steps == 512 and not (run_dir / CHECKPOINTS / "model_1024_steps.zip").exists()

    out = subprocess.run([sys.executable, "-m", "agents.cli", "train", "--resume", str(run_dir)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert f"resuming {run_dir} at step 512" in out.stdout
    final = read_checkpoint(run_dir)
    assert final.steps >= 2048 and (run_dir / "final" / "model.zip").is_file()
    assert not fifo.exists() and json.loads((run_dir / "summary.json").read_text())["steps"] == final.steps
