"""What the scalar and the vector env show of their fleet: the observation map, the control period, the
controller contract (``design_spec``) and the clairvoyant's oracle hook (``oracle``)."""

from __future__ import annotations

import numpy as np

from aarb_env.envs.design import DesignSpec, design_spec
from aarb_env.optimal.oracle import Oracle


class FleetViews:
    """Mixed into an env that holds ``self.fleet``."""

    _oracle: Oracle | None = None

    @property
    def observation_names(self) -> tuple[str, ...]:
        return self.fleet.observation_names

    @property
    def observation_scales(self) -> np.ndarray:
        """Nominal scale of each observation entry in its SI unit: physical value = obs * scale."""
        return self.fleet.observation_scales.copy()

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return self.fleet.dt

    @property
    def design_spec(self) -> DesignSpec:
        """What a controller of these cars is designed from (``aarb_env.envs.design``)."""
        return design_spec(self.fleet)

    @property
    def oracle(self) -> Oracle:
        """The clairvoyant's hook: each car's whole episode and exact state (``aarb_env.optimal.oracle``)."""
        if self._oracle is None:
            self._oracle = Oracle(self.fleet)
        return self._oracle


class FleetView(FleetViews):
    """The views of a bare fleet (one part of a training VecEnv), so that a controller or the clairvoyant can
    be designed on it as on an env (``baselines.make(name, FleetView(fleet))``)."""

    def __init__(self, fleet):
        self.fleet = fleet

    @property
    def unwrapped(self) -> FleetView:
        return self
