"""The clairvoyant optimum: it knows the whole episode's road, wind and manoeuvre in advance and applies
the finite-horizon LQ law that minimises the env's own cost (``aarb_env.optimal.lq``). On the design and
full fidelities its cost is the floor for every policy on the same episode (while the torque limit does
not bind); every score is reported as a ratio to it. It reads the episode and the exact state through the env's
oracle hook (``aarb_env.optimal.oracle``: it is an oracle, not a controller one could build). \
On the nonlinear fidelity it starts from the law of the full linear
twin and improves it by iterative LQR on the nonlinear plant itself (``aarb_env.optimal.ilqr``):
a locally optimal, strong reference there, not a proven bound.
"""

from __future__ import annotations

import numpy as np

from baselines.base import Policy


class Clairvoyant(Policy):
    name = "clairvoyant"

    def __init__(self, env):
        super().__init__(env)
        self.oracle = getattr(getattr(env, "unwrapped", env), "oracle", None)
        if self.oracle is None:
            raise TypeError(f"clairvoyant: needs an AARB env (its oracle hook), got {type(env).__name__}")
        self._plans: dict[int, tuple[object, object, bool]] = {}
        self._laws: dict[object, object] = {}
        """Solved laws by vehicle and scenario: the seeds of a benchmark cell drive the same episode (only the sensor
        noise differs, which the oracle does not see), so they share one solution."""

    def reset(self) -> None:
        self._plans.clear()
        self._laws.clear()

    def plan(self, car: int):
        """The solved law for the car's current episode (an ``EpisodeLQ``; an ``EpisodeILQR`` on the
        nonlinear fidelity), solved again when the episode changes."""
        scenario = self.oracle.scenario(car)
        cached = self._plans.get(car)
        if cached is None or cached[0] is not scenario or self.oracle.step_index(car) == 0 and cached[2]:
            key = self.oracle.episode_key(car)
            law = self._laws.get(key)
            if law is None:
                law = self._laws[key] = self.oracle.solve(car)
            self._plans[car] = (scenario, law, False)
        return self._plans[car][1]

    def predicted_cost(self, car: int = 0) -> float:
        """The optimal raw cost of the car's episode from rest [the env's cost units]."""
        return self.plan(car).cost_from_rest

    def torque(self, physical):
        n = len(next(iter(physical.values())))
        if n != self.oracle.num_cars:
            raise ValueError(f"clairvoyant: got {n} observations for a fleet of {self.oracle.num_cars} cars")
        out = np.empty(n)
        for car in range(n):
            law = self.plan(car)
            self._plans[car] = self._plans[car][:2] + (True,)
            out[car] = law.torque(self.oracle.step_index(car), self.oracle.state(car))
        return out
