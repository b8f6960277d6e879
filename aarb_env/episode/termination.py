"""When an episode ends early: the car is about to roll over or has left its lane, or its state diverged
(``aarb_env.physics.simulator.DIVERGENCE_BOUND``)."""

from __future__ import annotations

import numpy as np

ROLL_LIMIT_RAD = np.deg2rad(10.0)
"""Body roll beyond which an episode ends (rollover risk) [rad]; an assumption of the benchmark."""
LANE_LIMIT_M = 1.5
"""Lateral deviation from the lane centre beyond which an episode ends (lane departure) [m]; an assumption
of the benchmark."""
SIGNALS = ("roll", "lateral_deviation")
"""The simulator signals the check reads."""


def terminated(roll_rad: np.ndarray, lateral_deviation_m: np.ndarray, diverged: np.ndarray) -> np.ndarray:
    """True where an episode ends early, per car."""
    return diverged | (np.abs(roll_rad) > ROLL_LIMIT_RAD) | (np.abs(lateral_deviation_m) > LANE_LIMIT_M)
