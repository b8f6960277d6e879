"""The public seams: controllers are designed from a DesignSpec, the clairvoyant reads the oracle hook, and a
simulator's episode is the linear system it steps."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.envs.design import DesignSpec
from aarb_env.physics import plant
from aarb_env.physics.scenarios import make_scenario
from aarb_env.physics.simulator import Episode, Simulator
from aarb_env.physics.steppers import LinearTransition
from aarb_env.physics.vehicle import preset
from baselines.clairvoyant import Clairvoyant
from baselines.lqr import LQR


def test_a_controller_built_from_the_spec_alone_equals_one_built_from_the_env():
    env = gym.make("AARB/Bank-v2", speed_kmh=80.0)
    spec = env.unwrapped.design_spec
    assert isinstance(spec, DesignSpec) and spec.params.speed_mps == pytest.approx(80.0 / 3.6)
    assert spec.max_torque_nm == spec.params.actuator.max_roll_torque_nm and spec.dt == 0.01
    np.testing.assert_array_equal(LQR(spec).gain, LQR(env).gain)
    A, B = spec.design_model()
    reduced = plant.reduced_model(spec.params, spec.params.speed_mps)
    np.testing.assert_array_equal(A, reduced.A)
    np.testing.assert_array_equal(B[:, 0], reduced.B[:, list(reduced.input_labels).index("roll_torque")])


def test_the_spec_is_a_copy_a_controller_cannot_change_the_env_through():
    env = gym.make("AARB/Bump-v2").unwrapped
    spec = env.design_spec
    spec.observation_scales[:] = 0.0
    assert np.all(env.observation_scales > 0)
    with pytest.raises(TypeError, match="expected an AARB env or a DesignSpec"):
        LQR(object())


def test_the_clairvoyant_needs_the_oracle_hook():
    env = gym.make("AARB/Bump-v2")
    with pytest.raises(TypeError, match="oracle"):
        Clairvoyant(env.unwrapped.design_spec)
    obs, _ = env.reset(seed=0)
    oracle = env.unwrapped.oracle
    assert oracle.scenario(0).name == "bump" and oracle.step_index(0) == 0
    env.step(np.zeros(1, dtype=np.float32))
    assert oracle.step_index(0) == 1


@pytest.mark.parametrize("fidelity", ["design", "full"])
def test_a_linear_episode_is_the_system_the_simulator_steps(fidelity):
    """z[k+1] = Phi z[k] + Gamma [torque, target] + forcing[k], hands off (target 0), against the stepper."""
    sim = Simulator(preset(), fidelity=fidelity, driver="hands_off")
    sim.reset(make_scenario("bump"))
    episode = sim.episode(0)
    assert isinstance(episode, Episode) and isinstance(episode.linear, LinearTransition)
    assert episode.num_steps == 600 and episode.linear.forcing.shape == (601, len(sim.state_names))
    rng = np.random.default_rng(1)
    z = np.zeros(len(sim.state_names))
    for k in range(200):
        torque = float(rng.uniform(-1000.0, 1000.0))
        z = episode.linear.Phi @ z + episode.linear.Gamma @ np.array([torque, 0.0]) + episode.linear.forcing[k]
        sim.step(np.array([torque]))
    np.testing.assert_allclose(sim.state[0], z, rtol=1e-12, atol=1e-15)


def test_the_nonlinear_episode_has_no_linear_transition():
    sim = Simulator(preset(), fidelity="nonlinear", driver="hands_off")
    sim.reset(make_scenario("bump"))
    assert sim.episode(0).linear is None
    with pytest.raises(ValueError, match="nonlinear fidelity's"):
        Simulator(preset(), fidelity="full").transition(np.zeros((1, 1)), np.zeros(1), np.zeros(1), np.zeros(1),
                                                       np.zeros(1, dtype=int))
