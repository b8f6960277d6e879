"""The clairvoyant optimum: it knows the whole episode's road, wind and manoeuvre in advance and applies
the finite-horizon LQ law that minimises the env's own cost (``aarb_env.optimal``). On the design and
full fidelities its cost is the floor for every policy on the same episode (while the torque limit does
not bind); every score is reported as a ratio to it. It reads the simulator's state (it is an oracle,
not a controller one could build). On the nonlinear fidelity it starts from the law of the full linear
twin and improves it by iterative LQR on the nonlinear plant itself (``aarb_env.optimal_nonlinear``):
a locally optimal, strong reference there, not a proven bound.
"""

from __future__ import annotations

import numpy as np

from aarb_env.optimal import EpisodeLQ, augmented_state
from aarb_env.optimal_nonlinear import EpisodeILQR, nonlinear_augmented_state
from aarb_env.simulator import Simulator
from baselines.base import Policy


class Clairvoyant(Policy):
    name = "clairvoyant"

    def __init__(self, env):
        super().__init__(env)
        self._plans: dict[int, tuple[object, object]] = {}
        self._laws: dict[object, object] = {}
        """Solved laws by vehicle and scenario: the seeds of a benchmark cell drive the same episode (only the sensor
        noise differs, which the oracle does not see), so they share one solution."""
        self._planner = None
        if self.config.fidelity == "nonlinear":
            self._planner = Simulator(self.params, fidelity="full", driver=self.fleet.driver,
                                      control_period_s=self.dt, substeps=self.fleet.substeps,
                                      num_cars=self.fleet.num_cars)

    def reset(self) -> None:
        self._plans.clear()
        self._laws.clear()

    def plan(self, car: int):
        """The solved law for the car's current episode (an ``EpisodeLQ``; an ``EpisodeILQR`` on the
        nonlinear fidelity), solved again when the episode changes."""
        scenario = self.fleet.scenarios[car]
        cached = self._plans.get(car)
        if cached is None or cached[0] is not scenario or self.fleet.sim.step_index[car] == 0 and cached[2]:
            key = (self.fleet.params, scenario)
            law = self._laws.get(key)
            if law is None:
                law = self._laws[key] = self._solve(car)
            self._plans[car] = (scenario, law, False)
        return self._plans[car][1]

    def _solve(self, car: int):
        if self._planner is None:
            return EpisodeLQ(self.fleet, car)
        self._planner.reset([self.fleet.scenarios[car]], cars=[car],
                            passive_yaw_rates=[self.fleet.sim.passive_yaw_rate(car)])
        return EpisodeILQR(self.fleet, car, EpisodeLQ(self.fleet, car, planner=self._planner), self._planner)

    def predicted_cost(self, car: int = 0) -> float:
        """The optimal raw cost of the car's episode from rest [the env's cost units]."""
        return self.plan(car).cost_from_rest

    def torque(self, physical):
        n = len(next(iter(physical.values())))
        if n != self.fleet.num_cars:
            raise ValueError(f"clairvoyant: got {n} observations for a fleet of {self.fleet.num_cars} cars")
        out = np.empty(n)
        state = augmented_state if self._planner is None else nonlinear_augmented_state
        for car in range(n):
            law = self.plan(car)
            self._plans[car] = self._plans[car][:2] + (True,)
            out[car] = law.torque(int(self.fleet.sim.step_index[car]), state(self.fleet, car))
        return out
