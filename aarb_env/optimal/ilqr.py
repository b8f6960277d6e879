"""The clairvoyant floor on the nonlinear fidelity: iterative LQR on the nonlinear plant itself.

The linear law of ``aarb_env.optimal.lq`` is optimal for the linear twin (``full``); on the nonlinear plant
(magic-formula tyres, Dahl rack friction, actuator lag and limits) its torque can cost more than the
passive car's, where the friction's stick-slip decides the driver's torque. Iterative LQR (Li and
Todorov, ICINCO 2004; Tassa, Erez and Todorov, IROS 2012) improves it on the true plant:

1. roll the episode out on the nonlinear plant under the current law (at first the twin's);
2. linearise the plant's control period along that trajectory (forward differences of
   ``Simulator.transition``): xi[k+1] ~ A_k xi[k] + B_k u[k];
3. solve the time-varying LQ problem of the deviations for the env's own quadratic cost (which is
   exactly quadratic in the state: every priced signal is linear in it);
4. roll out u = u_bar - alpha * kff - K (xi - xi_bar) for a few step sizes alpha at once and keep the
   cheapest, if it improves on the last; repeat until the improvement is small.

The augmented state is xi = [z, applied bar torque, driver buffer, previous command]. The torque limit
is applied by clipping. The result is a locally optimal feedback law for the episode: a strong
reference on the nonlinear fidelity, not a proven bound (the problem is not convex).
"""

from __future__ import annotations

import numpy as np

from aarb_env.episode.rewards import TERMS
from aarb_env.episode.termination import LANE_LIMIT_M, ROLL_LIMIT_RAD
from aarb_env.optimal.lq import EpisodeLQ, riccati_backward
from aarb_env.physics.simulator import Simulator

STEP_SIZES = (1.0, 0.5, 0.25, 0.1)
"""Line-search step sizes alpha, rolled out together."""
MAX_ITERATIONS = 6
RELATIVE_TOLERANCE = 5e-3
"""Stop when an iteration improves the episode cost by less than this fraction."""
FD_STEP = 1e-7
"""Forward-difference step, relative to (1 + |value|) of each perturbed variable."""


class EpisodeILQR:
    """A locally optimal torque law for one car's nonlinear episode of ``fleet`` (solved at construction),
    starting from ``twin``: the linear law of the same episode on the linear twin (``planner``)."""

    def __init__(self, fleet, car: int, twin: EpisodeLQ, planner: Simulator):
        sim = fleet.sim
        self.fleet, self.dt = fleet, fleet.dt
        self.num_steps = int(sim.num_steps[car])
        self.n = len(sim.state_names)
        model = sim.model(car)
        self.d = model.delay_steps if sim.driver.in_loop else 0
        self.m = self.n + self.d + 2
        self.max_torque_nm = float(fleet.max_torque[car])
        self._lab = Simulator(model.params, fidelity="nonlinear", driver=model.driver, control_period_s=sim.dt,
                              substeps=sim.substeps, num_cars=self.n + 4, integrator=sim.integrator)
        self._lab.compiled_transition = fleet.config.backend == "numba"  # the env's backend steps the lab too
        self._lab.reset([fleet.scenarios[car]] * self._lab.num_cars,
                        passive_yaw_rates=[sim.passive_yaw_rate(car)] * self._lab.num_cars)
        self._cost_rows(fleet)
        twin_xi = self._twin_index()
        xi, u, cost, ended = self._rollout(lambda k, x: np.array([twin.torque(k, x[0, twin_xi])]), 1)
        self.u_bar, self.xi_bar, self.gain = u[0], xi[0], np.zeros((self.num_steps, 1, self.m))
        self.cost_from_rest, self.ended = float(cost[0]), bool(ended[0])
        self.twin_cost = self.cost_from_rest
        """The cost of the twin's law on the nonlinear plant, where the iterations start [env cost units]."""
        self.iterations = 0
        for _ in range(MAX_ITERATIONS):
            if not self._improve():
                break
            self.iterations += 1

    # --- the env's cost as linear maps of the augmented state --------------------------------------

    def _cost_rows(self, fleet) -> None:
        """s_k = L_next xi[k+1] + L_now xi[k] + L_u u[k] + s0[k] per priced term, and the weights."""
        e = self._lab.episode(0)
        M, n, d, K = e.output_map, self.n, self.d, self.num_steps
        index = {name: i for i, name in enumerate(self._lab.output_names)}
        g, c = e.driver_gain, e.driver_curvature_gain
        exo_cols = slice(n + 2, n + 2 + len(self._lab.exo_names))
        tyre_cols = slice(n + 2 + len(self._lab.exo_names), M.shape[1])
        names = fleet.cost.names
        self.L_next, self.L_now = np.zeros((len(names), self.m)), np.zeros((len(names), self.m))
        self.L_u, self.s0 = np.zeros(len(names)), np.zeros((K, len(names)))
        self.W = np.array([fleet.dt * w / s ** 2 for w, s in zip(fleet.cost.weights, fleet.cost.scales)])
        for i, name in enumerate(names):
            if name == "roll_torque":
                self.L_next[i, n] = 1.0
            elif name == "roll_torque_rate":
                self.L_now[i, self.m - 1], self.L_u[i] = -1.0 / self.dt, 1.0 / self.dt
            else:
                row = M[index["yaw_rate" if name == "yaw_rate_error" else TERMS[name].signal]]
                if np.any(row[tyre_cols] != 0.0) or row[n] != 0.0:
                    raise ValueError(f"cost term {name!r} depends on the tyre forces or the bar torque; "
                                     "the nonlinear floor prices only terms linear in the state")
                self.L_next[i, :n] = row[:n]
                if d > 0:  # the target the arm pulls towards over the next period: the buffer's oldest
                    self.L_next[i, n + 1] = row[n + 1]
                elif self._lab.driver.in_loop:
                    self.L_next[i, :n] += row[n + 1] * g
                    self.s0[:, i] += row[n + 1] * c * e.curvature_ahead[1:K + 1]
                self.s0[:, i] += e.exogenous[1:K + 1] @ row[exo_cols]
                if name == "yaw_rate_error":
                    self.s0[:, i] -= e.yaw_rate_ref[1:K + 1]
        self._g, self._c, self._curvature = g, c, e.curvature_ahead

    def _twin_index(self) -> np.ndarray:
        """Where the twin's augmented state [z, buffer, previous] sits in ours."""
        return np.concatenate([np.arange(self.n), self.n + 1 + np.arange(self.d), [self.m - 1]])

    # --- the nonlinear plant, as many cars at once -----------------------------------------------------

    def _applied_target(self, z: np.ndarray, xi: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(target applied over period k, the path layer's newest target) [rad], per car."""
        if not self._lab.driver.in_loop:
            zero = np.zeros(len(z))
            return zero, zero
        now = z @ self._g + self._c * self._curvature[k]
        return (xi[:, self.n + 1] if self.d > 0 else now), now

    def _advance(self, xi: np.ndarray, u: np.ndarray, k: int) -> np.ndarray:
        """xi[k+1] for a batch of augmented states and commands [N m] at step k."""
        n, d = self.n, self.d
        z, torque = xi[:, :n], xi[:, n]
        applied, newest = self._applied_target(z, xi, k)
        z_next, torque_next = self._lab.transition(z, torque, u, applied, np.full(len(xi), k))
        out = np.empty_like(xi)
        out[:, :n], out[:, n] = z_next, torque_next
        if d > 0:
            out[:, n + 1:n + d] = xi[:, n + 2:n + d + 1]
            out[:, n + d] = newest
        out[:, self.m - 1] = u
        return out

    def _step_cost(self, xi_next: np.ndarray, xi: np.ndarray, u: np.ndarray, k: int) -> np.ndarray:
        s = xi_next @ self.L_next.T + xi @ self.L_now.T + np.outer(u, self.L_u) + self.s0[k]
        return (s ** 2) @ self.W

    def _rollout(self, policy, count: int):
        """``count`` episodes from rest under policy(k, xi (count, m)) -> commands (count,) [N m]:
        augmented states (count, K+1, m), commands (count, K), costs (count,), ended early (count,)."""
        K = self.num_steps
        xi = np.zeros((count, K + 1, self.m))
        u = np.zeros((count, K))
        cost, alive = np.zeros(count), np.ones(count, dtype=bool)
        roll = list(self._lab.state_names).index("roll")
        lane = list(self._lab.state_names).index("lateral_deviation")
        for k in range(K):
            u[:, k] = np.clip(policy(k, xi[:, k]), -self.max_torque_nm, self.max_torque_nm)
            with np.errstate(invalid="ignore", over="ignore"):
                xi[:, k + 1] = self._advance(xi[:, k], u[:, k], k)
                step = self._step_cost(xi[:, k + 1], xi[:, k], u[:, k], k)
            cost += np.where(alive, step, 0.0)
            bad = ~np.isfinite(xi[:, k + 1].sum(axis=1)) | (np.abs(xi[:, k + 1, roll]) > ROLL_LIMIT_RAD) \
                | (np.abs(xi[:, k + 1, lane]) > LANE_LIMIT_M)
            alive &= ~bad
            if not alive.any():
                break
        return xi, u, np.where(alive, cost, np.inf), ~alive

    # --- one iteration -----------------------------------------------------------------------------------

    def _linearise(self) -> tuple[np.ndarray, np.ndarray]:
        """A_k (K, m, m), B_k (K, m, 1) of the period map along the nominal trajectory."""
        n, m, K = self.n, self.m, self.num_steps
        A, B = np.zeros((K, m, m)), np.zeros((K, m, 1))
        probes = n + 3  # z, applied torque, applied target, command
        for k in range(K):
            x, u = self.xi_bar[k], self.u_bar[k]
            z = np.repeat(x[None, :n], probes + 1, axis=0)
            torque = np.full(probes + 1, x[n])
            applied, _ = self._applied_target(x[None, :n], x[None], k)
            target = np.full(probes + 1, applied[0])
            command = np.full(probes + 1, u)
            steps = FD_STEP * (1.0 + np.abs(np.concatenate([x[:n], [x[n], applied[0], u]])))
            z[1 + np.arange(n), np.arange(n)] += steps[:n]
            torque[n + 1] += steps[n]
            target[n + 2] += steps[n + 1]
            command[n + 3] += steps[n + 2]
            z_next, torque_next = self._lab.transition(z, torque, command, target, np.full(probes + 1, k))
            out = np.column_stack([z_next, torque_next])
            jac = ((out[1:] - out[0]) / steps[:, None]).T  # (n+1, probes): d[z, T]/d[z, T, target, command]
            A[k, :n + 1, :n + 1] = jac[:, :n + 1]
            B[k, :n + 1, 0] = jac[:, n + 2]
            if self._lab.driver.in_loop:  # the applied target's own dependence on xi
                if self.d > 0:
                    A[k, :n + 1, n + 1] += jac[:, n + 1]
                else:
                    A[k, :n + 1, :n] += np.outer(jac[:, n + 1], self._g)
            if self.d > 0:
                A[k, n + 1 + np.arange(self.d - 1), n + 2 + np.arange(self.d - 1)] = 1.0
                A[k, n + self.d, :n] = self._g
            B[k, m - 1, 0] = 1.0
        return A, B

    def _improve(self) -> bool:
        """One iLQR iteration; False when it no longer improves the cost."""
        A, B = self._linearise()
        K = self.num_steps
        s_bar = (self.xi_bar[1:K + 1] @ self.L_next.T + self.xi_bar[:K] @ self.L_now.T
                 + np.outer(self.u_bar, self.L_u) + self.s0)
        H = np.einsum("tm,kmj->ktj", self.L_next, A) + self.L_now[None]
        G = np.einsum("tm,kmj->ktj", self.L_next, B) + self.L_u[None, :, None]
        gain, feed, _ = riccati_backward(A, B, np.zeros((K, self.m)), H, G, s_bar, np.diag(self.W))
        alphas = np.array(STEP_SIZES)

        def policy(k, xi):
            return self.u_bar[k] - alphas * feed[k] - (xi - self.xi_bar[k]) @ gain[k, 0]

        xi, u, cost, ended = self._rollout(policy, len(alphas))
        best = int(np.argmin(cost))
        if not np.isfinite(cost[best]) or cost[best] >= self.cost_from_rest * (1.0 - RELATIVE_TOLERANCE):
            if np.isfinite(cost[best]) and cost[best] < self.cost_from_rest:
                self._accept(xi[best], u[best], gain, cost[best])
            return False
        self._accept(xi[best], u[best], gain, cost[best])
        return True

    def _accept(self, xi, u, gain, cost) -> None:
        self.xi_bar, self.u_bar, self.gain = xi, u, gain
        self.cost_from_rest, self.ended = float(cost), False

    def torque(self, k: int, xi: np.ndarray) -> float:
        """The bar torque [N m] at step k from the augmented state xi = [z, applied torque, buffer, previous]."""
        k = min(k, self.num_steps - 1)
        return float(self.u_bar[k] - (xi - self.xi_bar[k]) @ self.gain[k, 0])


def nonlinear_augmented_state(fleet, car: int = 0) -> np.ndarray:
    """xi = [z, applied bar torque, driver buffer, previous command] of one car, as EpisodeILQR expects it."""
    sim = fleet.sim
    buffer = sim.driver_buffer(car) if sim.driver.in_loop else np.zeros(0)
    return np.concatenate([sim.state[car], [sim.roll_torque[car]], buffer, [fleet.previous_torque[car]]])
