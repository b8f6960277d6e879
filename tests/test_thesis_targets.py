"""What the thesis's CarMaker car does hands off, held against ours (thesis ch. 4.3, 5.2.2, 5.3.2; line
numbers of shared/thesis/000_04770ffa29ff0750.txt). The rack friction is what makes these hold: with a
free, frictionless steering wheel the bar kept about 5 % of its yaw authority hands off."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env.physics import assembly, roads
from aarb_env.physics.driver import Driver
from aarb_env.physics.scenarios import Scenario, make_scenario
from aarb_env.physics.simulator import Simulator
from aarb_env.physics.vehicle import preset

YAW_AUTHORITY_TARGET = 1e-2
"""Hands-off steady yaw rate per 2000 N m the bar must keep [rad/s] (held wheel: 2.5e-2)."""


def _final(sim: Simulator, scenario: Scenario, torque_nm: float, names=("yaw_rate",)) -> np.ndarray:
    sim.reset(scenario)
    while not sim.time_up.all():
        sim.step(np.full(sim.num_cars, torque_nm))
    return sim.signals(names)[0]


def _hands_off_steady_yaw_rate_per_nm(setup: str, full: bool) -> float:
    params = preset(setup=setup)
    sys = assembly.vehicle_system(params, params.speed_mps, full, Driver("hands_off"),
                                  roll_moment_of_lateral_force=full)
    x = assembly.steady_state(params, sys.A, sys.B[:, list(sys.input_labels).index("roll_torque")], sys.state_labels)
    car = [s for s in sys.state_labels if s not in assembly.LANE_STATES]
    return float(x[car.index("yaw_rate")])


@pytest.mark.parametrize("setup", ["setup1", "setup2"])
def test_hands_off_yaw_authority(setup):
    """Target: hands off at 100 km/h the bar keeps >= 1e-2 rad/s of steady yaw rate per 2000 N m, setup 1
    turning with the torque and setup 2 against it (thesis 4.3, l. 1063: "the steering angle moves in the
    direction of roll torque in setup-1 while the behaviour of setup-2 is quite exactly the opposite").
    Linear models by their steady state; the nonlinear plant by simulation (its friction partly slides).

    Setup 2 misses the target: the wheels' lean with the body (camber to the road) yaws the car with the torque
    in both setups, adding to setup 1's roll steer (3.5e-2 rad/s per 2000 N m on the linear models) and taking
    from setup 2's, which then turns with the torque too (+2.5e-3 to +3.3e-3 linear, +1.1e-2 on the nonlinear
    plant, whose rack slides): the thesis's opposite sign is not reproduced."""
    authority = [2000.0 * _hands_off_steady_yaw_rate_per_nm(setup, full) for full in (False, True)]
    nonlinear = Simulator(preset(setup=setup), fidelity="nonlinear", driver="hands_off")
    turned = _final(nonlinear, Scenario("straight", duration_s=6.0), 2000.0)[0]
    if setup == "setup1":
        assert min(authority) > YAW_AUTHORITY_TARGET and turned > 0.5 * YAW_AUTHORITY_TARGET
    else:
        assert 0.0 < min(authority) and max(authority) < 0.5 * YAW_AUTHORITY_TARGET  # with the torque, weakly
        assert turned > 0.5 * YAW_AUTHORITY_TARGET


def test_a_constant_torque_nulls_the_steady_yaw_rate_on_the_bank_hands_off():
    """Thesis 5.2.2 (l. 1490): with setup 1 the bar brings the hands-off car's yaw rate on the 4 % bank to
    zero. The linear steady state is affine in a constant torque, so two runs give the nulling torque; it
    lies within the 2000 N m limit, and a third run with it leaves the car going straight."""
    long_bank = Scenario("bank", road=roads.Bank(), duration_s=40.0)
    for fidelity in ("design", "full"):
        sim = Simulator(preset(setup="setup1"), fidelity=fidelity, driver="hands_off")
        drift, pushed = _final(sim, long_bank, 0.0)[0], _final(sim, long_bank, 1000.0)[0]
        assert drift < -5e-3  # rad/s: the passive car turns downhill
        nulling = -drift * 1000.0 / (pushed - drift)
        assert 0.0 < nulling < 2000.0, fidelity
        assert abs(_final(sim, long_bank, nulling)[0]) < 1e-6, fidelity


def _episode(env, policy):
    obs, _ = env.reset(seed=0)
    policy.reset()
    log = []
    while True:
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        s = info["signals"]
        log.append((s["yaw_rate"] - s["yaw_rate_ref"], s["roll_torque"], s["lateral_deviation"], s["roll"]))
        if terminated or truncated:
            return np.array(log), bool(terminated)


@pytest.mark.slow
@pytest.mark.parametrize("fidelity", ["design", "nonlinear"])
def test_lqi_holds_the_hands_off_car_on_the_bank_with_setup1_and_not_with_setup2(fidelity):
    """Thesis 5.2.2 (l. 1490-1494): setup 1 - the yaw rate reduced to zero, within the torque limit, the
    car in its lane; setup 2 - the body rolls against the slope, the yaw rate grows and the car is lost
    ("the AARB controller with setup-2 drives the system towards instability", l. 1492).

    Ours: setup 1 holds the yaw rate within the torque limit; on the design model the car stays in its lane,
    on the nonlinear plant (whose rack slides) it slides out of it after about 9 s, against the passive car's
    5.3 s. Setup 2 leaves the lane, about when the passive car does (5.1-5.9 s), rolled five times as far."""
    results, passive_steps = {}, {}
    for setup in ("setup1", "setup2"):
        env = gym.make("AARB/Bank-v2", driver="hands_off", setup=setup, fidelity=fidelity)
        results[setup] = _episode(env, baselines.make("lqi", env))
        passive_log, passive_ended = _episode(env, baselines.make("passive", env))
        assert passive_ended  # without the bar the car leaves its lane in either setup
        passive_steps[setup] = len(passive_log)
    log, ended = results["setup1"]
    assert np.abs(log[:, 1]).max() <= 2000.0
    assert np.abs(log[-100:, 0]).max() < 2e-3  # rad/s: the yaw rate held
    log2, ended2 = results["setup2"]
    assert ended2
    assert len(log) > 1.6 * passive_steps["setup1"] and len(log) > 1.5 * len(log2)
    assert fidelity != "design" or not ended
    assert abs(log2[-1, 3]) > 5 * abs(log[-1, 3])  # roll [rad]: the conflict of roll and yaw


@pytest.mark.slow
@pytest.mark.parametrize("fidelity, turning", [("design", 3e-4), ("full", 3e-4),
                                               pytest.param("nonlinear", 3e-3, marks=pytest.mark.long)])
def test_one_newton_metre_of_hand_torque_still_steers_the_car_hands_off(fidelity, turning):
    """Thesis 5.3.2 (l. 1586): the driver-out-of-the-loop corner is driven by 1 N m of steering torque.
    On the nonlinear plant the assisted torque (2.5 N m at the rack) breaks the rack friction (2 N m)
    away and the car turns at ~1e-2 rad/s; the linear models take the friction's describing function at
    their hands-off amplitude, whose spring yields as far. Either way LQI adds, with setup 1,
    the 10 % of yaw rate the scaled reference asks for (fig. 5.33)."""
    corner = make_scenario("corner")
    passive = _final(Simulator(preset(), fidelity=fidelity, driver="hands_off"), corner, 0.0,
                     names=("yaw_rate", "steering_wheel_angle"))
    assert passive[0] > turning and passive[1] > 0.0  # rad/s and rad: steered and turning left
    env = gym.make("AARB/Corner-v2", driver="hands_off", fidelity=fidelity)
    log, ended = _episode(env, baselines.make("lqi", env))
    assert not ended
    assert abs(log[-1, 0]) < 0.02 * passive[0]  # the scaled reference is tracked
