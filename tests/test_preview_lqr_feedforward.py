"""Preview LQR's road feedforward against the infinite-horizon series it truncates and holds."""

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the IDs)
from baselines.preview_lqr import PreviewLQR


@pytest.mark.parametrize("env_id", ["AARB/Bump-v0", "AARB/DoubleBump-v0"])
def test_a_road_held_level_for_ever_gets_the_infinite_horizon_feedforward(env_id):
    """Summed over the horizon and its held tail, the road coefficients price a road height kept for ever:
    (R + B'PB)^-1 B' (I - A_c')^-1 P E_heights, the sum of the geometric series of the preview gains (the chord
    rates' -z[j]/dt and +z[j+1]/dt cancel on a level road)."""
    policy = PreviewLQR(gym.make(env_id, preview_s=1.0))
    A, B, E, P, K = policy.A, policy.B, policy.E, policy.P, policy.gain
    Ac = A - B @ K
    series = np.linalg.solve(policy.R + B.T @ P @ B, B.T @ np.linalg.solve(np.eye(len(A)) - Ac.T, P @ E[:, :4]))
    coefficients = policy._road_coefficients()
    assert coefficients.shape == (4, policy.horizon + 1)
    np.testing.assert_allclose(coefficients.sum(axis=1), series[0], rtol=1e-9, atol=1e-12 * np.abs(series).max())
