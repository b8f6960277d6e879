"""The one interface shared by classical controllers and learned agents, and what every design reads
from the env: its design (reduced) model, its reward weights, its observation map.

``predict(obs, state=None, episode_start=None, deterministic=True) -> (action, state)`` is the
stable-baselines3 signature; ``obs`` is one observation (d,) or a batch (N, d); the action is the
normalised bar torque in [-1, 1] (saturating as the env does).
"""

from __future__ import annotations

import numpy as np

from aarb_env import plant as plant_models
from aarb_env.fleet import Fleet


class Policy:
    """Base class: a controller that maps the env's observation to its action."""

    name = "policy"

    def __init__(self, env):
        self.env = env.unwrapped if hasattr(env, "unwrapped") else env
        fleet: Fleet = self.env.fleet
        self.fleet = fleet
        self.config = fleet.config
        self.params = fleet.params
        self.dt = fleet.dt
        self.max_torque_nm = float(fleet.max_torque[0])
        self.observation_names = tuple(fleet.observation_names)
        self.observation_scales = np.asarray(fleet.observation_scales, dtype=float)

    def reset(self) -> None:
        """Forget any internal state (call at the start of an episode)."""

    def torque(self, physical: dict[str, np.ndarray]) -> np.ndarray:
        """The commanded bar torque [N m], shape (N,), from physical observation values by name."""
        raise NotImplementedError

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        if batch.shape[1] != len(self.observation_names):
            raise ValueError(f"{self.name}: observation has {batch.shape[1]} entries, the env's "
                             f"observation_names have {len(self.observation_names)}")
        if episode_start is not None and np.any(episode_start):
            self.reset()
        physical = batch * self.observation_scales
        values = {name: physical[:, i] for i, name in enumerate(self.observation_names)}
        action = np.clip(self.torque(values) / self.max_torque_nm, -1.0, 1.0).astype(np.float32)[:, None]
        return (action[0] if single else action), state

    def require(self, names: tuple[str, ...]) -> None:
        """Fail clearly when the env's observation lacks what this controller reads."""
        missing = [n for n in names if n not in self.observation_names]
        if missing:
            raise ValueError(f"{self.name} needs the observation entries {missing}; the env observes "
                             f"{list(self.observation_names)} (pass observation=... with them)")


def design_model(policy: Policy):
    """The env's design model: the reduced roll-yaw plant (thesis eq. 2.44) at the env's speed, with the
    steer inputs held at zero (the design model knows no steering system). (A, B_torque) in SI."""
    sys = plant_models.reduced_model(policy.params, policy.params.speed_mps)
    return sys.A, sys.B[:, [sys.input_labels.index("roll_torque")]]


def with_lane(A: np.ndarray, B: np.ndarray, speed_mps: float) -> tuple[np.ndarray, np.ndarray]:
    """The design model with the lane states [lateral_deviation, heading] appended:
    d(lateral_deviation)/dt = v_y + V heading, d(heading)/dt = yaw_rate (straight lane)."""
    n = A.shape[0]
    states = plant_models.REDUCED_STATES
    A2 = np.zeros((n + 2, n + 2))
    A2[:n, :n] = A
    A2[n, states.index("v_y")] = 1.0
    A2[n, n + 1] = speed_mps
    A2[n + 1, states.index("yaw_rate")] = 1.0
    return A2, np.vstack([B, np.zeros((2, B.shape[1]))])
