"""The normaliser of ``mixed``'s rewards: the passive car's cost of the same episode.

Dividing each episode's rewards by it makes episodes whose costs span six decades (a small bump, a
corner) weigh alike in training. The passive car is priced on the env's own cost model and episode ends;
on the nonlinear fidelity it runs on ``full``, its small-signal twin, 50 times faster.
"""

from __future__ import annotations

import numpy as np

from aarb_env.episode import termination
from aarb_env.episode.config import EnvConfig
from aarb_env.episode.episodes import simulator_for
from aarb_env.episode.rewards import CostModel
from aarb_env.physics.driver import Driver
from aarb_env.physics.fidelities import fidelity
from aarb_env.physics.scenarios import Scenario
from aarb_env.physics.vehicle import VehicleParams


def passive_costs(config: EnvConfig, nominal: VehicleParams, scenarios: list[Scenario],
                  vehicles: list[VehicleParams], drivers: list[Driver]) -> np.ndarray:
    """The passive car's (zero torque) cost of each episode with its vehicle and driver, an early end priced
    as the env of the ``nominal`` vehicle prices it."""
    sim = simulator_for(config, nominal, len(scenarios), fidelity(config.fidelity).linear_twin)
    sim.reset(scenarios, vehicles=vehicles, drivers=drivers)
    cost_model = CostModel(config.weights, sim.dt, nominal.actuator.max_roll_torque_nm, config.gamma)
    names = tuple(dict.fromkeys(("yaw_rate", "yaw_rate_ref") + termination.SIGNALS + cost_model.signals))
    col = {name: i for i, name in enumerate(names)}
    n = len(scenarios)
    total, alive, zero = np.zeros(n), np.ones(n, dtype=bool), np.zeros(n)
    while alive.any():
        sim.step(zero)
        y = sim.signals(names)
        derived = {"yaw_rate_error": y[:, col["yaw_rate"]] - y[:, col["yaw_rate_ref"]], "roll_torque_rate": zero}
        cost, _, diverged = cost_model.step_cost(
            lambda s, derived=derived, y=y: derived[s] if s in derived else y[:, col[s]], sim.diverged)
        ended = termination.terminated(y[:, col["roll"]], y[:, col["lateral_deviation"]], diverged)
        total += np.where(alive, cost - np.where(ended, cost_model.termination_penalty, 0.0), 0.0)
        alive &= ~(ended | (sim.time_up & ~ended))
    return np.maximum(total, 1e-9)
