"""The benchmark on a real two-node Ray cluster (.ci/tests starts a head and a second node and sets AARB_TEST_RAY):
with the second node killed in the middle of a training, its results equal the single-machine benchmark's row for
row. Without a cluster that test skips; the bad-input, status and pool tests need none."""

import json
import os
import signal
import time
from pathlib import Path

import pytest
from distributed import aarb, finish, output, ray_address, results_rows, write_benchmark

from agents import pool
from agents.scale_out import ray_cluster

pytest.importorskip("ray", reason="Ray is not installed (the optional extra: pip install -e '.[ray]')")
STEPS = 4096
"""Each training's budget: long enough to kill its node after its first checkpoint (every 512 steps)."""


@pytest.fixture(scope="module")
def benchmark(tmp_path_factory) -> Path:
    return write_benchmark(tmp_path_factory.mktemp("ray-bench"), steps=STEPS)


@pytest.fixture(scope="module")
def single(benchmark) -> Path:
    """The benchmark run on this machine alone (the reference the cluster's runs must equal)."""
    out = benchmark.parent / "single"
    finish(aarb("bench", str(benchmark), "--output-dir", str(out), cwd=benchmark.parent))
    [bench_dir] = out.glob("bench-*")
    return bench_dir


def _json_rows(bench_dir: Path) -> list[dict]:
    return [{k: v for k, v in row.items() if k != "wall_time_s"}
            for row in json.loads((bench_dir / "results.json").read_text())["rows"]]


def _processes() -> dict[int, tuple[int, str]]:
    """{pid: (parent pid, command line)} of this machine's processes."""
    found = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
                found[int(entry.name)] = (ppid, (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode())
            except (OSError, IndexError, ValueError):
                pass
    return found


def _second_node(processes) -> int:
    """The raylet of the cluster's node that is not its head (its workers are the raylet's children)."""
    [raylet] = [pid for pid, (_, cmd) in processes.items() if "raylet/raylet " in cmd and " --head" not in cmd]
    return raylet


def _under(pid: int, ancestor: int, processes) -> bool:
    while pid in processes and pid > 1:
        if pid == ancestor:
            return True
        pid = processes[pid][0]
    return False


@pytest.mark.slow
@pytest.mark.integration
def test_a_benchmark_on_two_nodes_losing_one_mid_training_gives_the_single_machine_results(benchmark, single,
                                                                                          tmp_path):
    address = ray_address()
    out = tmp_path / "cluster"
    driver = aarb("bench", str(benchmark), "--output-dir", str(out), "--ray", address, cwd=tmp_path)
    node = _second_node(_processes())
    victim, deadline = None, time.monotonic() + 240
    while victim is None and time.monotonic() < deadline and driver.poll() is None:
        time.sleep(0.2)
        processes = _processes()
        for run in out.glob("bench-*/train/*"):
            try:
                owner = json.loads((run / ".aarb.lock").read_text())["pid"]
            except (OSError, ValueError, KeyError):
                continue
            if (run / "checkpoints" / "latest.json").is_file() and _under(owner, node, processes):
                victim = run  # a training on the second node, past its first checkpoint
    if victim is None:
        pytest.fail("no training ran on the second node: " + output(driver)[-2000:])
    processes = _processes()
    for pid in [p for p in processes if _under(p, node, processes)]:  # the node's raylet and all its workers
        os.kill(pid, signal.SIGKILL)
    text = finish(driver)
    [bench_dir] = out.glob("bench-*")
    assert "on a Ray cluster of 2 nodes, 2 CPUs" in text  # both nodes at the start; the second took a training
    assert sum(line.startswith("trained ppo_") for line in text.splitlines()) == 2  # one line per finished unit
    assert "was lost: training again from step 0" in (victim / "train.log").read_text(), text[-2000:]
    expected = results_rows(single)  # the single-machine report, row for row
    assert len(expected) > 0 and results_rows(bench_dir) == expected
    assert _json_rows(bench_dir) == _json_rows(single)
    assert sorted(p.name for p in (bench_dir / "figures").iterdir()) == sorted(
        p.name for p in (single / "figures").iterdir())
    assert "a Ray cluster of 2 nodes" in (bench_dir / "report.md").read_text()


def test_an_unreachable_cluster_is_named_before_anything_is_written(benchmark, tmp_path):
    import socket

    with socket.socket() as free:
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    out = tmp_path / "runs"
    driver = aarb("bench", str(benchmark), "--output-dir", str(out), "--ray", f"127.0.0.1:{port}", cwd=tmp_path)
    text = output(driver, timeout=120)
    assert driver.returncode == 2, text
    assert f"--ray 127.0.0.1:{port}: no Ray cluster there (Connection refused)" in text and "Traceback" not in text
    assert not out.exists()


def test_a_cluster_address_that_is_no_address_is_refused():
    with pytest.raises(ray_cluster.ClusterError, match="'head': not a cluster address; allowed: auto or HOST:PORT"):
        ray_cluster.check_reachable("head")


def _probe(tmp_path: Path, token: str = "t") -> str | None:
    from importlib.metadata import version

    return ray_cluster.node_probe()(str(tmp_path), ray_cluster.PROBE, token, version("aarb-gym"))


def test_a_node_that_sees_and_writes_the_shared_directory_passes_its_probe(tmp_path):
    (tmp_path / ray_cluster.PROBE).write_text("t")
    assert _probe(tmp_path) is None


def test_a_node_that_does_not_see_the_driver_s_directory_is_named(tmp_path):
    assert "does not see the benchmark directory" in _probe(tmp_path)  # no probe file: another file system
    (tmp_path / ray_cluster.PROBE).write_text("another driver's")
    assert "on a file system every node shares" in _probe(tmp_path)


def test_a_node_that_cannot_write_the_directory_is_named(tmp_path):
    (tmp_path / ray_cluster.PROBE).write_text("t")
    (tmp_path / f"{ray_cluster.PROBE}-{os.getpid()}").mkdir()  # where the probe writes: not a file it can open
    assert "cannot write the benchmark directory" in _probe(tmp_path)


def test_a_node_without_the_package_or_with_another_version_is_named(tmp_path, monkeypatch):
    import importlib.metadata

    (tmp_path / ray_cluster.PROBE).write_text("t")
    probe = ray_cluster.node_probe()
    assert "it has aarb-gym" in probe(str(tmp_path), ray_cluster.PROBE, "t", "0.0.1")

    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", missing)  # what the probe asks on the node
    assert "aarb-gym is not installed there" in probe(str(tmp_path), ray_cluster.PROBE, "t", "0.5")


class _Cluster:
    """A cluster that runs the tasks here, recording them."""

    def __init__(self):
        self.calls = []

    def map(self, fn, tasks, on_done=None):
        self.calls.append((fn.__name__, len(tasks)))
        results = [fn(t) for t in tasks]
        for i, r in enumerate(results):
            if on_done is not None:
                on_done(i, r)
        return results


def _square(x):
    return x * x


def test_inside_running_on_every_spawn_map_goes_to_the_cluster_with_its_results_in_order():
    cluster, seen = _Cluster(), []
    with pool.running_on(cluster):
        assert pool.on_cluster()
        assert pool.spawn_map(_square, [1, 2, 3], workers=1, on_done=lambda i, r: seen.append(i)) == [1, 4, 9]
    assert not pool.on_cluster() and cluster.calls == [("_square", 3)] and seen == [0, 1, 2]
    assert pool.spawn_map(_square, [4]) == [16]  # outside: this machine again


@pytest.mark.slow
@pytest.mark.integration
def test_status_reads_a_benchmark_s_progress_from_its_directory(single, tmp_path, capsys):
    import shutil

    from agents.cli import main

    assert main(["bench", "--status", str(single)]) == 0
    text = capsys.readouterr().out
    assert "not running" in text and "trainings: 2 of 2 done" in text and "cells: 2 of 2 evaluated" in text
    assert f"report: {single / 'report.md'}" in text
    partial = tmp_path / single.name
    shutil.copytree(single, partial)
    (partial / "train" / "ppo_hands_off_setup1_s1" / "summary.json").unlink()  # stopped after a checkpoint
    (partial / "report.md").unlink()
    next((partial / "cells").glob("bump_*.pkl")).unlink()
    assert main(["bench", "--status", str(partial)]) == 0
    text = capsys.readouterr().out
    assert "trainings: 1 of 2 done" in text and "cells: 1 of 2 evaluated" in text and "not written yet" in text
    assert f"ppo_hands_off_setup1_s1: under way (checkpoint at {STEPS:,} of {STEPS:,} steps)" in text

    # a second benchmark into a directory another is writing: refused before any work, naming the first
    import subprocess
    import sys

    from agents import io as agents_io

    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (partial / agents_io.LOCK).write_text(json.dumps({**agents_io.process_record(other.pid), "since": "10:00",
                                                          "command": "aarb bench tiny_bench.yaml"}))
        assert main(["bench", "--status", str(partial)]) == 0
        assert "running: 'aarb bench tiny_bench.yaml'" in capsys.readouterr().out
        assert main(["bench", "--resume", str(partial)]) == 2
        error = capsys.readouterr().err
        assert f"is being written by 'aarb bench tiny_bench.yaml' (pid {other.pid}" in error, error
        assert (partial / "train" / "ppo_hands_off_setup1_s1" / "summary.json").exists() is False
    finally:
        other.kill()
        other.wait()
