"""The clairvoyant stays the optimum where exogenous inputs (a side gust, a bank's cross slope) act on the car,
with the driver in the loop and no delay (the path layer then acts within the period) and with one."""

import numpy as np
import pytest

from aarb_env.scenarios import make_scenario
from test_invariants import replay_perturbed


@pytest.mark.invariant
@pytest.mark.parametrize("kind", ["gust", "bank"])
@pytest.mark.parametrize("delay_s", [0.0, 0.2])
def test_the_clairvoyant_is_optimal_under_exogenous_inputs_in_the_loop(kind, delay_s):
    scenario = make_scenario(kind)
    kwargs = dict(scenario=kind, driver="in_loop", driver_delay_s=delay_s, normalize=False, info_signals=True)
    best, policy, actions, costs = replay_perturbed(kwargs, scenario, seed=3)
    assert np.abs(actions).max() > 1e-3
    assert costs[0] == pytest.approx(best, rel=1e-9) and policy.predicted_cost(0) == pytest.approx(best, rel=1e-6)
    assert np.all(costs[1:] > best * (1 + 1e-6)), (best, costs)
