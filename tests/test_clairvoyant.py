"""The clairvoyant: the optimum also where exogenous inputs (a side gust, a bank's cross slope) act on the car
with the driver in the loop, without a delay (the path layer then acts within the period) and with one; and the
errors it gives for what it cannot plan for."""

import gymnasium as gym
import numpy as np
import pytest
from test_invariants import replay_perturbed

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env.physics.scenarios import make_scenario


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


def test_the_clairvoyant_names_what_it_cannot_plan_for():
    with pytest.raises(TypeError, match="lqr: expected an AARB env or a DesignSpec, got TimeLimit"):
        baselines.make("lqr", gym.make("CartPole-v1"))
    env = gym.make("AARB/Bump-v2")
    with pytest.raises(TypeError, match="clairvoyant: needs an AARB env \\(its oracle hook\\), got DesignSpec"):
        baselines.make("clairvoyant", env.unwrapped.design_spec)  # a design spec has no road to know
    policy = baselines.make("clairvoyant", env)
    obs = np.zeros((2, len(policy.observation_names)), dtype=np.float32)
    with pytest.raises(ValueError, match="clairvoyant: got 2 observations for a fleet of 1 cars"):
        policy.predict(obs)


@pytest.mark.parametrize("scenario, low, high", [("corner", 2.0, 3.5),
                                                  pytest.param("corner_entry", 10.0, 20.0, marks=pytest.mark.long)])
def test_both_corners_discriminate_in_the_loop(scenario, low, high):
    # passive / floor of the penalised cost, design model, setup 1, in the loop: with camber to the road the bar
    # can steer the car through the body's lean, and the thesis's corner (a 55 m clothoid) rises above the
    # protocol's 1.3 cut-off (2.78; it sat at 1.29 with camber to the body), the same arc entered over 10 m far
    # above it (14.6; 3.49 before)
    from aarb_env.envs.metrics import run_episode

    costs = {}
    for name in ("passive", "clairvoyant"):
        env = gym.make("AARB/Corner-v2", scenario=scenario, fidelity="design", driver="in_loop", preview_s=1.0,
                       sensor_noise=0.002)
        costs[name] = run_episode(env, baselines.make(name, env.unwrapped), seed=0)["penalised_cost"]
    assert low < costs["passive"] / costs["clairvoyant"] < high
