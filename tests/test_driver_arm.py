"""The driver's arm layer and its construction (aarb_env.physics.driver): the hand torque on the wheel, \
the overrides of a
driver named by its mode, the range of each gain."""

import numpy as np
import pytest

from aarb_env.physics.driver import DRIVER_MODES, Driver, make_driver
from aarb_env.physics.linear import Signals

SIG = Signals(("angle", "rate"), ("target", "prescribed"))


def test_in_the_loop_the_hand_torque_is_the_arm_impedance_plus_the_prescribed_torque():
    """T_hand = k_arm (target - angle) - c_arm omega + T_prescribed (Pick and Cole 2008's arm; the scenario's
    torque adds with its own sign)."""
    driver = Driver("in_loop", arm_stiffness_nm_per_rad=800.0, arm_damping_nms_per_rad=2.5)
    hand = driver.hand_torque(SIG("target"), SIG("angle"), SIG("rate"), SIG("prescribed"))
    np.testing.assert_array_equal(hand.X, [[-800.0, -2.5]])
    np.testing.assert_array_equal(hand.U, [[800.0, 1.0]])


def test_hands_off_the_hand_torque_is_the_prescribed_torque_alone():
    hand = Driver("hands_off").hand_torque(SIG("target"), SIG("angle"), SIG("rate"), SIG("prescribed"))
    np.testing.assert_array_equal(hand.X, [[0.0, 0.0]])
    np.testing.assert_array_equal(hand.U, [[0.0, 1.0]])


def test_a_driver_named_by_its_mode_takes_the_overrides():
    driver = make_driver("in_loop", reaction_delay_s=0.5, arm_stiffness_nm_per_rad=600.0)
    assert (driver.mode, driver.reaction_delay_s, driver.arm_stiffness_nm_per_rad) == ("in_loop", 0.5, 600.0)
    assert driver.preview_time_s == pytest.approx(0.5 + 1.5 * 0.5)


def test_an_unknown_mode_is_named_with_the_allowed_ones():
    message = rf"unknown driver mode 'asleep'; allowed: \{list(DRIVER_MODES)}".replace("]", r"\]")
    with pytest.raises(ValueError, match=message):
        Driver("asleep")


RANGES = [  # field, low, high, low end allowed (Driver.__post_init__)
    ("reaction_delay_s", 0.0, 2.0, True), ("preview_time_s", 0.0, 10.0, False),
    ("arm_stiffness_nm_per_rad", 0.0, 1e5, False), ("effective_steering_rate_rad_per_s", 0.0, 10.0, True),
    ("arm_damping_nms_per_rad", 0.0, 1e3, True),
]


@pytest.mark.parametrize("name, low, high, low_allowed", RANGES)
def test_each_gain_is_checked_against_its_range_by_name(name, low, high, low_allowed):
    bracket = "[" if low_allowed else "("
    for value in (high * 1.01, -1e-3) + (() if low_allowed else (low,)):
        with pytest.raises(ValueError, match=rf"^Driver\.{name} = {value!r} is out of range; allowed "
                                             rf"\{bracket}{low}, {high}\]$"):
            Driver("in_loop", **{name: value})
    for value in (high,) + ((low,) if low_allowed else ()):
        assert getattr(Driver("in_loop", **{name: value}), name) == value
