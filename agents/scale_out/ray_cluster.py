"""``aarb bench --ray [ADDRESS]``: the benchmark's tasks on a Ray cluster (https://docs.ray.io).

``RayCluster(address)`` connects to a running cluster (``ray start`` on each machine) as its driver. Inside
``agents.pool.running_on(cluster)`` every task of the benchmark - each validation reference, training, tuning grid
point and evaluation cell - is a Ray task that asks for ``TASK_CPUS`` CPU and is retried ``MAX_RETRIES`` times when
its worker or its node is lost (Ray's ``max_retries``; an exception the task raises is not retried: the tasks are
deterministic). Results are files in the benchmark's directory, which every node must see at the same path (a
shared file system); ``check_nodes`` proves that before any work starts, with the package installed on each node.
"""

from __future__ import annotations

import logging
import socket
import uuid
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from agents.errors import ConfigError
from agents.io import DirectoryInUse

TASK_CPUS = 1
"""CPUs each task asks for: a training runs one torch thread, a cell one BLAS thread."""
MAX_RETRIES = 3
"""How often a task lost with its worker or node is run again (on any node) before the benchmark fails."""
CONNECT_TIMEOUT_S = 5.0
"""How long the driver waits for the cluster's address to answer before calling it unreachable, s."""
PROBE = ".aarb-ray-probe"
"""The file the driver writes in the benchmark directory and every node must read there (``check_nodes``)."""
DISTRIBUTION = "aarb-gym"


class ClusterError(ConfigError):
    """The cluster cannot run the benchmark: unreachable, a node that cannot, or a task lost beyond its retries."""


def _ray():
    try:
        import ray
    except ImportError:
        raise ClusterError("--ray needs Ray on this machine and every node: pip install 'aarb-gym[ray]'") from None
    return ray


def check_reachable(address: str) -> None:
    """ClusterError naming ``address`` (``HOST:PORT``) when nothing answers there within ``CONNECT_TIMEOUT_S``
    (Ray's own client waits minutes). ``auto`` (the cluster this machine runs) is left to Ray."""
    if address == "auto":
        return
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise ClusterError(f"--ray {address!r}: not a cluster address; allowed: auto or HOST:PORT (the head's "
                           "`ray start --head --port PORT`)")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as error:
        reason = "no answer" if isinstance(error, TimeoutError) else (error.strerror or str(error))
        raise ClusterError(f"--ray {address}: no Ray cluster there ({reason}); start its head with `ray start "
                           f"--head --port {port}`, or check the address") from None


def node_probe():
    """The function each node runs to check itself (``check_nodes``); defined inside this one so that Ray sends
    it by value: it runs, and reports, on a node where this package is not installed."""

    def probe(folder: str, probe_name: str, token: str, expected_version: str) -> str | None:
        import os
        from importlib.metadata import PackageNotFoundError, version

        try:
            installed = version("aarb-gym")
            import aarb_env  # noqa: F401  (the packages the tasks import)
            import agents  # noqa: F401
        except (PackageNotFoundError, ImportError) as error:
            return f"aarb-gym is not installed there ({error}); install aarb-gym[ray] {expected_version} on it"
        if installed != expected_version:
            return f"it has aarb-gym {installed}, the driver {expected_version}: install the same version on every node"
        try:
            with open(os.path.join(folder, probe_name)) as handle:
                seen = handle.read()
        except OSError:
            seen = None
        if seen != token:
            return (f"it does not see the benchmark directory {folder} (its {probe_name} is missing or another's): "
                    "the results path must be on a file system every node shares, at the same path")
        mine = os.path.join(folder, f"{probe_name}-{os.getpid()}")
        try:
            with open(mine, "w") as handle:
                handle.write(token)
            os.remove(mine)
        except OSError as error:
            return f"it cannot write the benchmark directory {folder}: {error.strerror or error}"
        return None

    return probe


class RayCluster:
    """A running Ray cluster this process drives; ``map`` is ``agents.pool.spawn_map`` on it."""

    def __init__(self, address: str = "auto"):
        ray = _ray()
        check_reachable(address)
        try:
            ray.init(address=address, logging_level=logging.ERROR, log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as error:
            raise ClusterError(f"--ray {address}: {error}") from None
        self.ray = ray

    def nodes(self) -> list[dict]:
        """The cluster's live nodes (Ray's ``ray.nodes()`` records)."""
        return [n for n in self.ray.nodes() if n.get("Alive")]

    def describe(self) -> str:
        """'2 nodes, 2 CPUs' of the live nodes."""
        nodes = self.nodes()
        cpus = sum(n.get("Resources", {}).get("CPU", 0) for n in nodes)
        return f"{len(nodes)} node{'s' * (len(nodes) != 1)}, {cpus:g} CPU{'s' * (cpus != 1)}"

    def check_nodes(self, folder: str | Path) -> None:
        """ClusterError naming each live node that lacks the package (or has another version of it), does not see
        ``folder`` where the driver wrote it, or cannot write there; before any work starts."""
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        folder = Path(folder).resolve()
        try:
            expected = version(DISTRIBUTION)
        except PackageNotFoundError:
            raise ClusterError(f"{DISTRIBUTION} is not installed on the driver (pip install -e .)") from None
        token = uuid.uuid4().hex
        (folder / PROBE).write_text(token)
        try:
            probe = self.ray.remote(num_cpus=0, max_retries=0)(node_probe())
            nodes = self.nodes()
            refs = [probe.options(scheduling_strategy=NodeAffinitySchedulingStrategy(n["NodeID"], soft=False))
                    .remote(str(folder), PROBE, token, expected) for n in nodes]
            answers = self.ray.get(refs)
        finally:
            (folder / PROBE).unlink(missing_ok=True)
        bad = [f"node {n['NodeManagerAddress']} ({n['NodeID'][:12]}): {answer}"
               for n, answer in zip(nodes, answers) if answer is not None]
        if bad:
            raise ClusterError("the cluster cannot run this benchmark:\n  " + "\n  ".join(bad))

    def map(self, fn, tasks: list, on_done=None) -> list:
        """``[fn(task) for task in tasks]`` as Ray tasks (``TASK_CPUS`` each, ``MAX_RETRIES``), results in task
        order; ``on_done(i, result)`` here as each finishes."""
        ray = self.ray
        remote = ray.remote(num_cpus=TASK_CPUS, max_retries=MAX_RETRIES, retry_exceptions=False)(fn)
        index = {remote.remote(task): i for i, task in enumerate(tasks)}
        results: list = [None] * len(tasks)
        pending = list(index)
        while pending:
            [ready], pending = ray.wait(pending, num_returns=1)
            i = index[ready]
            try:
                results[i] = ray.get(ready)
            except ray.exceptions.RayTaskError as error:  # the task raised: a bad input or a file's error as on
                if isinstance(error.cause, (ConfigError, DirectoryInUse, OSError)):  # one machine; a bug with its
                    raise error.cause from None                                      # remote traceback
                raise
            except ray.exceptions.RayError as error:  # lost beyond its retries, or the cluster went away
                raise ClusterError(f"a task of {fn.__name__} was lost {MAX_RETRIES + 1} times: {error}") from None
            if on_done is not None:
                on_done(i, results[i])
        return results

    def close(self) -> None:
        """Disconnect this driver (the cluster goes on)."""
        self.ray.shutdown()


__all__ = ["RayCluster", "ClusterError", "check_reachable", "node_probe", "TASK_CPUS", "MAX_RETRIES"]
