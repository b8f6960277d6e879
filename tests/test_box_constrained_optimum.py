"""The clairvoyant's torque-limited optimum (aarb_env.optimal.lq.box_constrained_optimum, L-BFGS-B with adjoint
gradients) against an independent solve of the same programme: the episode stacked into one bounded linear least
squares problem, solved by scipy.optimize.lsq_linear (bounded-variable least squares, exact for this size)."""

import numpy as np
import pytest
import scipy.optimize

from aarb_env.optimal.lq import box_constrained_optimum, riccati_backward


def programme(seed: int, steps: int = 60, states: int = 6, terms: int = 3):
    """A random stable episode: xi[k+1] = A xi[k] + B u[k] + f[k], errors e[k] = H xi[k] + G u[k] + h[k]; u of
    the order of the bar torque (1e3 N m), as the env's is."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(states, states))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    B = 1e-3 * rng.normal(size=(states, 1))
    f = rng.normal(size=(steps + 1, states))
    H = rng.normal(size=(terms, states))
    G = 1e-3 * rng.normal(size=(terms, 1))
    h = rng.normal(size=(steps, terms))
    W = np.diag(rng.uniform(0.5, 2.0, terms))
    return A, B, f, H, G, h, W


def stacked(A, B, f, H, G, h):
    """(M, e0) with the errors of every step e = M u + e0, built by simulating unit impulses of u."""
    steps, terms = h.shape

    def errors(u):
        xi, out = np.zeros(A.shape[0]), np.empty((steps, terms))
        for k in range(steps):
            out[k] = H @ xi + G[:, 0] * u[k] + h[k]
            xi = A @ xi + B[:, 0] * u[k] + f[k]
        return out.ravel()

    e0 = errors(np.zeros(steps))
    M = np.stack([errors(np.eye(steps)[j]) - e0 for j in range(steps)], axis=1)
    return M, e0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_torque_limited_optimum_is_the_bounded_least_squares_solution(seed):
    A, B, f, H, G, h, W = problem = programme(seed)
    gains, feeds, free_cost = riccati_backward(*problem)
    xi, free = np.zeros(A.shape[0]), np.empty(len(h))
    for k in range(len(h)):
        free[k] = -(gains[k] @ xi)[0] - feeds[k]
        xi = A @ xi + B[:, 0] * free[k] + f[k]
    limit = 0.4 * np.max(np.abs(free))  # the limit binds on part of the episode

    u, cost = box_constrained_optimum(*problem, limit, start=np.clip(free, -limit, limit))

    M, e0 = stacked(A, B, f, H, G, h)
    root_w = np.tile(np.sqrt(np.diag(W)), len(h))
    exact = scipy.optimize.lsq_linear(root_w[:, None] * M, -root_w * e0, bounds=(-limit, limit),
                                      method="bvls", tol=1e-14)
    exact_cost = float(np.sum((root_w * (M @ exact.x + e0)) ** 2))
    assert np.sum(np.abs(exact.x) >= limit * (1 - 1e-9)) >= 3  # the bounds are active, not a free optimum
    assert exact_cost > free_cost * (1 + 1e-3)
    assert cost == pytest.approx(exact_cost, rel=1e-9)
    assert float(np.sum((root_w * (M @ u + e0)) ** 2)) == pytest.approx(cost, rel=1e-10)  # the cost is u's own
    np.testing.assert_allclose(u, exact.x, atol=1e-3 * limit)
    assert np.all(np.abs(u) <= limit)
