"""The clairvoyant optimum: it knows the whole episode's road, wind and manoeuvre in advance and applies
the finite-horizon LQ law that minimises the env's own cost (``aarb_env.optimal``). On the design and
full fidelities its cost is the floor for every policy on the same episode (while the torque limit does
not bind); every score is reported as a ratio to it. It reads the simulator's state (it is an oracle,
not a controller one could build); on the nonlinear fidelity it plans on the full linear twin, and is
then a strong reference, not a bound.
"""

from __future__ import annotations

import numpy as np

from aarb_env.optimal import EpisodeLQ, augmented_state
from aarb_env.simulator import Simulator
from baselines.base import Policy


class Clairvoyant(Policy):
    name = "clairvoyant"

    def __init__(self, env):
        super().__init__(env)
        self._plans: dict[int, tuple[object, EpisodeLQ]] = {}
        self._planner = None
        if self.config.fidelity == "nonlinear":
            self._planner = Simulator(self.params, fidelity="full", driver=self.fleet.driver,
                                      control_period_s=self.dt, substeps=self.fleet.substeps,
                                      num_cars=self.fleet.num_cars)

    def reset(self) -> None:
        self._plans.clear()

    def plan(self, car: int) -> EpisodeLQ:
        """The solved law for the car's current episode (solved again when the episode changes)."""
        scenario = self.fleet.scenarios[car]
        cached = self._plans.get(car)
        if cached is None or cached[0] is not scenario or self.fleet.sim.step_index[car] == 0 and cached[1].used:
            if self._planner is not None:
                self._planner.reset([scenario], cars=[car])
            law = EpisodeLQ(self.fleet, car, planner=self._planner)
            law.used = False
            self._plans[car] = (scenario, law)
        return self._plans[car][1]

    def predicted_cost(self, car: int = 0) -> float:
        """The optimal raw cost of the car's episode from rest [the env's cost units]."""
        return self.plan(car).cost_from_rest

    def torque(self, physical):
        n = len(next(iter(physical.values())))
        if n != self.fleet.num_cars:
            raise ValueError(f"clairvoyant: got {n} observations for a fleet of {self.fleet.num_cars} cars")
        out = np.empty(n)
        for car in range(n):
            law = self.plan(car)
            law.used = True
            out[car] = law.torque(int(self.fleet.sim.step_index[car]), augmented_state(self.fleet, car))
        return out
