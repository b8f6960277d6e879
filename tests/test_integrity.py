"""Nothing lost, nothing trusted that should not be: one command per directory (lock files, stale ones taken over),
checksums on what a later run reuses (cells, references, tuning, checkpoints, DAgger data) and a full disk (a real
small tmpfs where this machine lets the tests mount one, and an injected ENOSPC) ending in one line naming the file
with every earlier result intact."""

import errno
import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_runs import run_cli
from test_agents_io import FakeModel

from agents import io as agents_io
from agents.io import (
    LOCK,
    CorruptCheckpoint,
    DirectoryInUse,
    exclusive,
    read_checkpoint,
    read_sealed,
    save_checkpoint,
    write_sealed,
)

REPO = Path(__file__).resolve().parents[1]
EVAL = ["eval", "--scenarios", "bump", "--setups", "setup1", "--drivers", "hands_off", "--fidelities", "design",
        "--seeds", "1", "--heldout", "0", "--workers", "1"]


# --- one command per directory --------------------------------------------------------------------------------

def test_a_live_owner_keeps_its_directory(tmp_path):
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        record = {**agents_io.process_record(other.pid), "command": "aarb eval", "since": "then"}
        (tmp_path / LOCK).write_text(json.dumps(record))
        with pytest.raises(DirectoryInUse, match=rf"{tmp_path} is being written by 'aarb eval' \(pid {other.pid}"):
            with exclusive(tmp_path):
                pass
        assert json.loads((tmp_path / LOCK).read_text())["pid"] == other.pid  # not taken
    finally:
        other.kill()
        other.wait()
    with exclusive(tmp_path, "mine"):  # its owner gone, the lock is stale: taken over
        assert json.loads((tmp_path / LOCK).read_text())["pid"] == os.getpid()
    assert not (tmp_path / LOCK).exists()


def test_a_reused_pid_is_another_process(tmp_path):
    record = {**agents_io.process_record(), "start": "1", "command": "old"}  # this pid, another start time
    (tmp_path / LOCK).write_text(json.dumps({**record, "pid": os.getppid()}))
    with exclusive(tmp_path):
        pass


def test_a_lock_being_written_is_not_taken_and_an_old_unreadable_one_is(tmp_path):
    """A lock created this moment by another command, its record not yet written, is waited for, not stolen."""
    import threading

    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (tmp_path / LOCK).write_text("")
        record = json.dumps({**agents_io.process_record(other.pid), "command": "aarb bench"})
        threading.Timer(0.5, lambda: (tmp_path / LOCK).write_text(record)).start()
        with pytest.raises(DirectoryInUse, match="is being written by 'aarb bench'"):
            with exclusive(tmp_path):
                pass
    finally:
        other.kill()
        other.wait()
    (tmp_path / LOCK).write_text("")
    os.utime(tmp_path / LOCK, (0, 0))  # unreadable and left long ago: stale
    with exclusive(tmp_path):
        pass


def test_a_lock_of_another_host_is_refused_while_its_heartbeat_beats_and_taken_over_once_silent(tmp_path):
    lock = tmp_path / LOCK
    lock.write_text(json.dumps({"host": socket.gethostname() + "-other", "pid": 1, "command": "x"}))
    with pytest.raises(DirectoryInUse, match=f"'x' \\(pid 1 on host {socket.gethostname()}-other"):
        with exclusive(tmp_path):
            pass
    silent = time.time() - agents_io.LOCK_STALE_S - 1  # its node was lost: no beat for LOCK_STALE_S
    os.utime(lock, (silent, silent))
    with exclusive(tmp_path, "mine"):
        assert json.loads(lock.read_text())["command"] == "mine"
    assert not lock.exists()


def test_the_owner_of_a_lock_refreshes_it_while_it_holds_it(tmp_path, monkeypatch):
    monkeypatch.setattr(agents_io, "LOCK_BEAT_S", 0.05)
    with exclusive(tmp_path):
        old = time.time() - 100
        os.utime(tmp_path / LOCK, (old, old))
        time.sleep(0.3)
        assert time.time() - (tmp_path / LOCK).stat().st_mtime < 1


def test_a_second_eval_into_a_directory_in_use_is_refused(tmp_path, capsys):
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        tmp_path.mkdir(exist_ok=True)
        (tmp_path / LOCK).write_text(json.dumps({**agents_io.process_record(other.pid), "command": "aarb bench"}))
        status, out = run_cli(capsys, *EVAL, "--policies", "passive", "--out-dir", str(tmp_path))
    finally:
        other.kill()
        other.wait()
    assert status == 2 and "is being written by 'aarb bench'" in out, out
    assert not (tmp_path / "cells").exists()


# --- checksums ------------------------------------------------------------------------------------------------

def test_a_sealed_file_truncated_or_edited_is_not_read(tmp_path):
    path = tmp_path / "x.pkl"
    write_sealed(path, b"0123456789")
    assert read_sealed(path) == b"0123456789"
    path.write_bytes(b"01234")
    assert read_sealed(path) is None
    path.write_bytes(b"0123456780")
    assert read_sealed(path) is None
    write_sealed(path, b"ok")
    (tmp_path / "x.pkl.sha256").unlink()
    assert read_sealed(path) is None


def test_a_checkpoint_that_differs_from_its_manifest_is_corrupt(tmp_path):
    save_checkpoint(FakeModel(512), tmp_path)
    checkpoint = read_checkpoint(tmp_path)
    checkpoint.model.write_bytes(b"model at 513")  # same size, edited
    with pytest.raises(CorruptCheckpoint, match="do not match their checksums"):
        read_checkpoint(tmp_path)
    save_checkpoint(FakeModel(1024), tmp_path)
    read_checkpoint(tmp_path).replay_buffer.write_bytes(b"buf")  # truncated
    with pytest.raises(CorruptCheckpoint, match="replay_buffer_1024"):
        read_checkpoint(tmp_path)


@pytest.mark.slow
def test_an_edited_cell_is_evaluated_again(tmp_path, capsys):
    out = tmp_path / "eval"
    assert run_cli(capsys, *EVAL, "--policies", "passive", "--out-dir", str(out))[0] == 0
    results = (out / "results.csv").read_bytes()
    cells = sorted((out / "cells").glob("*.pkl"))
    assert cells
    data = bytearray(cells[0].read_bytes())
    data[-20] ^= 1  # one bit of the numbers
    cells[0].write_bytes(bytes(data))
    assert run_cli(capsys, *EVAL, "--policies", "passive", "--out-dir", str(out))[0] == 0
    assert read_sealed(cells[0]) is not None  # written again
    assert (out / "results.csv").read_bytes() == results


# --- a full disk ----------------------------------------------------------------------------------------------

def no_space(after: int):
    """An os.fsync that fails with ENOSPC from its ``after``-th call on (a disk that fills up)."""
    calls = {"n": 0}
    real = os.fsync

    def fsync(fd):
        calls["n"] += 1
        if calls["n"] > after:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)
    return fsync


def test_a_full_disk_names_the_file_and_keeps_the_last_checkpoint(tmp_path, monkeypatch):
    first = save_checkpoint(FakeModel(512), tmp_path)
    monkeypatch.setattr(agents_io.os, "fsync", no_space(after=1))  # the model of the second one fits, no more
    with pytest.raises(OSError, match="No space left on device") as error:
        save_checkpoint(FakeModel(1024), tmp_path)
    assert error.value.filename.endswith("model_replay_buffer_1024_steps.pkl")
    monkeypatch.undo()
    assert read_checkpoint(tmp_path) == first  # the manifest still names the complete first one
    assert not [p for p in (tmp_path / "checkpoints").iterdir() if agents_io.TMP_MARK in p.name]


def test_a_full_disk_ends_the_command_with_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(agents_io.os, "fsync", no_space(after=0))
    status, out = run_cli(capsys, *EVAL, "--policies", "passive", "--out-dir", str(tmp_path / "e"))
    assert status == 2, out
    line = [x for x in out.splitlines() if "error:" in x]
    assert line and "No space left on device" in line[0] and str(tmp_path / "e") in line[0], out
    assert "Traceback" not in out


def _mount_tmpfs(path: Path, size: str) -> bool:
    path.mkdir()
    if shutil.which("mount") is None or os.geteuid() != 0:
        return False
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                          capture_output=True).returncode == 0


@pytest.mark.slow
def test_a_real_full_disk_keeps_every_earlier_result(tmp_path):
    """On a 4 MiB tmpfs: an evaluation, then the disk filled, then a second one with another policy in the same
    directory: one line naming the file it could not write, the first run's cells and results untouched; with space
    again, the same command finishes, reusing the first run's cells."""
    disk = tmp_path / "disk"
    if not _mount_tmpfs(disk, "4m"):
        pytest.skip("this machine does not let the tests mount a tmpfs (root and mount needed); the injected "
                    "ENOSPC tests above still run")
    try:
        out = disk / "eval"
        command = [sys.executable, "-m", "agents.cli", *EVAL, "--out-dir", str(out), "--policies"]
        first = subprocess.run([*command, "passive"], capture_output=True, text=True, cwd=REPO)
        assert first.returncode == 0, first.stderr[-2000:]
        before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
        with open(disk / "filler", "wb") as filler:  # fill the disk
            try:
                while True:
                    filler.write(b"\0" * 65536)
                    filler.flush()
            except OSError as error:
                assert error.errno == errno.ENOSPC
        second = subprocess.run([*command, "passive", "lqr"], capture_output=True, text=True, cwd=REPO)
        assert second.returncode == 2, second.stderr[-2000:]
        assert "Traceback" not in second.stderr and "No space left on device" in second.stderr
        assert str(out) in second.stderr
        assert all(p.read_bytes() == data for p, data in before.items())
        assert not [p for p in out.rglob(f"*{agents_io.TMP_MARK}*")] and not (out / LOCK).exists()
        (disk / "filler").unlink()
        third = subprocess.run([*command, "passive", "lqr"], capture_output=True, text=True, cwd=REPO)
        assert third.returncode == 0, third.stderr[-2000:]
        assert "lqr" in (out / "results.csv").read_text()
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)


@pytest.mark.slow
@pytest.mark.integration
def test_a_corrupt_checkpoint_is_never_resumed_from(tmp_path):
    """A checkpoint edited after it was written: `aarb train --resume` says so and trains again from step 0."""
    from faults import TINY_TRAIN, finish

    finish(["train", "ppo_bump", *TINY_TRAIN, "--set=total_timesteps=1024", f"--set=output_dir={tmp_path / 'runs'}"],
           tmp_path)
    run = next((tmp_path / "runs").glob("*/summary.json")).parent
    model = read_checkpoint(run).model
    model.write_bytes(model.read_bytes()[:-100])  # truncated
    text = finish(["train", "--resume", str(run)], tmp_path)
    assert "do not match their checksums" in text and "again from step 0" in text, text
    assert read_checkpoint(run).steps == 1024 and json.loads((run / "summary.json").read_text())["steps"] == 1024


@pytest.mark.slow
@pytest.mark.integration
def test_a_killed_command_leaves_no_worker_behind(tmp_path):
    """`aarb eval --workers 2` killed with SIGKILL while its pool runs: its workers end with it."""
    import signal
    import time

    command = [sys.executable, "-m", "agents.cli", *EVAL[:-2], "--workers", "2", "--scenarios", "bump", "bank",
               "--policies", "passive", "lqr", "--out-dir", str(tmp_path / "e")]
    process = subprocess.Popen(command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    children_file = Path(f"/proc/{process.pid}/task/{process.pid}/children")
    workers: list[int] = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None and len(workers) < 2:
        workers = [int(p) for p in children_file.read_text().split()] if children_file.exists() else []
        time.sleep(0.05)
    assert len(workers) >= 2, "the pool did not start"
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    deadline = time.monotonic() + 30  # a worker still starting up ends when it gets to die_with_parent
    while time.monotonic() < deadline and any(Path(f"/proc/{pid}").exists() for pid in workers):
        time.sleep(0.1)
    alive = [pid for pid in workers if Path(f"/proc/{pid}").exists()
             and Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"]
    assert not alive, f"workers {alive} outlived their killed parent"


def test_a_worker_whose_parent_died_while_it_started_ends_at_once():
    """The kernel sends the parent-death signal only for a death after prctl: a pool worker whose command was
    killed while it was still starting up (seen in CI under load) must notice that its parent is another now."""
    code = "import os; from agents.pool import die_with_parent; die_with_parent({}); print('alive')"
    gone = subprocess.run([sys.executable, "-c", code.format(os.getpid() + 10**6)], capture_output=True, text=True,
                          cwd=REPO)
    assert gone.returncode == 1 and gone.stdout == ""
    alive = subprocess.run([sys.executable, "-c", code.format(os.getpid())], capture_output=True, text=True, cwd=REPO)
    assert alive.returncode == 0 and alive.stdout == "alive\n", alive.stderr


def test_a_lock_of_a_killed_process_not_yet_reaped_is_stale(tmp_path):
    """A process killed with SIGKILL whose parent has not reaped it (a zombie: an init that never reaps, or a
    parent killed with it, as a lost Ray node's workers) answers kill(pid, 0): it must count as gone."""
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (tmp_path / LOCK).write_text(json.dumps({**agents_io.process_record(child.pid), "command": "training"}))
        child.kill()
        deadline = time.monotonic() + 10
        while Path(f"/proc/{child.pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
            assert time.monotonic() < deadline
            time.sleep(0.01)
        with exclusive(tmp_path, "mine"):
            assert json.loads((tmp_path / LOCK).read_text())["command"] == "mine"
    finally:
        child.wait()
