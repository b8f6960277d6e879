"""The lane-keeping driver: pure-pursuit preview geometry (Coulter 1992), the steady-state one-track model
that turns curvature into steer (Gillespie 1992, eqs. 6-14 to 6-16), and the reaction delay line."""

import math

import control
import numpy as np
import pytest

from aarb_env.physics.driver import Driver, make_driver
from aarb_env.physics.plant import reduced_model
from aarb_env.physics.scenarios import Curve, Scenario
from aarb_env.physics.simulator import Simulator
from aarb_env.physics.vehicle import preset

SPEED = 100.0 / 3.6
UNDERSTEER = (2000.0 / 2.9853) * (1.5701 / (2 * 46440.0) - 1.4152 / (2 * 107530.0))
"""K_us = (m / L) (b / (2 C_f) - a / (2 C_r)) of the sedan [rad/(m/s^2)], by hand (Gillespie eq. 6-15): 6.917e-3."""
CURVATURE_TO_ANGLE = 16.0 * (2.9853 + UNDERSTEER * SPEED**2)
"""Steering-wheel angle per lane curvature [rad m] at 100 km/h: i_s (L + K_us V^2) = 16 (2.9853 + 5.3369) = 133.16."""


def _pure_pursuit_curvature(deviation_m: float, heading_rad: float, lookahead_m: float) -> float:
    """Exact curvature [1/m] of the arc tangent to the car's heading that reaches the lane centre
    ``lookahead_m`` further along a straight lane (Coulter 1992: kappa = 2 y / l^2 with the goal point
    (x, y) in the car's frame and l^2 = x^2 + y^2)."""
    dx, dy = lookahead_m, -deviation_m  # goal point from the car, lane axes
    x = dx * math.cos(heading_rad) + dy * math.sin(heading_rad)
    y = -dx * math.sin(heading_rad) + dy * math.cos(heading_rad)
    return 2.0 * y / (x * x + y * y)


def test_default_preview_time_grows_with_the_delay():
    assert Driver(reaction_delay_s=0.2).preview_time_s == pytest.approx(0.8)
    assert Driver(reaction_delay_s=0.5).preview_time_s == pytest.approx(1.25)
    assert Driver(reaction_delay_s=0.2).preview_distance_m(SPEED) == pytest.approx(0.8 * SPEED)


@pytest.mark.parametrize("deviation_m, heading_rad", [(0.05, 0.0), (0.0, 0.002), (-0.1, 0.003), (0.2, -0.004)])
def test_target_angle_is_pure_pursuit_through_the_steady_state_one_track_model(deviation_m, heading_rad):
    """On a straight lane the target is the pure-pursuit arc's curvature times i_s (L + K_us V^2); the
    module's -2 (y + L_p psi) / L_p^2 is that arc's curvature for small errors (within 1 %)."""
    params = preset()
    driver = Driver(reaction_delay_s=0.2)
    lookahead = 0.8 * SPEED
    target = driver.target_angle(params, SPEED, deviation_m, heading_rad, 0.0)
    expected = CURVATURE_TO_ANGLE * _pure_pursuit_curvature(deviation_m, heading_rad, lookahead)
    assert target == pytest.approx(expected, rel=1e-2)
    assert np.sign(target) == -np.sign(deviation_m + lookahead * heading_rad)  # left of the lane: steer right


def test_curvature_term_steers_the_design_car_round_the_lane():
    """With the car on the lane centre the target is i_s (L + K_us V^2) kappa; the design plant's steady
    yaw rate per front road-wheel angle is V / (L + K_us V^2) (Gillespie eq. 6-16), so that target steers
    the car round the lane at yaw rate V kappa."""
    params = preset()
    kappa = 1.0 / 500.0
    target = Driver().target_angle(params, SPEED, 0.0, 0.0, kappa)
    assert target == pytest.approx(CURVATURE_TO_ANGLE * kappa, rel=1e-9)
    assert CURVATURE_TO_ANGLE == pytest.approx(133.16, abs=0.01)
    plant = reduced_model(params, SPEED)
    yaw = plant.output_labels.index("yaw_rate")
    front = [plant.input_labels.index("steer_fl"), plant.input_labels.index("steer_fr")]
    gain = sum(control.dcgain(plant[yaw, i]) for i in front)  # [1/s] per rad on both front wheels
    assert gain == pytest.approx(SPEED / (2.9853 + UNDERSTEER * SPEED**2), rel=1e-6)
    assert gain * target / params.steering.ratio == pytest.approx(SPEED * kappa, rel=1e-6)


def _drive(delay_s: float, radius_m: float = 1000.0):
    """The passive design car with the driver in the loop on a lane that steps from straight to an arc
    (a 1 cm clothoid) 40 m on; the signals at every control step."""
    driver = Driver(reaction_delay_s=delay_s, preview_time_s=0.8)
    sim = Simulator(preset(), fidelity="design", driver=driver)
    sim.reset(Scenario("arc", curve=Curve(radius_m=radius_m, start_m=40.0, ramp_m=0.01), duration_s=4.0))
    names = ("steering_wheel_torque", "steering_wheel_angle", "steering_wheel_rate", "lateral_deviation", "heading")
    log = []
    while not sim.time_up.all():
        log.append(sim.signals(names)[0])
        sim.step(np.zeros(1))
    return driver, sim.dt, {name: column for name, column in zip(names, np.array(log).T)}


@pytest.mark.parametrize("delay_s", [0.1, 0.2, 0.5])
def test_a_target_issued_at_step_k_acts_at_step_k_plus_the_delay(delay_s):
    """The arm pulls towards the target the path layer issued delay / dt control steps earlier:
    T_hand[k] = k_arm (target[k - d] - delta_sw[k]) - c_arm omega_sw[k], with target[j] recomputed from the
    lane states logged at step j (the module's preview law with the arc's curvature ahead). The first pull
    comes d steps after the undelayed driver's, on a car still at rest: k_arm * 133.16 rad m / 1000 m."""
    driver, dt, late = _drive(delay_s)
    _, _, prompt = _drive(0.0)
    d = round(delay_s / dt)
    first = int(np.flatnonzero(late["steering_wheel_torque"])[0])
    assert int(np.flatnonzero(prompt["steering_wheel_torque"])[0]) == first - d
    assert late["steering_wheel_torque"][first] == pytest.approx(1000.0 * CURVATURE_TO_ANGLE / 1000.0, rel=1e-9)
    assert np.all(late["steering_wheel_torque"][:first] == 0.0)
    lookahead, kappa = driver.preview_distance_m(SPEED), 1.0 / 1000.0
    issued = CURVATURE_TO_ANGLE * (kappa - 2.0 * (late["lateral_deviation"] + lookahead * late["heading"])
                                   / lookahead**2)
    k = np.arange(first, len(issued))
    hand = (driver.arm_stiffness_nm_per_rad * (issued[k - d] - late["steering_wheel_angle"][k])
            - driver.arm_damping_nms_per_rad * late["steering_wheel_rate"][k])
    np.testing.assert_allclose(late["steering_wheel_torque"][k], hand, rtol=1e-9, atol=1e-9)
    assert np.ptp(late["lateral_deviation"]) > 1e-3  # the car did move: the check is not on a resting car


def test_bad_driver_options_name_the_field():
    with pytest.raises(ValueError, match=r"Driver\.reaction_delay_s"):
        Driver(reaction_delay_s=-0.1)
    with pytest.raises(ValueError, match=r"unknown driver mode 'sleepy'.*hands_off"):
        make_driver("sleepy")
