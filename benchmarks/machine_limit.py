"""The machine's limit for an env step, measured in the same run: single-core peak of fused multiply-adds, memory
bandwidth and the cost of a transcendental call, and the work a car-step needs per fidelity (counted from the
compiled kernels' loops, ``aarb_env.kernel``); their ratio is the fastest a car-step could be on one core.

    python benchmarks/machine_limit.py        (prints the limits; env_speed.py imports it)

The counts are of the arithmetic the loops do, not of an ideal algorithm: a floating-point operation (flop) is an
add or a multiply (an FMA is two), a transcendental call (sin, atan, tan, exp, expm1, sqrt) is counted apart and
priced at its measured time, and the bytes are those of each car's own rows (state, forcing or road inputs,
observation and outputs, read and written once per step); matrices shared by the fleet are taken as cached.
The limit of a car-step: max(flops / peak + calls x call time, bytes / bandwidth).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import bench_common  # noqa: F401  (first: one thread for every pool, before numpy loads)

# isort: split
import numpy as np
from numba import njit

LANES = 64
"""Independent accumulators of the FMA loop: enough to fill the FMA units' pipelines with SIMD registers."""


@njit(fastmath=True, cache=False)
def _fma_loop(x, a, b, rounds):
    for _ in range(rounds):
        for j in range(x.shape[0]):
            x[j] = x[j] * a + b
    return x


@njit(fastmath=False, cache=False)
def _transcendental_loop(x, rounds):
    total = 0.0
    for r in range(rounds):
        for j in range(x.shape[0]):
            v = x[j] + r * 1e-9
            total += math.sin(v) + math.atan(v) + math.tan(v) + math.exp(-v) + math.sqrt(v)
    return total


@njit(fastmath=True, cache=False)
def _triad(a, b, c, s):
    for i in range(a.shape[0]):
        a[i] = b[i] + s * c[i]


def _best(function, repeats: int = 5) -> float:
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


@dataclass(frozen=True)
class Limits:
    peak_gflops: float
    """Single-core FMA throughput [1e9 flop/s], an FMA counted as two flops."""
    call_ns: float
    """Time of one transcendental call, the mean of sin, atan, tan, exp and sqrt [ns]."""
    bandwidth_gb_s: float
    """Streaming bandwidth of a triad over arrays larger than the caches [1e9 byte/s]."""

    def text(self) -> str:
        return (f"machine limit (one core, measured now): FMA peak {self.peak_gflops:.1f} Gflop/s, a transcendental "
                f"call {self.call_ns:.1f} ns, memory bandwidth {self.bandwidth_gb_s:.1f} GB/s")


def measure() -> Limits:
    """The three limits, best of five (a shared machine only ever slows a loop down)."""
    x = np.ones(LANES)
    rounds = 200_000
    _fma_loop(x, 0.999999, 1e-7, 10)
    fma_s = _best(lambda: _fma_loop(x, 0.999999, 1e-7, rounds))
    y = np.linspace(0.1, 1.0, 256)
    calls_rounds = 400
    _transcendental_loop(y, 2)
    call_s = _best(lambda: _transcendental_loop(y, calls_rounds))
    size = 8_000_000  # 3 arrays of 64 MB: past every cache
    a, b, c = np.zeros(size), np.ones(size), np.ones(size)
    _triad(a, b, c, 0.5)
    triad_s = _best(lambda: _triad(a, b, c, 0.5), repeats=3)
    return Limits(peak_gflops=2 * LANES * rounds / fma_s / 1e9, call_ns=call_s / (5 * 256 * calls_rounds) * 1e9,
                  bandwidth_gb_s=3 * 8 * size / triad_s / 1e9)


@dataclass(frozen=True)
class Work:
    flops: float
    calls: float
    bytes: float

    def limit_ns(self, limits: Limits) -> float:
        """The fastest this work could run on one core [ns]."""
        compute = self.flops / limits.peak_gflops + self.calls * limits.call_ns
        return max(compute, self.bytes / limits.bandwidth_gb_s)


WHEEL_FLOPS = 40
"""Adds and multiplies of one wheel's magic formula with its load law, camber thrust and brush trail (divisions
counted as one each), ``kernel.nonlinear._wheel_force``."""
WHEEL_CALLS = 5
"""Its transcendental calls: two atan, sin, tan and sqrt."""


def work_per_car_step(fidelity: str, integrator: str = "exponential", env_id: str = "AARB/Bump-v2") -> Work:
    """The work of one car's control period in the compiled step, from the env's dimensions (``Fleet``)."""
    import gymnasium as gym

    import aarb_env  # noqa: F401  (registers the env IDs)
    from aarb_env.kernel.nonlinear import SLIP_ITERATIONS  # here: a baseline checkout's env_speed run lacks it

    env = gym.make(env_id, fidelity=fidelity, info_signals=False,
                   **({"integrator": integrator} if fidelity == "nonlinear" else {}))
    env.reset(seed=0)
    fleet = env.unwrapped.fleet
    sim = fleet.sim
    n, n_exo = len(sim.state_names), len(sim.exo_names)
    counts = sim.readout_map(fleet.signals_read)[2]  # each signal's nonzero entries
    observations, terms = len(fleet.observation_names), len(fleet.cost.names)
    env.close()
    logic = 2 * int(np.sum(counts)) + 5 * terms + 4 * observations + 4 * n + 20  # readout, cost, observation
    per_car = 8 * (2 * n + observations + terms + 12)  # state read and written, outputs, fleet's rows
    if fidelity != "nonlinear":
        flops = 2 * n * n + 6 * n + 2 * n + logic  # Phi z, Gamma u + forcing, the driver's target
        return Work(flops, 0.0, per_car + 8 * (n + n_exo))
    substeps = sim.substeps
    tyres = 2 * 12 * n + 24 + 4 * WHEEL_FLOPS + 2 * 8 * n  # tyre inputs, the four wheels, their forces' rates
    if integrator == "rk4":
        stage = tyres + 2 * n * n + 6 * n  # + A z, the torque's and held inputs' rates
        flops = substeps * (4 * stage + 2 * n_exo * n + 2 * 12 * n_exo + 8 * n)
        calls = substeps * 4 * 4 * WHEEL_CALLS
    else:
        residual = tyres + 2 * 96 + 2 * n  # + the linearised tyres taken off, the torque's part
        flops = substeps * (2 * 12 * n_exo + 2 * residual + 6 * n * n + 2 * n_exo * n + 4 * n + 150)
        calls = substeps * (2 * 4 * WHEEL_CALLS + 1 + 2 * (SLIP_ITERATIONS + 1))
    flops += tyres + logic + 2 * n  # the tyre forces the readout needs, the episode logic, the driver
    calls += 4 * WHEEL_CALLS
    return Work(flops, calls, per_car + 8 * substeps * n_exo)


if __name__ == "__main__":
    limits = measure()
    print(limits.text())
    for fidelity, integrator in (("design", "exponential"), ("full", "exponential"), ("nonlinear", "exponential"),
                                 ("nonlinear", "rk4")):
        work = work_per_car_step(fidelity, integrator)
        label = fidelity + (f" ({integrator})" if fidelity == "nonlinear" else "")
        print(f"{label:24} {work.flops:9.0f} flop {work.calls:6.0f} calls {work.bytes:7.0f} bytes per car-step: "
              f"limit {work.limit_ns(limits):8.1f} ns")
