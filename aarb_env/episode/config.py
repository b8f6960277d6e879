"""The environment's keyword arguments, validated into one frozen object (shared by the scalar and the
vector env, so that both accept exactly the same options with the same errors)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from aarb_env.episode import randomization
from aarb_env.episode.rewards import make_weights
from aarb_env.episode.sensors import PRESETS as SENSOR_PRESETS
from aarb_env.episode.sensors import SIGNALS as SENSOR_SIGNALS
from aarb_env.physics.driver import DRIVER_MODES
from aarb_env.physics.fidelities import FIDELITIES
from aarb_env.physics.scenarios import SCENARIOS
from aarb_env.physics.steppers import INTEGRATORS
from aarb_env.physics.units import DEG
from aarb_env.physics.vehicle import KINEMATIC_SETUPS, RENAMED_VEHICLES
from aarb_env.physics.vehicle_spec import plain_spec, resolve_vehicle

OBSERVATION_SCALES: dict[str, float] = {
    "z": 0.01, "z_dot": 0.1, "pitch": 0.005, "pitch_rate": 0.05, "roll": 1.0 * DEG, "roll_rate": 10.0 * DEG,
    "v_y": 0.1, "yaw_rate": 1.0 * DEG, "yaw_rate_ref": 1.0 * DEG, "yaw_rate_error": 1.0 * DEG,
    "yaw_rate_error_integral": 1.0 * DEG, "lateral_deviation": 0.5, "heading": 1.0 * DEG,
    "steering_wheel_angle": 5.0 * DEG, "steering_wheel_rate": 50.0 * DEG, "steering_wheel_torque": 1.0,
    "lateral_acceleration": 1.0, "lateral_acceleration_sensor": 1.0, "roll_torque": 2000.0, "previous_action": 1.0,
    **{f"wheel_load_change_{w}": 1000.0 for w in ("fl", "fr", "rl", "rr")},
    **{f"extension_{w}": 0.02 for w in ("fl", "fr", "rl", "rr")},
}
"""Nominal scale of every signal the observation may hold, in its SI unit (m, m/s, rad, rad/s, N m, N,
m/s^2; previous_action is already in [-1, 1]). The observation is the signal divided by its scale."""

DEFAULT_OBSERVATION = (
    "z", "z_dot", "pitch", "pitch_rate", "roll", "roll_rate", "v_y", "yaw_rate",  # the design model's states
    "yaw_rate_ref", "yaw_rate_error_integral",  # what LQI adds (thesis eq. 3.5)
    "lateral_deviation", "heading", "steering_wheel_angle", "steering_wheel_torque", "previous_action",
)

OBSERVATION_BOUND = 1e6
"""Observations are clipped to +-OBSERVATION_BOUND nominal scales (a non-finite one, which only a diverged
state gives - and which ends the episode - reads 0)."""

PREVIEW_POINTS = 10
"""Road-preview points per side, evenly spaced up to preview_s * speed ahead of the front axle."""
PREVIEW_SCALE_M = 0.05
"""Nominal scale of a previewed road height [m]."""

BACKENDS = ("numba", "numpy")
"""Stepping cores: compiled, or the plain numpy reference (the same arithmetic)."""

@dataclass(frozen=True)
class EnvConfig:
    """Options of an AARB environment (see the README's table)."""

    scenario: str = "bump"
    vehicle: object = "large_suv"
    """A preset name (``aarb_env.physics.vehicle.VEHICLES``), a YAML or TOML file of vehicle fields, or a mapping of
    them over a ``base:`` preset (``aarb_env.physics.vehicle_spec``); kept as given, in plain YAML types."""
    setup: str = "setup1"
    """The kinematic setup: ``setup1`` the vehicle's own K&C, ``setup2`` its roll steer reversed (thesis 4.3)."""
    driver: str = "in_loop"
    fidelity: str = "design"
    speed_kmh: float = 100.0
    control_hz: float = 100.0
    reward: object = None
    """A preset name, a dict of weights, or None for the driver mode's preset."""
    observation: tuple | None = None
    """The observed signals (default ``DEFAULT_OBSERVATION``); with production sensors the signals they
    measure (``aarb_env.episode.sensors.SIGNALS``, set by ``sensors``: not to be given then)."""
    randomize: dict = field(default_factory=dict)
    """Per-episode vehicle and driver distributions by key (``aarb_env.episode.randomization``); each car draws
    its own."""
    sensor_noise: float = 0.0
    """Gaussian observation noise, standard deviation as a fraction of each signal's nominal scale."""
    sensors: str = "full_state"
    """``full_state`` (the signals of ``observation``, with ``sensor_noise``) or ``production`` (the
    production sensors with their own biases, noise, quantisation and latency: ``aarb_env.episode.sensors``);
    ``production_ideal``: the production sensors without errors."""
    max_roll_torque: float | None = None
    """Bar torque at action +-1 [N m]; default: the vehicle's actuator limit."""
    preview_s: float = 0.0
    """Road preview horizon [s]: PREVIEW_POINTS heights per side up to preview_s * speed ahead; 0: none."""
    normalize: bool | None = None
    """Divide rewards by the passive car's cost of the same episode; default: only for ``mixed``."""
    normalize_floor: float = 0.0
    """Cost per second of episode added to the normaliser (the passive cost), so that it cannot vanish:
    0.001 is the cost of a constant 10 % of 2000 N m under either preset (see ``aarb_env.episode.fleet``)."""
    gamma: float = 0.995
    """Discount factor that prices an early termination as r_min / (1 - gamma)."""
    driver_delay_s: float = 0.2
    """Reaction delay of the in-loop driver [s] (the thesis also uses 0.5 s)."""
    info_signals: bool = True
    """Put every signal and reward term into ``info`` (False: an empty info, for training throughput)."""
    backend: str = "numba"
    """The stepping core: ``numba`` (compiled, ``aarb_env.kernel.linear``) or ``numpy`` (the plain reference)."""
    integrator: str = "exponential"
    """How the ``nonlinear`` fidelity is integrated: ``exponential`` (exact linear part, tyres and Dahl friction
    held to second order, 2 ms steps) or ``rk4`` (RK4 at the physics step, the reference it is validated
    against: ``aarb_env.physics.steppers``); the linear fidelities step exactly either way."""
    physics_step_s: float = 0.001
    """The physics substep [s] (the control period holds a whole number of them, the nearest): the road and
    wind inputs are held over it, RK4 steps by it."""

    def __post_init__(self) -> None:
        def choice(key, value, allowed):
            if value not in allowed:
                raise ValueError(f"{key}={value!r} is not allowed; allowed: {list(allowed)}")

        def number(key, value, low, high):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (low <= value <= high):
                raise ValueError(f"{key}={value!r} is out of range; allowed [{low}, {high}]")

        choice("scenario", self.scenario, SCENARIOS)
        choice("setup", self.setup, KINEMATIC_SETUPS)
        if isinstance(self.vehicle, str) and self.vehicle in RENAMED_VEHICLES:  # a run written before the preset
            object.__setattr__(self, "vehicle", RENAMED_VEHICLES[self.vehicle])  # was named by its evidence
        object.__setattr__(self, "vehicle", plain_spec(self.vehicle))
        resolve_vehicle(self.vehicle, self.setup)  # a bad vehicle raises, naming its file and key
        choice("driver", self.driver, DRIVER_MODES)
        choice("fidelity", self.fidelity, FIDELITIES)
        choice("backend", self.backend, BACKENDS)
        choice("integrator", self.integrator, INTEGRATORS)
        number("physics_step_s", self.physics_step_s, 1e-5, 0.01)
        if self.integrator != "exponential" and self.fidelity != "nonlinear":
            raise ValueError(f"integrator={self.integrator!r} applies to fidelity='nonlinear' only "
                             f"(fidelity={self.fidelity!r} is stepped exactly); allowed: leave it out")
        number("speed_kmh", self.speed_kmh, 20.0, 200.0)
        number("control_hz", self.control_hz, 10.0, 1000.0)
        number("sensor_noise", self.sensor_noise, 0.0, 10.0)
        number("preview_s", self.preview_s, 0.0, 5.0)
        number("gamma", self.gamma, 0.0, 0.99999)
        number("driver_delay_s", self.driver_delay_s, 0.0, 2.0)
        number("normalize_floor", self.normalize_floor, 0.0, 1e6)
        if self.max_roll_torque is not None:
            number("max_roll_torque", self.max_roll_torque, 1.0, 10000.0)
        if not isinstance(self.info_signals, bool):
            raise ValueError(f"info_signals={self.info_signals!r}; allowed: True or False")
        if self.normalize is not None and not isinstance(self.normalize, bool):
            raise ValueError(f"normalize={self.normalize!r}; allowed: True, False or None")
        try:
            make_weights(self.driver if self.reward is None else self.reward)
        except ValueError as error:
            raise ValueError(f"reward: {error}") from None
        choice("sensors", self.sensors if isinstance(self.sensors, str) else repr(self.sensors), SENSOR_PRESETS)
        observation = self.observation
        if self.sensors != "full_state":
            given = observation is not None and tuple(observation) != SENSOR_SIGNALS
            if given or self.sensor_noise:
                bad = ("observation", observation) if given else ("sensor_noise", self.sensor_noise)
                raise ValueError(f"{bad[0]}={bad[1]!r} and sensors={self.sensors!r} are both given: the "
                                 f"production sensors make the observation and its noise (aarb_env.episode.sensors); "
                                 f"allowed: leave {bad[0]} out, or sensors='full_state'")
            observation = SENSOR_SIGNALS
        elif observation is None:
            observation = DEFAULT_OBSERVATION
        observation = tuple(observation) if not isinstance(observation, str) else (observation,)
        unknown = [name for name in observation if name not in OBSERVATION_SCALES]
        if unknown or not observation or len(set(observation)) != len(observation):
            raise ValueError(f"observation={list(observation)!r}: unknown or repeated names {unknown}; "
                             f"allowed (non-empty, no repeats): {sorted(OBSERVATION_SCALES)}")
        object.__setattr__(self, "observation", observation)
        randomization.parse(self.randomize)  # a bad key, spec or range raises, naming it

    @property
    def weights(self) -> dict[str, float]:
        return make_weights(self.driver if self.reward is None else self.reward)

    @property
    def normalized(self) -> bool:
        return self.scenario == "mixed" if self.normalize is None else self.normalize


def make_config(**kwargs) -> EnvConfig:
    """An EnvConfig from keyword arguments; an unknown keyword is named with the allowed ones."""
    known = [f.name for f in fields(EnvConfig)]
    unknown = sorted(set(kwargs) - set(known))
    if unknown:
        raise ValueError(f"unknown keyword argument(s) {unknown}; allowed: {known}")
    return EnvConfig(**kwargs)
