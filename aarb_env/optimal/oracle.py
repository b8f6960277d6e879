"""The oracle hook: what the clairvoyant optimum may know of a fleet's episodes, and no real controller can.

For each car: its loaded episode (the road, wind, lane and reference of the whole episode, as the linear
system they drive: ``Simulator.episode``), its exact state, and the optimal law of the episode solved on
them (``aarb_env.optimal.lq``; on the nonlinear fidelity by iterative LQR from the law of its linear twin,
``aarb_env.optimal.ilqr``). ``AARBEnv.oracle`` and ``AARBVectorEnv.oracle`` give it.
"""

from __future__ import annotations

import numpy as np

from aarb_env.episode.episodes import simulator_for
from aarb_env.optimal.ilqr import EpisodeILQR, nonlinear_augmented_state
from aarb_env.optimal.lq import EpisodeLQ, augmented_state
from aarb_env.physics.fidelities import fidelity


class Oracle:
    """The clairvoyant's view of a fleet (read-only: it never steps the cars)."""

    def __init__(self, fleet):
        self._fleet = fleet
        self._twin = None

    @property
    def num_cars(self) -> int:
        return self._fleet.num_cars

    def scenario(self, car: int):
        """The car's current scenario."""
        return self._fleet.scenarios[car]

    def episode_key(self, car: int) -> tuple:
        """What identifies the car's episode for the oracle: (vehicle, driver, scenario)."""
        return self._fleet.vehicle(car), self._fleet.sim.model(car).driver, self._fleet.scenarios[car]

    def step_index(self, car: int) -> int:
        """Control steps driven in the car's episode."""
        return int(self._fleet.sim.step_index[car])

    @property
    def nonlinear(self) -> bool:
        return not self._fleet.sim.stepper.linear

    def solve(self, car: int, constrained: bool = True):
        """The optimal law of the car's current episode: ``torque(k, state)`` [N m] with ``state(car)``.
        ``constrained=False``: on the linear fidelities the feedback law, unconstrained by the torque limit (the
        nonlinear fidelity's iLQR has no such variant and ignores it)."""
        fleet = self._fleet
        if not self.nonlinear:
            return EpisodeLQ(fleet, car, constrained=constrained)
        twin = self._twin_simulator()
        twin.reset([fleet.scenarios[car]], cars=[car], passive_yaw_rates=[fleet.sim.passive_yaw_rate(car)],
                   vehicles=[fleet.vehicle(car)], drivers=[fleet.sim.model(car).driver])
        return EpisodeILQR(fleet, car, EpisodeLQ(fleet, car, planner=twin), twin)

    def state(self, car: int) -> np.ndarray:
        """The car's exact augmented state, as its law (``solve``) reads it."""
        if self.nonlinear:
            return nonlinear_augmented_state(self._fleet, car)
        return augmented_state(self._fleet, car)

    def _twin_simulator(self):
        """The nonlinear fleet's linear twin (``Fidelity.linear_twin``), on which the episode is first solved (each
        car with its own vehicle)."""
        fleet = self._fleet
        if self._twin is None:
            twin = fidelity(fleet.config.fidelity).linear_twin
            self._twin = simulator_for(fleet.config, fleet.params, fleet.num_cars, fidelity=twin)
        return self._twin
