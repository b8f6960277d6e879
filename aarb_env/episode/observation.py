"""What a policy observes: named signals in nominal scales, the road preview ahead, and sensor noise; or,
with ``sensors="production"``, the production sensors' measurements of those signals (``aarb_env.episode.sensors``)."""

from __future__ import annotations

import numpy as np

from aarb_env.episode import sensors
from aarb_env.episode.config import OBSERVATION_BOUND, OBSERVATION_SCALES, PREVIEW_POINTS, PREVIEW_SCALE_M, EnvConfig
from aarb_env.physics import roads

DERIVED = ("yaw_rate_error", "yaw_rate_error_integral", "previous_action", "roll_torque_rate")
"""Observable entries the simulator does not output: the fleet computes them."""


def preview_names(config: EnvConfig) -> tuple[str, ...]:
    """Names of the road-preview entries that follow the configured observation (none without preview)."""
    if config.preview_s <= 0:
        return ()
    return tuple(f"preview_{side}_{j}" for side in roads.SIDES for j in range(PREVIEW_POINTS))


def observation_names(config: EnvConfig) -> tuple[str, ...]:
    """The names of the observation's entries, in order: the configured signals, or the production
    sensors' names (``sensors`` other than ``full_state``), then the road preview."""
    chosen = sensors.sensor_set(config.sensors)
    names = tuple(config.observation) if chosen is None else tuple(s.name for s in chosen)
    return names + preview_names(config)


class ObservationModel:
    """The observation of N cars: signals by name divided by their nominal scale, clipped to
    +-OBSERVATION_BOUND; then PREVIEW_POINTS road heights per side ahead of the front axle (``preview_s``);
    Gaussian noise of ``sensor_noise`` nominal scales, drawn from each car's generator (``add_noise``).

    With production sensors ``observe`` gives the raw observation (the signals the sensors measure,
    ``raw_names``) and ``add_noise`` turns it into the sensors' (``names``; ``aarb_env.episode.sensors``)."""

    def __init__(self, config: EnvConfig, num_cars: int, dt: float):
        self.config, self.num_cars, self.dt = config, num_cars, dt
        self.raw_names = tuple(config.observation) + preview_names(config)
        """The entries ``observe`` gives (the stepping cores compute them)."""
        self.raw_scales = np.array([OBSERVATION_SCALES[n] for n in config.observation]
                                   + [PREVIEW_SCALE_M] * (len(self.raw_names) - len(config.observation)))
        chosen = sensors.sensor_set(config.sensors)
        self.sensors = None if chosen is None else sensors.SensorLayer(chosen, tuple(config.observation),
                                                                       self.raw_scales, num_cars, dt)
        """The production sensors (None with ``sensors="full_state"``)."""
        self.names = observation_names(config)
        self.scales = self.raw_scales if self.sensors is None else np.concatenate(
            [self.sensors.scales, self.raw_scales[len(config.observation):]])
        """Nominal scale of each entry in its SI unit: physical value = observation * scale."""
        self.signals = tuple(n for n in config.observation if n not in DERIVED)
        """The simulator signals it reads."""
        self._inverse_scales = 1.0 / self.raw_scales
        self._preview = np.zeros((num_cars, 1, 2 * PREVIEW_POINTS))
        self._n_signals = len(config.observation)

    def bind(self, columns: dict[str, int]) -> None:
        """Where each observed signal sits in the rows that ``observe`` is given."""
        observed = self.config.observation
        self._from_signals = [i for i, n in enumerate(observed) if n in columns]
        self._signal_columns = [columns[observed[i]] for i in self._from_signals]
        self._derived = [(i, n) for i, n in enumerate(observed) if n not in columns]

    @property
    def preview_heights(self) -> np.ndarray:
        """The road heights ahead [m] per car and control step, (N, steps, 2 * PREVIEW_POINTS)."""
        return self._preview

    def load_preview(self, cars, scenarios, speeds_mps, tracks_m, steps: int) -> None:
        """The road heights ahead [m] at every control step of each car's new episode; each car's speed
        [m/s] and track [m] (one per car in ``cars``)."""
        if self.config.preview_s <= 0:
            return
        if self._preview.shape[1] < steps:
            grown = np.zeros((self.num_cars, steps, 2 * PREVIEW_POINTS))
            grown[:, :self._preview.shape[1]] = self._preview
            self._preview = grown
        for car, scenario, speed_mps, track_m in zip(cars, scenarios, speeds_mps, tracks_m):
            distances = speed_mps * self.config.preview_s * np.arange(1, PREVIEW_POINTS + 1) / PREVIEW_POINTS
            x_front = speed_mps * self.dt * np.arange(steps)
            heights = roads.preview(scenario.road, x_front, distances, track_m)  # (steps, 2, P)
            self._preview[car, :steps] = heights.reshape(steps, 2 * PREVIEW_POINTS)
            self._preview[car, steps:] = 0.0  # past a shorter episode's end (a randomised fleet of one)

    def observe(self, y: np.ndarray, derived: dict[str, np.ndarray], step_index: np.ndarray) -> np.ndarray:
        """(N, len(names)) float64 from the signal rows ``y`` (columns as bound), the derived entries by
        name, and each car's step (for the preview)."""
        obs = np.empty((self.num_cars, len(self.raw_names)))
        obs[:, self._from_signals] = y[:, self._signal_columns]
        for position, name in self._derived:
            obs[:, position] = derived[name]
        if self.config.preview_s > 0:
            k = np.minimum(step_index, self._preview.shape[1] - 1)
            obs[:, self._n_signals:] = self._preview[np.arange(self.num_cars), k]
        obs *= self._inverse_scales
        np.clip(obs, -OBSERVATION_BOUND, OBSERVATION_BOUND, out=obs)
        if not np.isfinite(obs.sum()):
            np.nan_to_num(obs, nan=0.0, copy=False)
        return obs

    def start_sensors(self, cars, speed_mps, track_m) -> None:
        """New episodes for ``cars`` with forward speed V [m/s] and track [m] per car (arrays of
        len(cars), or floats): their sensors draw new biases (``aarb_env.episode.sensors``)."""
        if self.sensors is not None:
            self.sensors.start(cars, speed_mps, track_m)

    def add_noise(self, obs: np.ndarray, rngs: list[np.random.Generator], cars=None) -> np.ndarray:
        """``obs`` (one row per generator; rows of ``cars``, default all) with the sensor noise added; with
        production sensors the raw observation measured by them (``SensorLayer.measure``)."""
        if self.sensors is not None:
            if cars is None and len(rngs) != self.num_cars:
                raise ValueError(f"{len(rngs)} generators for {self.num_cars} cars: name the cars (cars=...)")
            measured = self.sensors.measure(obs, rngs, np.arange(self.num_cars) if cars is None else cars)
            np.clip(measured, -OBSERVATION_BOUND, OBSERVATION_BOUND, out=measured)
            return measured
        if self.config.sensor_noise <= 0 or len(rngs) == 0:
            return obs
        noise = np.stack([rng.standard_normal(obs.shape[1]) for rng in rngs])
        return obs + self.config.sensor_noise * noise
