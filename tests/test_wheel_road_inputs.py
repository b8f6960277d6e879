"""aarb_env.physics.roads.wheel_road's checks of its inputs: each bad one is named with what is allowed."""

import numpy as np
import pytest

from aarb_env.physics import roads

BUMP = roads.Bump(height_m=0.03, length_m=1.0, position_m=10.0, side="left")


@pytest.mark.parametrize("kwargs, message", [
    (dict(x_front_m=np.zeros((3, 2))), r"^x_front_m must have shape \(n,\), got \(3, 2\)$"),
    (dict(wheelbase_m=0.0), r"^wheel_road\.wheelbase_m = 0\.0 is out of range; allowed \(0\.0, 10\.0\]$"),
    (dict(wheelbase_m=12.0), r"^wheel_road\.wheelbase_m = 12\.0 is out of range; allowed \(0\.0, 10\.0\]$"),
    (dict(track_m=6.0), r"^wheel_road\.track_m = 6\.0 is out of range; allowed \(0\.0, 5\.0\]$"),
    (dict(speed_mps=-1.0), r"^speed_mps must be finite, >= 0, a scalar or shape \(4,\)$"),
    (dict(speed_mps=np.ones(3)), r"^speed_mps must be finite, >= 0, a scalar or shape \(4,\)$"),
    (dict(speed_mps=np.ones((4, 1))), r"^speed_mps must be finite, >= 0, a scalar or shape \(4,\)$"),
    (dict(speed_mps=np.array([1.0, np.nan, 1.0, 1.0])), r"^speed_mps must be finite, >= 0, a scalar or shape \(4,\)$"),
])
def test_a_bad_input_is_named_with_what_is_allowed(kwargs, message):
    args = dict(x_front_m=np.linspace(0.0, 12.0, 4), speed_mps=25.0, wheelbase_m=2.7, track_m=1.6) | kwargs
    with pytest.raises(ValueError, match=message):
        roads.wheel_road(BUMP, **args)


def test_a_car_at_standstill_sees_the_road_without_a_rate():
    heights, rates = roads.wheel_road(BUMP, np.array([10.2, 10.5]), np.array([0.0, 0.5]), 2.7, 1.6)
    assert heights[0, 0] > 0 and np.all(rates[0] == 0.0) and rates[1, 0] != 0.0


def test_the_road_is_computed_in_double_precision_whatever_the_positions_dtype():
    """Positions in single precision (as an agent's float32 arrays would give) are read as the same numbers in
    double precision: the heights, rates and the bank's lateral gravity do not lose digits."""
    x32 = np.linspace(9.0, 11.5, 40, dtype=np.float32)
    heights, rates = roads.wheel_road(BUMP, x32, 25.0, 2.7, 1.6)
    heights64, rates64 = roads.wheel_road(BUMP, x32.astype(np.float64), 25.0, 2.7, 1.6)
    assert heights.dtype == rates.dtype == np.float64
    np.testing.assert_array_equal(heights, heights64)
    np.testing.assert_array_equal(rates, rates64)
    np.testing.assert_array_equal(roads.lateral_gravity(heights.astype(np.float32), 1.6),
                                  roads.lateral_gravity(heights.astype(np.float32).astype(np.float64), 1.6))
    assert roads.lateral_gravity(heights.astype(np.float32), 1.6).dtype == np.float64
