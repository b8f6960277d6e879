"""Where each car's episodes come from: the vehicle (randomised if asked), the scenario drawn from the
car's own generator, and the episode's normaliser (the passive car's cost, for ``mixed``)."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from aarb_env.episode import randomization
from aarb_env.episode.config import EnvConfig
from aarb_env.physics.driver import Driver
from aarb_env.physics.scenarios import SCENARIOS, Scenario, make_scenario
from aarb_env.physics.simulator import Simulator
from aarb_env.physics.units import KMH
from aarb_env.physics.vehicle import VehicleParams
from aarb_env.physics.vehicle_spec import resolve_vehicle

REFERENCE_BLOCK = 8
"""Episodes drawn ahead per car when rewards are normalised by the passive car's cost (fewer for
large fleets: about a thousand episodes are priced per batch)."""


def vehicle_for(config: EnvConfig) -> VehicleParams:
    """The configured vehicle (a preset, file or mapping: ``aarb_env.physics.vehicle_spec``) with the configured
    kinematic setup, at the configured speed and torque limit (the nominal one of a randomised config)."""
    params = resolve_vehicle(config.vehicle, config.setup)
    max_torque = config.max_roll_torque or params.actuator.max_roll_torque_nm
    return params.with_changes(speed_mps=config.speed_kmh * KMH,
                               actuator=replace(params.actuator, max_roll_torque_nm=max_torque))


def driver_for(config: EnvConfig) -> Driver:
    """The configured driver."""
    return Driver(config.driver, reaction_delay_s=config.driver_delay_s)


def simulator_for(config: EnvConfig, params: VehicleParams, num_cars: int, fidelity: str | None = None) -> Simulator:
    """The simulator of the configured driver, timing (physics substeps of about ``config.physics_step_s``) and
    integrator."""
    dt = 1.0 / config.control_hz
    return Simulator(params, fidelity=fidelity or config.fidelity, driver=driver_for(config), control_period_s=dt,
                     substeps=max(1, int(round(dt / config.physics_step_s))), num_cars=num_cars,
                     integrator=config.integrator)


@dataclass(frozen=True)
class EpisodeDraw:
    """One episode of a car: its vehicle and driver, scenario and normaliser (1 where rewards are not
    normalised)."""

    params: VehicleParams
    driver: Driver
    scenario: Scenario
    reference_cost: float
    generator: np.random.Generator
    """The episode's own generator (what it was drawn from): a scenario chosen at reset is drawn from it."""


class EpisodeSource:
    """Episodes per car. Episode j of a car is drawn from the j-th generator spawned from its generator:
    the scenario from that generator, a randomised vehicle from the first generator spawned from it (so
    that the scenarios do not depend on the randomisation), so draws ahead of time change nothing;
    ``price(scenarios, vehicles, drivers)`` gives the normalisers (the passive car's cost) of episodes
    drawn ahead in blocks."""

    def __init__(self, config: EnvConfig, num_cars: int, params: VehicleParams,
                 price: Callable[[list, list, list], np.ndarray]):
        self.config, self.num_cars, self.params, self._price = config, num_cars, params, price
        self.driver = driver_for(config)
        self.distributions = randomization.parse(config.randomize)
        self.randomized = bool(self.distributions)
        self._rngs: list[np.random.Generator | None] = [None] * num_cars
        self._queues = [deque() for _ in range(num_cars)]

    def next(self, cars: list[int], rngs: list[np.random.Generator], scenario=None) -> list[EpisodeDraw]:
        """The next episode of each car (a new generator restarts its sequence). ``scenario`` (a name of
        ``SCENARIOS`` or a ``Scenario``, or a list of them, one per car) replaces the drawn scenario of these
        episodes; the vehicle and the later episodes stay as they were."""
        for car, rng in zip(cars, rngs):
            if self._rngs[car] is not rng:
                self._rngs[car] = rng
                self._queues[car].clear()
        draws = [self._next(car) for car in cars]
        if scenario is not None:
            chosen = scenario if isinstance(scenario, (list, tuple)) else [scenario] * len(draws)
            draws = [self._with_scenario(draw, s) for draw, s in zip(draws, chosen)]
        return draws

    def _draw(self, car: int) -> EpisodeDraw:
        child = self._rngs[car].spawn(1)[0]
        params, driver = self.params, self.driver
        if self.randomized:
            params, driver = randomization.draw_car(params, driver, self.distributions, child.spawn(1)[0])
        return EpisodeDraw(params, driver, make_scenario(self.config.scenario, child), 1.0, child)

    def _next(self, car: int) -> EpisodeDraw:
        if not self.config.normalized:
            return self._draw(car)
        if not self._queues[car]:
            self._refill()
        return self._queues[car].popleft()

    def _with_scenario(self, draw: EpisodeDraw, scenario) -> EpisodeDraw:
        if not isinstance(scenario, Scenario):
            scenario = make_scenario(scenario, draw.generator.spawn(1)[0])
        cost = self._normaliser([replace(draw, scenario=scenario)])[0] if self.config.normalized else 1.0
        return replace(draw, scenario=scenario, reference_cost=float(cost))

    def _normaliser(self, draws: list[EpisodeDraw]) -> np.ndarray:
        """The passive cost plus ``normalize_floor`` times the duration (see ``_refill``)."""
        scenarios = [d.scenario for d in draws]
        return (self._price(scenarios, [d.params for d in draws], [d.driver for d in draws])
                + self.config.normalize_floor * np.array([s.duration_s for s in scenarios]))

    def _refill(self) -> None:
        """Draw the next episodes of every car ahead (REFERENCE_BLOCK each) and price them all with one
        batched passive run: the normaliser costs a fraction of a step per episode, not an episode.

        The normaliser of an episode is its passive cost plus ``normalize_floor`` times its duration.
        Why the floor: the passive cost spans six decades over ``mixed`` (in the loop: ~3e-4 for a small
        bump, ~10 for a bank or a corner), so dividing by it alone amplifies the easy episodes' cost - and
        with it the torque and torque-rate price of the exploration noise, which does not shrink with the
        road - hundreds of times: the noise of those episodes then dominates the policy gradient. A floor
        of about the cost of a modest constant torque bounds that amplification and leaves the episodes
        whose passive cost is large (what there is to gain) normalised as before. It changes the training
        signal only: ``info["cost"]`` stays the raw quadratic cost."""
        block = max(1, min(REFERENCE_BLOCK, 1024 // self.num_cars))
        drawn = []
        for car in range(self.num_cars):
            if self._rngs[car] is None:
                continue
            for _ in range(block - len(self._queues[car])):
                drawn.append((car, self._draw(car)))
        if drawn:
            costs = self._normaliser([d for _, d in drawn])
            for (car, d), cost in zip(drawn, costs):
                self._queues[car].append(replace(d, reference_cost=float(cost)))


RESET_OPTIONS = ("scenario",)
"""What ``reset(options=...)`` accepts: ``{"scenario": name or Scenario}`` drives that scenario this episode."""


def scenario_option(options: dict | None, num_cars: int = 1):
    """The scenario chosen by ``reset(options=...)`` (None: the config's); a vector env may give one per car."""
    if not options:
        return None
    if not isinstance(options, dict) or set(options) - set(RESET_OPTIONS):
        raise ValueError(f"reset(options={options!r}); allowed keys: {list(RESET_OPTIONS)}")
    scenario = options.get("scenario")
    chosen = scenario if isinstance(scenario, (list, tuple)) else [scenario]
    if isinstance(scenario, (list, tuple)) and len(scenario) != num_cars:
        raise ValueError(f"reset(options={{'scenario': [...]}}) got {len(scenario)} scenarios for {num_cars} cars")
    for s in chosen:
        if not isinstance(s, Scenario) and s not in SCENARIOS:
            raise ValueError(f"reset(options={{'scenario': {s!r}}}); allowed: a Scenario or one of {list(SCENARIOS)}")
    return scenario
