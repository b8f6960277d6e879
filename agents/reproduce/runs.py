"""The simulations several row groups share: the recorded chapter-5 episodes (``Episode``, ``record_episode``), the
chapter-5 cases (``CASES``: scenario x driver with the thesis's weighting) run for every policy on both setups
(``run_case``), and the constant-torque runs of fig. 4.4e/f (``constant_torque_runs``); with the settings
they share (setups, controllers, fidelities, the steady window)."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env import analysis
from aarb_env.physics.scenarios import Scenario
from aarb_env.physics.simulator import Simulator
from aarb_env.physics.vehicle import KINEMATIC_SETUPS, preset
from agents.controllers import baselines
from baselines.base import Policy

SETUPS = tuple(sorted(KINEMATIC_SETUPS))
CONTROLLERS = ("lqr", "lqi", "hinf")
POLICIES = ("passive",) + CONTROLLERS
LABELS = {"passive": "passive", "lqr": "LQR", "lqi": "LQI", "hinf": "Hinf"}
DEFAULT_FIDELITY = "full"
STEADY_WINDOW_S = 1.0
"""Steady values are means over the last STEADY_WINDOW_S of an episode [s]."""
KC_STEP_NM = analysis.KC_STEP_NM
CONSTANT_TORQUE_START_S = 1.0
"""Fig. 4.4e/f analogue: the constant bar torque starts here [s] (zero before)."""
CONSTANT_TORQUE_DURATION_S = 8.0
SIGNALS = ("time", "roll", "yaw_rate", "yaw_rate_ref", "lateral_deviation", "lateral_acceleration",
           "lateral_acceleration_sensor", "steering_wheel_torque", "steering_wheel_angle", "front_steer_angle",
           "roll_torque", "steering_friction_torque")
"""Signals recorded per chapter-5 episode (SI units)."""


# --- episodes -----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Episode:
    """One recorded episode: ``SIGNALS`` per control step after each step (SI)."""

    signals: dict[str, np.ndarray]
    terminated: bool
    dt: float

    def peak(self, name: str) -> float:
        return float(np.max(np.abs(self.signals[name])))

    def rms(self, name: str) -> float:
        return float(np.sqrt(np.mean(np.square(self.signals[name]))))

    def steady(self, name: str) -> float:
        """Mean over the last STEADY_WINDOW_S."""
        n = max(1, int(round(STEADY_WINDOW_S / self.dt)))
        return float(np.mean(self.signals[name][-n:]))

    def final(self, name: str) -> float:
        return float(self.signals[name][-1])

    @property
    def end_s(self) -> float:
        return float(self.signals["time"][-1])


def record_episode(env, policy: Policy, seed: int = 0) -> Episode:
    """Drive one episode with ``policy`` and record ``SIGNALS`` from ``info["signals"]``."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    trace: dict[str, list[float]] = {name: [] for name in SIGNALS}
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        for name in SIGNALS:
            trace[name].append(float(info["signals"][name]))
        if terminated or truncated:
            return Episode({k: np.array(v) for k, v in trace.items()}, bool(terminated), env.unwrapped.dt)


class ConstantTorque(Policy):
    """A constant bar torque [N m] (thesis 4.3: "constant 2000 Nm roll torque")."""

    name = "constant"

    def __init__(self, env, torque_nm: float):
        super().__init__(env)
        self.torque_nm = float(torque_nm)

    def torque(self, physical):
        return np.full(len(next(iter(physical.values()))), self.torque_nm)


@dataclass(frozen=True)
class Case:
    """One chapter-5 test: scenario x driver, with the thesis's weighting for it."""

    section: str
    scenario: str
    driver: str
    weighting: str
    env_id: str
    title: str


CASES = (
    Case("5.1.1", "double_bump", "in_loop", "roll", "AARB/DoubleBump-v2", "double bump, driver in the loop"),
    Case("5.1.2", "bump", "hands_off", "yaw_rate", "AARB/Bump-v2", "single bump, hands off"),
    Case("5.2.1", "bank", "in_loop", "roll", "AARB/Bank-v2", "4 % bank, driver in the loop"),
    Case("5.2.2", "bank", "hands_off", "yaw_rate", "AARB/Bank-v2", "4 % bank, hands off"),
    Case("5.3.1", "corner", "in_loop", "yaw_rate", "AARB/Corner-v2", "corner, driver in the loop"),
    Case("5.3.2", "corner", "hands_off", "yaw_rate", "AARB/Corner-v2", "corner with 1 N m hand torque, hands off"),
)
"""Weightings: roll in the loop on bumps and the bank (5.1.1, 5.2.1: "weighting body roll angle produces
better performance"), yaw rate in the loop in the corner (l. 1530: "yaw rate needs to be set as the
tracking variable"), yaw rate hands off (tables 3.3.5/3.3.6)."""
CASE_KEYS = tuple(c.section for c in CASES)

Runs = dict  # (setup, policy) -> Episode


def make_env(case: Case, setup: str, fidelity: str):
    return gym.make(case.env_id, scenario=case.scenario, driver=case.driver, setup=setup, fidelity=fidelity,
                    sensor_noise=0.0)


def make_policy(name: str, env, case: Case) -> Policy:
    """Passive, or a baseline with the thesis's tuning (tables 3.3) and the case's weighting."""
    if name == "passive":
        return baselines.make("passive", env)
    return baselines.make(name, env, tuning="thesis", weighting=case.weighting)


def run_case(case: Case, fidelity: str) -> Runs:
    """Every policy on both setups."""
    runs = {}
    for setup in SETUPS:
        env = make_env(case, setup, fidelity)
        for name in POLICIES:
            runs[setup, name] = record_episode(env, make_policy(name, env, case))
        env.close()
    return runs


# --- chapter 4.3, fig. 4.4 ------------------------------------------------------------------------------------

def constant_torque_runs(fidelity: str) -> dict[tuple[str, float], dict[str, np.ndarray]]:
    """Hands off on a straight flat road, constant bar torque +-2000 N m from CONSTANT_TORQUE_START_S
    (thesis 4.3, fig. 4.4e/f): the time series of both angles and the yaw rate, per (setup, torque)."""
    out = {}
    for setup in SETUPS:
        for torque in (KC_STEP_NM, -KC_STEP_NM):
            sim = Simulator(preset("large_suv", setup), fidelity, "hands_off")
            sim.reset(Scenario("straight", duration_s=CONSTANT_TORQUE_DURATION_S))
            names = ("time", "steering_wheel_angle", "front_steer_angle", "yaw_rate", "steering_friction_torque")
            trace = []
            while not sim.time_up[0]:
                on = sim.signal("time")[0] >= CONSTANT_TORQUE_START_S - 1e-9
                sim.step(np.array([torque if on else 0.0]))
                trace.append(sim.signals(names)[0].copy())
            out[setup, torque] = dict(zip(names, np.array(trace).T))
    return out
