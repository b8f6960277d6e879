"""The passive car: no bar torque (the reference every score is compared with)."""

from __future__ import annotations

import numpy as np

from baselines.base import Policy


class Passive(Policy):
    name = "passive"

    def torque(self, physical):
        return np.zeros(len(next(iter(physical.values()))))
