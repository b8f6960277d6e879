"""The reward's validation and bounds (aarb_env.episode.rewards): bad weights named with what is allowed, and the torque
terms' bounds behind r_min, the worst step reward."""

import math

import pytest

from aarb_env.episode.rewards import PRESETS, TERM_BOUNDS, TERMS, CostModel, make_weights


@pytest.mark.parametrize("reward, message", [
    ([("roll", 1.0)], "reward must be a preset name " + repr(list(PRESETS)).replace("[", r"\[").replace("]", r"\]")
     + r" or a non-empty dict of weights, got \[\('roll', 1.0\)\]"),
    ({}, r"or a non-empty dict of weights, got \{\}"),
    ({"rol": 1.0}, r"unknown reward term 'rol'; allowed: \['" + "', '".join(TERMS) + r"'\]"),
    ({"roll": math.nan}, r"reward weight 'roll' = nan; allowed: a finite number >= 0"),
    ({"roll": math.inf}, r"reward weight 'roll' = inf; allowed: a finite number >= 0"),
    ({"roll": -0.5}, r"reward weight 'roll' = -0.5; allowed: a finite number >= 0"),
    ({"roll": "1"}, r"reward weight 'roll' = '1'; allowed: a finite number >= 0"),
])
def test_bad_reward_weights_are_named_with_what_is_allowed(reward, message):
    with pytest.raises(ValueError, match=message):
        make_weights(reward)


def test_good_weights_come_back_as_floats():
    assert make_weights({"roll": 1, "roll_torque": 0.0}) == {"roll": 1.0, "roll_torque": 0.0}


@pytest.mark.parametrize("max_torque_nm", [500.0, 2000.0])
def test_the_torque_terms_bounds_scale_with_the_torque_limit(max_torque_nm):
    """r_min prices the bar torque at its limit and the torque rate at two full swings of it per control period."""
    dt = 0.01
    model = CostModel({"roll_torque": 1.0, "roll_torque_rate": 0.5}, dt=dt, max_torque_nm=max_torque_nm, gamma=0.99)
    torque = TERM_BOUNDS["roll_torque"] * max_torque_nm / TERMS["roll_torque"].scale
    rate = TERM_BOUNDS["roll_torque_rate"] * max_torque_nm / dt / TERMS["roll_torque_rate"].scale
    assert model.r_min == pytest.approx(-dt * (torque ** 2 + 0.5 * rate ** 2), rel=1e-12)
