"""Production sensors: what a chassis controller really measures, computed from the simulator's signals.

``sensors="full_state"`` (the default) observes the model's states themselves (``aarb_env.episode.observation``).
``sensors="production"`` observes what a production car's AARB controller receives instead: the IMU (yaw
rate, roll rate, lateral acceleration), the steering-angle and steering-torque sensors, four ride-height
sensors, four wheel speeds, the bar's own torque and the lane-keeping system's yaw-rate request. Each sensor
i measures its true value s_i with a bias b_i (drawn per episode from the car's generator), white noise n_i,
a quantisation step q_i, a sample period of H_i whole control periods (a camera's frame rate) and a latency of
L_i whole control periods:

    m_i[k] = q_i * round((s_i[k_i] + b_i + n_i[k_i]) / q_i),  k_i = H_i floor(k / H_i),    observed_i[k] = m_i[k - L_i]

(k counts the episode's periods; before the episode's first sample the sensor holds it). The front camera
measures the lane: the car's lateral offset from the lane centre and its heading to the lane, so that a
controller can keep the lane hands off. ``production_ideal`` is the same sensor set measured perfectly (no bias,
noise, quantisation, sample period or latency): what the sensor set alone costs a controller.

The values are those of typical automotive parts (each ``Sensor.source`` says where a value comes from; an
assumption is labelled as one). Bosch states a datasheet's typical value as one standard deviation, so a
datasheet's "typ." offset is taken as the bias's standard deviation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from aarb_env.physics.units import DEG, GRAVITY_MPS2, KMH

WHEELS = ("fl", "fr", "rl", "rr")


@dataclass(frozen=True)
class Sensor:
    """One sensor: the simulator signal it measures and its errors, in the signal's SI unit."""

    name: str
    """Its name in the observation."""
    signal: str
    """The simulator signal it measures (a wheel speed measures ``yaw_rate``, see ``wheel``)."""
    unit: str
    scale: float
    """Nominal scale [unit]: the observation is the measurement divided by it."""
    noise_std: float
    """Standard deviation of the white noise per sample [unit]."""
    bias_std: float
    """Standard deviation of the bias, drawn once per episode [unit]."""
    lsb: float
    """Quantisation step [unit] (0: none)."""
    latency_s: float
    """Delay until the controller has the sample [s]; rounded to whole control periods."""
    source: str
    wheel: str | None = None
    """For a wheel speed: the wheel. v_i = V - yaw_rate * y_i with y_i = +track/2 (left), -track/2 (right)
    (ISO 8855: a body point at lateral position y moves forward at V - r y), V the car's forward speed."""
    sample_period_s: float = 0.0
    """Time between two samples [s] (a camera's frame period), rounded to whole control periods; the value
    is held in between; 0: a sample every control period."""

    def __post_init__(self) -> None:
        for key in ("scale", "noise_std", "bias_std", "lsb", "latency_s", "sample_period_s"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"Sensor {self.name!r}: {key}={value!r}; allowed: a finite number >= 0")
        if self.scale <= 0:
            raise ValueError(f"Sensor {self.name!r}: scale={self.scale!r}; allowed: a finite number > 0")
        if self.wheel is not None and self.wheel not in WHEELS:
            raise ValueError(f"Sensor {self.name!r}: wheel={self.wheel!r}; allowed: {list(WHEELS)} or None")


_GYRO_SOURCE = ("MEMS gyroscope of the Bosch SMI130/SMI230 class (16 bit, +-125 deg/s range: 262.1 LSB per "
                "deg/s): noise density 0.014 deg/s/sqrt(Hz) over the 32 Hz filter bandwidth of a 100 Hz "
                "output rate = 0.08 deg/s; datasheet zero-rate offset +-1 deg/s typ., which the ESC's "
                "standstill offset compensation reduces to its drift, 0.015 deg/s/K (assumption: 0.1 deg/s "
                "residual, about 7 K since the last compensation); latency one CAN cycle (assumption)")
_ACCELEROMETER_SOURCE = ("MEMS accelerometer of the same class (16 bit, +-4 g range: 8192 LSB per g): noise "
                         "density 150 ug/sqrt(Hz) over a 40 Hz bandwidth = 0.95 mg; datasheet zero-g offset "
                         "+-60 mg typ., after the ECU's offset learning (assumption) 10 mg residual; body-fixed, it "
                         "reads the specific force, signal lateral_acceleration_sensor: (a_y - g_y) cos(roll) + "
                         "g sin(roll), linearised, roll against the road plane (plant); latency one CAN cycle "
                         "(assumption)")
_RIDE_HEIGHT_SOURCE = ("Hall-effect angle ride-height sensor on a link, 0.5-4.5 V over +-100 mm of wheel travel "
                       "(assumption) read by a 10-bit ADC: 0.25 mm steps; noise 0.2 mm and calibration offset "
                       "1 mm (assumptions); latency one period (assumption)")
_WHEEL_SPEED_SOURCE = ("active (Hall) wheel-speed sensor on a 48-tooth tone wheel, speed computed by the ABS "
                       "ECU: CAN resolution 0.01 km/h (assumption); noise 0.02 m/s from the tone wheel's pitch "
                       "errors over a 10 ms window (assumption); residual rolling-radius error after the ECU's "
                       "tyre-tolerance learning 0.002 m/s (assumption); latency two periods (ABS ECU cycle plus "
                       "CAN, assumption)")

_CAMERA_SOURCE = ("front lane camera of the Mobileye EyeQ class, its lane output on CAN (the lane messages "
                  "0x766-0x769 as decoded by OpenICV, github.com/Tsinghua-OpenICV/OpenICV, Sensors/Mobileye): one "
                  "sample per video frame at 15 frames per second, latency 100 ms of exposure, image processing "
                  "and CAN (assumptions)")

PRODUCTION: tuple[Sensor, ...] = (
    Sensor("imu_yaw_rate", "yaw_rate", "rad/s", 1.0 * DEG, 0.08 * DEG, 0.1 * DEG, DEG / 262.144, 0.01,
           _GYRO_SOURCE),
    Sensor("imu_roll_rate", "roll_rate", "rad/s", 10.0 * DEG, 0.08 * DEG, 0.1 * DEG, DEG / 262.144, 0.01,
           _GYRO_SOURCE),
    Sensor("imu_lateral_acceleration", "lateral_acceleration_sensor", "m/s^2", 1.0, 0.95e-3 * GRAVITY_MPS2,
           10e-3 * GRAVITY_MPS2, GRAVITY_MPS2 / 8192.0, 0.01, _ACCELEROMETER_SOURCE),
    Sensor("sas_steering_wheel_angle", "steering_wheel_angle", "rad", 5.0 * DEG, 0.05 * DEG, 0.5 * DEG, 0.1 * DEG,
           0.01, "steering-angle sensor of the Bosch LWS class (GMR, +-780 deg, CAN): 0.1 deg per bit; noise "
           "0.05 deg and straight-ahead calibration offset 0.5 deg (assumptions); latency one CAN cycle"),
    Sensor("eps_steering_wheel_torque", "steering_wheel_torque", "N m", 1.0, 0.02, 0.05, 0.01, 0.01,
           "EPS torsion-bar torque sensor, +-10 N m: 0.01 N m steps, noise 0.02 N m, offset 0.05 N m "
           "(assumptions); latency one CAN cycle"),
    *(Sensor(f"ride_height_{w}", f"extension_{w}", "m", 0.02, 0.2e-3, 1e-3, 0.25e-3, 0.01, _RIDE_HEIGHT_SOURCE)
      for w in WHEELS),
    *(Sensor(f"wheel_speed_{w}", "yaw_rate", "m/s", 10.0, 0.02, 0.002, 0.01 * KMH, 0.02, _WHEEL_SPEED_SOURCE,
             wheel=w) for w in WHEELS),
    Sensor("arb_roll_torque", "roll_torque", "N m", 2000.0, 10.0, 10.0, 1.0, 0.01,
           "the bar actuator's torque estimate from its motor current: noise and offset 0.5 % of 2000 N m, "
           "1 N m steps (assumptions); latency one CAN cycle"),
    Sensor("camera_yaw_rate_ref", "yaw_rate_ref", "rad/s", 1.0 * DEG, 0.01 * DEG, 0.0, 0.001 * DEG, 0.1,
           "the lane-keeping system's yaw-rate request, computed from the camera's lane curvature (here: "
           "speed times the lane's curvature): noise 0.01 deg/s, about 6e-6 1/m of curvature at 100 km/h, "
           "0.001 deg/s steps, latency 100 ms of camera frames and image processing (assumptions)"),
    Sensor("camera_lateral_offset", "lateral_deviation", "m", 0.5, 0.02, 0.02, 1.0 / 256.0, 0.1,
           _CAMERA_SOURCE + "; the lateral offset: 1/256 m steps (the lane message's position C0), noise 0.02 m "
           "and an offset of 0.02 m from the camera's lateral mounting (assumptions)", sample_period_s=1.0 / 15.0),
    Sensor("camera_heading", "heading", "rad", 1.0 * DEG, 0.1 * DEG, 0.1 * DEG, 1.0 / 1024.0, 0.1,
           _CAMERA_SOURCE + "; the heading to the lane: 1/1024 rad steps (the lane message's heading C1), noise "
           "0.1 deg and a yaw misalignment of 0.1 deg after the camera's online aiming (assumptions)",
           sample_period_s=1.0 / 15.0),
)
"""The production sensor set (values and their sources in each ``source``)."""


def _ideal(sensors: tuple[Sensor, ...]) -> tuple[Sensor, ...]:
    return tuple(replace(s, noise_std=0.0, bias_std=0.0, lsb=0.0, latency_s=0.0, sample_period_s=0.0,
                         source="ideal: the production sensor measured perfectly") for s in sensors)


PRESETS: dict[str, tuple[Sensor, ...] | None] = {
    "full_state": None, "production": PRODUCTION, "production_ideal": _ideal(PRODUCTION)}
"""The ``sensors`` option's values: None observes the model's states (``EnvConfig.observation``)."""

SIGNALS: tuple[str, ...] = tuple(dict.fromkeys(s.signal for s in PRODUCTION))
"""The simulator signals the production sensors measure (the raw observation they are computed from)."""


def sensor_set(preset: str) -> tuple[Sensor, ...] | None:
    """The sensors of a preset (None for ``full_state``); an unknown name raises, naming the allowed ones."""
    if preset not in PRESETS:
        raise ValueError(f"sensors={preset!r} is not allowed; allowed: {list(PRESETS)}")
    return PRESETS[preset]


def latency_steps(sensor: Sensor, dt: float) -> int:
    """The sensor's latency in whole control periods of ``dt`` [s] (nearest)."""
    return int(round(sensor.latency_s / dt))


def sample_steps(sensor: Sensor, dt: float) -> int:
    """The sensor's sample period in whole control periods of ``dt`` [s] (nearest, at least 1)."""
    return max(1, int(round(sensor.sample_period_s / dt)))


def lateral_positions(sensors: tuple[Sensor, ...]) -> np.ndarray:
    """y_i / track of each sensor's wheel (+1/2 left, -1/2 right, ISO 8855), 0 for a sensor on no wheel."""
    return np.array([0.0 if s.wheel is None else (0.5 if s.wheel[1] == "l" else -0.5) for s in sensors])


class SensorLayer:
    """The sensors of N cars: from the raw observation (the measured signals in nominal scales, then any
    road preview) to the sensors' observation (their measurements in nominal scales, then the preview)."""

    def __init__(self, sensors: tuple[Sensor, ...], raw_names: tuple[str, ...], raw_scales: np.ndarray,
                 num_cars: int, dt: float):
        self.sensors, self.num_cars = sensors, int(num_cars)
        self.names = tuple(s.name for s in sensors)
        self.scales = np.array([s.scale for s in sensors])
        missing = sorted({s.signal for s in sensors} - set(raw_names))
        if missing:
            raise ValueError(f"the raw observation {list(raw_names)} lacks the sensors' signals {missing}")
        self._columns = np.array([raw_names.index(s.signal) for s in sensors])
        self._raw_scales = np.asarray(raw_scales, dtype=float)[self._columns]
        self._n_raw = len(raw_names)
        self.latency = np.array([latency_steps(s, dt) for s in sensors])
        """Latency of each sensor [control periods]."""
        self.hold = np.array([sample_steps(s, dt) for s in sensors])
        """Sample period of each sensor [control periods]."""
        self._holding = bool(np.any(self.hold > 1))
        self._held = np.zeros((self.num_cars, len(sensors)))
        self._periods = np.zeros(self.num_cars, dtype=np.int64)
        self._noise = np.array([s.noise_std for s in sensors])
        self._bias_std = np.array([s.bias_std for s in sensors])
        self._lsb = np.array([s.lsb for s in sensors])
        self._quantised = self._lsb > 0
        self._random = bool(np.any(self._noise > 0) or np.any(self._bias_std > 0))
        self._lateral = lateral_positions(sensors)
        self._wheel = np.flatnonzero([s.wheel is not None for s in sensors])
        self.bias = np.zeros((self.num_cars, len(sensors)))
        """This episode's bias of each car's sensors [their units]."""
        self._history = np.zeros((self.num_cars, int(self.latency.max(initial=0)) + 1, len(sensors)))
        self._fresh = np.ones(self.num_cars, dtype=bool)
        self._speed = np.zeros(self.num_cars)
        self._track = np.zeros(self.num_cars)

    def start(self, cars, speed_mps, track_m) -> None:
        """New episodes for ``cars``: forward speed V [m/s] and track [m] per car (arrays of len(cars) or
        floats); each car's next measurement draws its biases and fills its latency line."""
        idx = np.asarray(cars, dtype=np.int64)
        self._fresh[idx] = True
        self._speed[idx] = speed_mps
        self._track[idx] = track_m

    def true_values(self, raw: np.ndarray, cars: np.ndarray) -> np.ndarray:
        """What each sensor would read without errors [its unit], (len(cars), sensors)."""
        values = raw[:, self._columns] * self._raw_scales
        w = self._wheel
        values[:, w] = self._speed[cars, None] - values[:, w] * (self._lateral[w] * self._track[cars, None])
        return values

    def measure(self, raw: np.ndarray, rngs: list[np.random.Generator], cars) -> np.ndarray:
        """The observation of ``cars`` (one row of ``raw`` and one generator each): biases and noise drawn
        from each car's generator (biases at its episode's first measurement, then the noise)."""
        cars = np.asarray(cars, dtype=np.int64).reshape(-1)
        if len(rngs) != len(cars) or raw.shape[0] != len(cars):
            raise ValueError(f"{raw.shape[0]} observation rows, {len(rngs)} generators and {len(cars)} cars; "
                             "allowed: one generator and one car per row")
        measured = self.true_values(raw, cars)
        if self._random:
            for row, (car, rng) in enumerate(zip(cars, rngs)):
                if self._fresh[car]:
                    self.bias[car] = self._bias_std * rng.standard_normal(len(self.sensors))
                measured[row] += self.bias[car] + self._noise * rng.standard_normal(len(self.sensors))
        q = self._quantised
        measured[:, q] = self._lsb[q] * np.round(measured[:, q] / self._lsb[q])
        fresh = self._fresh[cars]
        if self._holding:  # between two samples a sensor holds its last one
            self._periods[cars[fresh]] = 0
            sampled = fresh[:, None] | (self._periods[cars, None] % self.hold == 0)
            measured = np.where(sampled, measured, self._held[cars])
            self._held[cars] = measured
            self._periods[cars] += 1
        history = self._history[cars]
        history[fresh] = measured[fresh, None, :]
        history[~fresh] = np.concatenate([measured[~fresh, None, :], history[~fresh, :-1]], axis=1)
        self._history[cars] = history
        self._fresh[cars] = False
        delayed = history[:, self.latency, np.arange(len(self.sensors))]
        return np.concatenate([delayed / self.scales, raw[:, self._n_raw:]], axis=1)
