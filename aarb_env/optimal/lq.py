"""The clairvoyant floor: finite-horizon LQ control with the whole episode's disturbance known in advance.

On the linear fidelities one car's episode is a linear discrete system (``Simulator.episode``): the
plant, steering system, driver arm and lane, with the driver's delayed target as a shift register and
the previous torque as a state (for the torque-rate term):

    xi = [z, driver_buffer, previous_torque],   xi[k+1] = A xi[k] + B u[k] + f[k]

and the env's cost of step k is a quadratic in (xi[k], u[k]) with known affine terms (road, wind,
reference). Dynamic programming backwards over the episode (a Riccati recursion with feed-forward)
gives u[k] = -K[k] xi[k] - kff[k], the minimum of the env's own cost over all torque sequences: no
policy, causal or not, does better on that episode.

Where that law would exceed the torque limit, the episode is solved again as the box-constrained
quadratic programme it then is (L-BFGS-B on the torque sequence, gradients by the adjoint recursion),
and the optimal torque sequence is played open loop (the episode is deterministic). The floor then
holds with the limit too. Episode ends (lane departure, rollover) are not part of the programme.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from aarb_env.episode.rewards import TERMS


class EpisodeLQ:
    """The optimal torque law for one car's current episode of ``fleet`` (solved at construction).
    ``constrained=False``: the feedback law only, never the box-constrained sequence (an imitation's teacher
    needs a law of the state everywhere; its torque is then clipped at the limit by the caller)."""

    def __init__(self, fleet, car: int = 0, planner=None, constrained: bool = True):
        sim = planner if planner is not None else fleet.sim
        e = sim.episode(car)
        self.num_steps = e.num_steps
        n = e.linear.Phi.shape[0]
        d = e.delay_steps if e.driver_in_loop else 0
        g, c = e.driver_gain, e.driver_curvature_gain
        m = n + d + 1
        self.n, self.d, self.m = n, d, m
        Phi, Gamma = e.linear.Phi, e.linear.Gamma

        # --- transition xi[k+1] = A xi[k] + B u[k] + f[k] ---
        A = np.zeros((m, m))
        B = np.zeros((m, 1))
        A[:n, :n] = Phi
        B[:n, 0] = Gamma[:, 0]
        if d > 0:
            A[:n, n] = Gamma[:, 1]  # the oldest pending target is applied now
            A[n:n + d - 1, n + 1:n + d] = np.eye(d - 1)  # the buffer shifts
            A[n + d - 1, :n] = g  # the newest target joins
        elif e.driver_in_loop:
            A[:n, :n] += np.outer(Gamma[:, 1], g)  # no delay: the target acts at once
        B[m - 1, 0] = 1.0  # previous torque
        K_steps = self.num_steps
        kappa = e.curvature_ahead
        f = np.zeros((K_steps + 1, m))
        f[:, :n] = e.linear.forcing
        if d > 0:
            f[:, n + d - 1] = c * kappa
        elif e.driver_in_loop:
            f[:, :n] += np.outer(kappa, Gamma[:, 1] * c)

        # --- step cost: s[k] = H xi[k] + G u[k] + h[k] per term, cost = dt * sum w/n^2 s^2 ---
        M = e.output_map  # outputs = M @ [z, torque, target, exogenous]
        m_z, m_u, m_a, m_w = M[:, :n], M[:, n], M[:, n + 1], M[:, n + 2:]
        L = np.zeros((M.shape[0], m))  # outputs after the step, from xi[k+1]
        L[:, :n] = m_z + (np.outer(m_a, g) if (d == 0 and e.driver_in_loop) else 0.0)
        if d > 0:
            L[:, n] = m_a
        out_const = e.exogenous @ m_w.T  # (K+1, outputs), at the time of the outputs
        if d == 0 and e.driver_in_loop:
            out_const += np.outer(kappa, m_a * c)
        index = {name: i for i, name in enumerate(sim.output_names)}
        rows_H, rows_G, rows_h, weights = [], [], [], []
        for name, weight, scale in zip(fleet.cost.names, fleet.cost.weights, fleet.cost.scales):
            weights.append(fleet.dt * weight / scale ** 2)
            if name == "roll_torque":
                H_i, G_i, h_i = np.zeros(m), 1.0, np.zeros(K_steps)
            elif name == "roll_torque_rate":
                H_i, G_i, h_i = -np.eye(m)[m - 1] / fleet.dt, 1.0 / fleet.dt, np.zeros(K_steps)
            else:
                row = index["yaw_rate" if name == "yaw_rate_error" else TERMS[name].signal]
                H_i = L[row] @ A
                G_i = float(L[row] @ B[:, 0] + m_u[row])
                h_i = f[:K_steps] @ L[row] + out_const[1:K_steps + 1, row]
                if name == "yaw_rate_error":
                    h_i = h_i - e.yaw_rate_ref[1:K_steps + 1]
            rows_H.append(H_i)
            rows_G.append(G_i)
            rows_h.append(h_i)
        H, G, W = np.array(rows_H), np.array(rows_G)[:, None], np.diag(weights)
        h = np.array(rows_h).T  # (K, terms)
        self._solve(A, B, f, H, G, h, W)
        self.max_torque_nm = float(fleet.max_torque[car])
        self.open_loop = None
        """The constrained optimal torque sequence [N m], or None while the feedback law stays in the limit."""
        u = self._rollout(A, B, f) if constrained else np.zeros(0)
        if u.size and np.max(np.abs(u)) > self.max_torque_nm:
            self.open_loop, self.cost_from_rest = box_constrained_optimum(
                A, B, f, H, G, h, W, self.max_torque_nm, start=np.clip(u, -self.max_torque_nm, self.max_torque_nm))

    def _solve(self, A, B, f, H, G, h, W) -> None:
        self.K, self.kff, self.cost_from_rest = riccati_backward(A, B, f, H, G, h, W)
        """The optimal episode cost from the rest state (the env's raw cost, before any normalisation)."""

    def _rollout(self, A, B, f) -> np.ndarray:
        """The feedback law's torques [N m] from rest."""
        xi, u = np.zeros(self.m), np.zeros(self.num_steps)
        for k in range(self.num_steps):
            u[k] = -(self.K[k] @ xi)[0] - self.kff[k]
            xi = A @ xi + B[:, 0] * u[k] + f[k]
        return u

    def torque(self, k: int, xi: np.ndarray) -> float:
        """The optimal bar torque [N m] at step k from the augmented state xi."""
        k = min(k, self.num_steps - 1)
        if self.open_loop is not None:
            return float(self.open_loop[k])
        return float(-(self.K[k] @ xi)[0] - self.kff[k])


def box_constrained_optimum(A, B, f, H, G, h, W, limit: float, start: np.ndarray) -> tuple[np.ndarray, float]:
    """The sequence u (K,) with |u[k]| <= limit that minimises sum_k e[k]' W e[k], e[k] = H xi[k] + G u[k] + h[k],
    xi[k+1] = A xi[k] + B u[k] + f[k] from xi[0] = 0 (one matrix for every step), and that minimum: L-BFGS-B
    from ``start`` on u / limit (better conditioned), the gradient by the adjoint recursion."""
    K_steps, m, w = len(h), A.shape[0], np.diag(W)

    def cost_and_gradient(v):
        u = v * limit
        xi = np.zeros((K_steps + 1, m))
        errors = np.empty((K_steps, H.shape[0]))
        for k in range(K_steps):
            errors[k] = H @ xi[k] + G[:, 0] * u[k] + h[k]
            xi[k + 1] = A @ xi[k] + B[:, 0] * u[k] + f[k]
        weighted = 2.0 * errors * w
        grad = np.empty(K_steps)
        adjoint = np.zeros(m)
        for k in range(K_steps - 1, -1, -1):
            grad[k] = G[:, 0] @ weighted[k] + B[:, 0] @ adjoint
            adjoint = H.T @ weighted[k] + A.T @ adjoint
        return float(np.sum(errors ** 2 * w)), grad * limit

    result = scipy.optimize.minimize(cost_and_gradient, start / limit, jac=True, method="L-BFGS-B",
                                     bounds=[(-1.0, 1.0)] * K_steps,
                                     options={"maxiter": 500, "ftol": 1e-12, "gtol": 1e-9})
    return result.x * limit, float(result.fun)


def riccati_backward(A, B, f, H, G, h, W) -> tuple[np.ndarray, np.ndarray, float]:
    """Dynamic programming backwards over an episode of K steps (a Riccati recursion with feed-forward):
    xi[k+1] = A_k xi[k] + B_k u[k] + f[k], step cost e' W e with e = H_k xi[k] + G_k u[k] + h[k]. A, B, H,
    G are one matrix for every step or a stack of K (time-varying). Returns the law u[k] = -K[k] xi[k] -
    kff[k] as (K (K, 1, m), kff (K,)) and the optimal cost from xi[0] = 0."""
    K_steps, m = len(h), f.shape[1]
    per_step = lambda M: M if M.ndim == 3 else np.broadcast_to(M, (K_steps,) + M.shape)
    A, B, H, G = per_step(A), per_step(B), per_step(H), per_step(G)
    P, q, c = np.zeros((m, m)), np.zeros(m), 0.0
    gains, feeds = np.zeros((K_steps, 1, m)), np.zeros(K_steps)
    for k in range(K_steps - 1, -1, -1):
        HW, GW = H[k].T @ W, G[k].T @ W
        Pf_q = P @ f[k] + q
        AP = A[k].T @ P
        Qxx = HW @ H[k] + AP @ A[k]
        Qxu = HW @ G[k] + AP @ B[k]
        Quu = GW @ G[k] + B[k].T @ P @ B[k]
        qx = HW @ h[k] + A[k].T @ Pf_q
        qu = GW @ h[k] + B[k].T @ Pf_q
        gain = np.linalg.solve(Quu, Qxu.T)
        feed = np.linalg.solve(Quu, qu)
        c = float(h[k] @ W @ h[k] + f[k] @ P @ f[k] + 2 * q @ f[k] + c - qu @ feed)
        P = Qxx - Qxu @ gain
        P = 0.5 * (P + P.T)
        q = qx - Qxu @ feed
        gains[k], feeds[k] = gain, feed[0]
    return gains, feeds, c


def augmented_state(fleet, car: int = 0, sim=None) -> np.ndarray:
    """xi = [z, driver_buffer, previous_torque] of one car, as EpisodeLQ expects it."""
    sim = fleet.sim if sim is None else sim
    buffer = sim.driver_buffer(car) if sim.driver.in_loop else np.zeros(0)
    return np.concatenate([sim.state[car], buffer, [fleet.previous_torque[car]]])
