"""How a fidelity advances its cars over one control period: one stepper per kind of plant.

``LinearStepper`` (``design``, ``full``): exact zero-order hold of the commands over the control period
(matrix exponential, Van Loan), with the exogenous road, gravity and wind inputs folded at reset into one
forcing array per control step (exact for inputs held over each physics substep). A step is then one
small matrix-vector product per car.

``NonlinearStepper`` (``nonlinear``): the magic-formula tyres fed by the wheel loads (eqs. 2.2, 2.4) with the
brush model's pneumatic trail, the rack friction's full Dahl law and the actuator's first-order lag, rate limit
and saturation, advanced by one of ``INTEGRATORS``: ``exponential`` (the default) or fixed-step RK4 at the
physics substep (``rk4``, the reference it is validated against: ``benchmarks/integrator_accuracy.py``).

The exponential integrator (exponential time differencing, ETDRK2 of Cox and Matthews 2002, J. Comput. Phys.
176) splits the plant into its linear part with the tyres linearised at the static load, stepped exactly over
each physics substep (matrix exponential, with the road inputs and the driver's target held over it), and the
rest, held to second order (its values at the substep's start and predicted end): the tyres' departure from
their linearisation, and the bar torque, which the actuator's lag and rate limit give in closed form
(``actuator_torque``). The rack friction's bristle spring, dT_f/dt = sigma omega, is part of the linear part;
the Dahl law's sliding term -sigma |omega| T_f / T_c, stiff at high steering rates (RK4 at 1 ms diverges above
|omega| ~ 5.6 rad/s), is not integrated in time at all: Dahl's law is rate-independent, so T_f follows in
closed form from the angle the steering wheel travels (``_friction_after``, split where the wheel reverses),
and the other states follow what the sliding takes off the spring as an input over the substep. Stable at any
steering rate, exact while the rack sticks, settling on T_c sgn(omega) while it slides; two tyre evaluations
per substep instead of RK4's four.

A stepper belongs to one vehicle (``car_model.CarModel``): it holds that vehicle's matrices, says what
shape the per-car episode inputs take (``inputs_shape``) and fills one car's (``fill``); the simulator
holds those arrays. It adds what the outputs need beyond the state, torque, target and exogenous inputs
(``output_parts``: the tyres' forces and aligning moments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from aarb_env.kernel.linear import fold_forcing
from aarb_env.kernel.nonlinear import SLIP_ITERATIONS
from aarb_env.physics.fidelities import Fidelity
from aarb_env.physics.plant import TYRE_INPUTS
from aarb_env.physics.steering import dahl_correction
from aarb_env.physics.tyres import LateralTyres, static_wheel_loads
from aarb_env.physics.vehicle import WHEELS, VehicleParams

N_CONTROL = 2
"""Control inputs held over a period: bar torque [N m], driver's target angle [rad] (``assembly.CONTROL_INPUTS``)."""


def zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation (Van Loan's block matrix exponential)."""
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    expm = scipy.linalg.expm(block * dt)
    return expm[:n, :n], expm[:n, n:]


@dataclass(frozen=True)
class LinearTransition:
    """One car's episode as a linear discrete system:
    z[k+1] = Phi z[k] + Gamma [torque[k], target[k]] + forcing[k]."""

    Phi: np.ndarray
    """(n, n) state transition over the control period."""
    Gamma: np.ndarray
    """(n, 2) ZOH input matrix of the control inputs over the control period."""
    forcing: np.ndarray
    """(K + 1, n) the exogenous inputs of each control step, folded over its substeps."""


class LinearStepper:
    """Exact stepping of a linear fidelity (see the module doc)."""

    linear = True
    """The response is linear in the inputs (a hands-off lane can be scaled from a unit torque's)."""

    def __init__(self, system, params: VehicleParams, dt: float, substeps: int, n_exo: int):
        A, B = system.A, system.B
        self.Phi, self.Gamma = zoh(A, B[:, :N_CONTROL], dt)
        Phi_h, Gamma_h = zoh(A, B[:, N_CONTROL:N_CONTROL + n_exo], dt / substeps)
        terms = [Gamma_h]
        for _ in range(substeps - 1):
            terms.append(Phi_h @ terms[-1])
        substep_terms = np.stack(terms[::-1])  # term j multiplies the input held over substep j
        self._forcing_map = np.ascontiguousarray(substep_terms.transpose(0, 2, 1).reshape(-1, A.shape[0]))
        """(substeps * n_exo, n): Phi_h^(s-1-j) Gamma_h,exo for substep j, to fold a period at once."""

    def inputs_shape(self, num_cars: int, steps: int) -> tuple[int, ...]:
        """Shape of the exogenous inputs as the step reads them: the forcing per car and control step."""
        return (num_cars, steps + 1, self.Phi.shape[0])

    def fill(self, out: np.ndarray, exo_fine: np.ndarray) -> None:
        """One car's forcing per control step into ``out`` (capacity, n), from its exogenous inputs per
        control step and substep, (K + 1, substeps, n_exo)."""
        end = exo_fine.shape[0]
        out[end:] = 0.0
        fold_forcing(np.ascontiguousarray(exo_fine), self._forcing_map, out[:end])

    def advance(self, state, torque, command, target, inputs_k):
        """(state, applied torque) after the period: the torque is the command, held; ``inputs_k`` the
        cars' forcing of this step (N, n)."""
        controls = np.stack([command, target], axis=1)
        return state @ self.Phi.T + controls @ self.Gamma.T + inputs_k, command

    def output_parts(self, state, torque, target, exo) -> list:
        return []

    def transition_of(self, forcing: np.ndarray) -> LinearTransition:
        """One car's episode as a linear discrete system, from its forcing (K + 1, n)."""
        return LinearTransition(self.Phi, self.Gamma, forcing)


INTEGRATORS = ("exponential", "rk4")
"""How the nonlinear fidelity is integrated (the module doc); the linear fidelities are stepped exactly."""


def phi_functions(L: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(exp(L h), h phi_1(L h), h phi_2(L h)) of a square matrix, phi_1(x) = (e^x - 1) / x and
    phi_2(x) = (e^x - 1 - x) / x^2, from one block matrix exponential (Van Loan 1978)."""
    n = L.shape[0]
    block = np.zeros((3 * n, 3 * n))
    block[:n, :n], block[:n, n:2 * n], block[n:2 * n, 2 * n:] = L, np.eye(n), np.eye(n)
    expm = scipy.linalg.expm(block * h)
    return expm[:n, :n], expm[:n, n:2 * n], expm[:n, 2 * n:] / h


def phi1_of_negative(x: np.ndarray) -> np.ndarray:
    """phi_1(-x) = (1 - exp(-x)) / x for x >= 0 [-], 1 at x = 0."""
    x = np.asarray(x, dtype=float)
    safe = np.where(x > 1e-12, x, 1.0)
    return np.where(x > 1e-12, -np.expm1(-safe) / safe, 1.0 - 0.5 * x)


def actuator_torque(torque: np.ndarray, limited: np.ndarray, lag_per_s: float, max_rate: float,
                    h: float) -> np.ndarray:
    """The applied bar torque [N m] after h [s] of the actuator dT/dt = clip(lag (limited - T), +-max_rate) from
    torque [N m], in closed form: at the rate limit while the error is above max_rate / lag, then the first-order
    lag's exponential."""
    error = limited - torque
    band = max_rate / lag_per_s  # the error below which the lag, not the rate limit, sets the rate [N m]
    ramp_s = np.maximum(np.abs(error) - band, 0.0) / max_rate  # time at the rate limit [s]
    ramped = torque + np.sign(error) * max_rate * np.minimum(ramp_s, h)
    rest = np.maximum(h - ramp_s, 0.0)
    return limited - (limited - ramped) * np.exp(-lag_per_s * rest)


class NonlinearStepper:
    """Stepping of the nonlinear fidelity by one of ``INTEGRATORS`` (see the module doc)."""

    linear = False

    def __init__(self, system, params: VehicleParams, dt: float, substeps: int, n_exo: int,
                 integrator: str = "exponential"):
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator={integrator!r} is not allowed; allowed: {list(INTEGRATORS)}")
        self.params, self.substeps, self.h, self.integrator = params, substeps, dt / substeps, integrator
        self.tyres = LateralTyres(params)
        C, D, B = system.C, system.D, system.B
        outputs, states = list(system.output_labels), list(system.state_labels)
        exo = slice(N_CONTROL, N_CONTROL + n_exo)
        tyre_inputs = slice(system.ninputs - len(TYRE_INPUTS), system.ninputs)
        tyre_rows = [outputs.index(f"{prefix}_{w}") for prefix in ("slip_angle", "camber", "wheel_load_change")
                     for w in WHEELS]
        self._tyre_map_state = np.ascontiguousarray(C[tyre_rows].T)
        self._tyre_map_torque = D[tyre_rows, 0]
        self._tyre_map_target = D[tyre_rows, 1]
        self._tyre_map_exo = np.ascontiguousarray(D[tyre_rows][:, exo].T)
        self._rate_index = states.index("steering_wheel_rate")
        self._friction_index = states.index("steering_friction_torque")
        self._angle_index = states.index("steering_wheel_angle")
        self._A_T, self._B_torque, self._B_target = np.ascontiguousarray(system.A.T), B[:, 0], B[:, 1]
        self._B_exo_T, self._B_tyre_T = np.ascontiguousarray(B[:, exo].T), np.ascontiguousarray(B[:, tyre_inputs].T)
        self._static_loads = static_wheel_loads(params)
        self._n_exo = n_exo
        s = params.steering
        self._dahl_gain = 0.0 if s.friction_torque_nm == 0.0 else s.friction_stiffness_nm_per_rad / s.friction_torque_nm
        """sigma / T_c [1/rad] of the Dahl law's sliding term (``steering.dahl_correction``)."""
        if integrator == "exponential":
            self._build_exponential(system.A)

    def _tyre_jacobian(self) -> np.ndarray:
        """(12, 8): d[F_y, M_z] / d[slip, camber, load change] of the tyres at the static load, zero slip and
        camber (central differences of ``LateralTyres.forces_and_moments``; the split of the plant it defines
        leaves the exact dynamics unchanged)."""
        jacobian = np.zeros((12, 8))
        for i, step in enumerate([1e-6] * 8 + [1e-2] * 4):  # slip and camber [rad], then load change [N]
            v = np.zeros((2, 12))
            v[0, i], v[1, i] = step, -step
            forces, moments = self.tyres.forces_and_moments(v[:, 0:4], v[:, 4:8], self._static_loads + v[:, 8:12])
            out = np.concatenate([forces, moments], axis=1)
            jacobian[i] = (out[0] - out[1]) / (2 * step)
        return jacobian

    def _build_exponential(self, A: np.ndarray) -> None:
        """The exponential integrator's matrices over a physics substep (the module doc)."""
        B_tyre = self._B_tyre_T.T
        J = self._tyre_jacobian()
        linear_tyres = B_tyre @ J.T  # (n, 12): state derivative per tyre input through the linearised tyres
        self._tyre_jacobian_T = J  # v @ J: the linearised tyres' forces and moments
        L = A + linear_tyres @ self._tyre_map_state.T
        b_torque = self._B_torque + linear_tyres @ self._tyre_map_torque
        b_target = self._B_target + linear_tyres @ self._tyre_map_target
        B_exo = self._B_exo_T.T + linear_tyres @ self._tyre_map_exo.T
        f, rate = self._friction_index, self._rate_index
        others = np.delete(L[f], [rate])
        if np.any(others != 0.0) or np.any(B_tyre[f] != 0.0) or b_torque[f] or b_target[f] or np.any(B_exo[f] != 0.0):
            raise ValueError("the exponential integrator needs the rack friction's linear rate to be sigma * "
                             "steering_wheel_rate alone (steering.friction_rate_linear of the nonlinear fidelity)")
        self._friction_stiffness = float(L[f, rate])
        """sigma [N m/rad]: dT_f/dt = sigma omega (1 - sgn(omega) T_f / T_c)."""
        Phi, P1, P2 = phi_functions(L, self.h)
        self._Phi_T, self._P1_T, self._P2_T = (np.ascontiguousarray(M.T) for M in (Phi, P1, P2))
        self._b_torque = b_torque
        self._slip_response = (P1 @ L[:, f], P2 @ L[:, f])
        """(n,) each: the state change over a step per N m the Dahl law's sliding takes off the friction torque's
        spring, held over the step, and rising linearly in time over it [state units per N m]."""
        self._target_map = P1 @ b_target
        """(n,) the state change over a step per driver's target angle held over it [state units per rad]."""
        self._exo_map = np.ascontiguousarray((P1 @ B_exo).T)
        """(n_exo, n): the state change over a step per road input held over it [state units per input unit]."""

    def inputs_shape(self, num_cars: int, steps: int) -> tuple[int, ...]:
        """Shape of the exogenous inputs as the step reads them: per car, control step and substep."""
        return (num_cars, steps + 1, self.substeps, self._n_exo)

    def fill(self, out: np.ndarray, exo_fine: np.ndarray) -> None:
        """One car's exogenous inputs (K + 1, substeps, n_exo) into ``out`` (capacity, substeps, n_exo)."""
        out[:] = 0.0
        out[:exo_fine.shape[0]] = exo_fine

    def advance(self, state, torque, command, target, inputs_k):
        return self.transition(state, torque, command, target, inputs_k)

    def transition(self, z: np.ndarray, torque: np.ndarray, command: np.ndarray, target: np.ndarray,
                   inputs_k: np.ndarray, compiled: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """One control period from given states, a pure function: the state z (N, n) and applied bar
        torque [N m] (N,) after the period under the commanded torque [N m] and the driver's target angle
        [rad] held over it, with each car's exogenous inputs of the period per substep, (N, substeps, n_exo).
        ``compiled``: run the compiled plant (``kernel_nonlinear.advance_cars``; equal to this numpy
        reference to ~1e-12), what the iterative LQR's thousands of linearisation steps take."""
        if compiled:
            from aarb_env.kernel.nonlinear import advance_cars  # numba only for the compiled path

            f = lambda x: np.ascontiguousarray(x, dtype=np.float64)
            return advance_cars(f(z), f(torque), f(command), f(target), f(inputs_k)[:, None],
                                np.zeros(len(z), dtype=np.int64), self.kernel_constants())
        a = self.params.actuator
        limited = np.clip(command, -a.max_roll_torque_nm, a.max_roll_torque_nm)
        if self.integrator == "rk4":
            return self._rk4(z, torque, limited, target, inputs_k)
        return self._exponential(z, torque, limited, target, inputs_k)

    def _residual(self, z, torque, held):
        """What the exponential integrator holds over a step (N, n): the tyres' departure from their
        linearisation and the bar torque's linear part; ``held`` the tyre inputs' part from the target and road."""
        v = z @ self._tyre_map_state + torque[:, None] * self._tyre_map_torque + held
        return (self._tyre_forces_of(v) - v @ self._tyre_jacobian_T) @ self._B_tyre_T + torque[:, None] * self._b_torque

    def _friction_after(self, friction: np.ndarray, travel: np.ndarray) -> np.ndarray:
        """The rack friction torque [N m] after the steering wheel turns by ``travel`` [rad] one way from
        ``friction``: Dahl's law is rate-independent, dT_f / d delta = sigma (1 - s T_f / T_c) with
        s = sgn(travel), so T_f = s T_c - (s T_c - T_f0) exp(-sigma |travel| / T_c)."""
        level = np.sign(travel) * (self._friction_stiffness / self._dahl_gain)  # s T_c [N m]
        return level - (level - friction) * np.exp(-self._dahl_gain * np.abs(travel))

    def _friction_over(self, friction, angle, rate, angle_end, rate_end, h):
        """(end, mean): the rack friction torque [N m] after a step of h [s] from ``friction`` and its mean over
        the step, the steering wheel going from ``angle`` [rad] at ``rate`` [rad/s] to ``angle_end`` at
        ``rate_end``: one leg of ``_friction_after``, or, where the rate changes sign, two, split where a rate
        linear in time crosses zero; over a leg of duration d and travel x the rate is taken constant,
        int T_f dt = d (s T_c - (s T_c - T_f0) phi_1(-sigma |x| / T_c))."""
        reverses = rate * rate_end < 0.0
        first = np.where(reverses, h * rate / np.where(reverses, rate - rate_end, 1.0), h)  # its duration [s]
        turn = np.where(reverses, angle + 0.5 * first * rate, angle_end)
        total = np.zeros_like(friction)
        for duration, travel in ((first, turn - angle), (h - first, angle_end - turn)):
            level = np.sign(travel) * (self._friction_stiffness / self._dahl_gain)  # s T_c [N m]
            fraction = phi1_of_negative(self._dahl_gain * np.abs(travel))
            total = total + duration * (level - (level - friction) * fraction)
            friction = self._friction_after(friction, travel)
        return friction, total / h

    def _exponential(self, z, torque, limited, target, inputs_k):
        """ETDRK2 over the period's substeps (the module doc). The friction torque's linear part, the bristles'
        spring sigma * omega, is in the exponential; what the Dahl law's sliding takes off it over a step, the
        slip, enters the other states as a constant and a ramp that give its end value and its mean
        (``_slip_response``), found together with the steering wheel's path that sets it
        (``_friction_over``) by fixed-point iteration (a contraction: the slip moves the wheel by about
        1e-5 rad per N m)."""
        a = self.params.actuator
        lag, max_rate, h = 2 * np.pi * a.bandwidth_hz, a.max_roll_torque_rate_nm_per_s, self.h
        angle, rate, friction = self._angle_index, self._rate_index, self._friction_index
        sigma, (held_response, ramp_response) = self._friction_stiffness, self._slip_response
        target_held = target[:, None] * self._tyre_map_target
        for j in range(self.substeps):
            exo = inputs_k[:, j]  # held over the substep
            tyre_held = target_held + exo @ self._tyre_map_exo
            torque_end = actuator_torque(torque, limited, lag, max_rate, h)
            start = self._residual(z, torque, tyre_held)
            predicted = z @ self._Phi_T + target[:, None] * self._target_map + exo @ self._exo_map + start @ self._P1_T
            end = self._residual(predicted, torque_end, tyre_held)
            z_next = predicted + (end - start) @ self._P2_T
            if self._dahl_gain:
                f0, a0, w0 = z[:, friction], z[:, angle], z[:, rate]
                held, ramp = np.zeros_like(f0), np.zeros_like(f0)
                for _ in range(SLIP_ITERATIONS):
                    moved = z_next + held[:, None] * held_response + ramp[:, None] * ramp_response
                    a1, w1 = moved[:, angle], moved[:, rate]
                    f1, mean = self._friction_over(f0, a0, w0, a1, w1, h)
                    slip_end = f1 - (f0 + sigma * (a1 - a0))
                    slip_mean = mean - (f0 + sigma * h * (w0 / 3 + w1 / 6))
                    held, ramp = 2 * slip_mean - slip_end, 2 * (slip_end - slip_mean)
                z_next = z_next + held[:, None] * held_response + ramp[:, None] * ramp_response
                z_next[:, friction] = self._friction_over(f0, a0, w0, z_next[:, angle], z_next[:, rate], h)[0]
            z, torque = z_next, torque_end
        return z, torque

    def _rk4(self, z, torque, limited, target, inputs_k):
        """Fixed-step RK4 at the physics substep over [state, applied torque]."""
        a = self.params.actuator
        A_T, B_torque, B_target, B_exo_T, B_tyre_T = (self._A_T, self._B_torque, self._B_target, self._B_exo_T,
                                                      self._B_tyre_T)
        rate_per_s, max_rate = 2 * np.pi * a.bandwidth_hz, a.max_roll_torque_rate_nm_per_s
        rate, friction = self._rate_index, self._friction_index

        def derivative(z, torque, held, tyre_held):
            forces = self._tyre_forces_from(z, torque, tyre_held)
            z_dot = z @ A_T + torque[:, None] * B_torque + held + forces @ B_tyre_T
            z_dot[:, friction] += dahl_correction(self.params, z[:, rate], z[:, friction])  # sliding rack friction
            return z_dot, np.clip(rate_per_s * (limited - torque), -max_rate, max_rate)  # actuator lag and rate

        h = self.h
        for j in range(self.substeps):
            exo = inputs_k[:, j]
            held = exo @ B_exo_T + target[:, None] * B_target  # inputs held over the substep
            tyre_held = target[:, None] * self._tyre_map_target + exo @ self._tyre_map_exo
            k1 = derivative(z, torque, held, tyre_held)
            k2 = derivative(z + 0.5 * h * k1[0], torque + 0.5 * h * k1[1], held, tyre_held)
            k3 = derivative(z + 0.5 * h * k2[0], torque + 0.5 * h * k2[1], held, tyre_held)
            k4 = derivative(z + h * k3[0], torque + h * k3[1], held, tyre_held)
            z = z + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            torque = torque + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        return z, torque

    def _tyre_forces_of(self, v: np.ndarray) -> np.ndarray:
        """Lateral forces [N] and aligning moments [N m], (N, 8), from the tyre inputs v (N, 12)."""
        forces, moments = self.tyres.forces_and_moments(v[:, 0:4], v[:, 4:8], self._static_loads + v[:, 8:12])
        return np.concatenate([forces, moments], axis=1)

    def _tyre_forces_from(self, z: np.ndarray, torque: np.ndarray, held: np.ndarray) -> np.ndarray:
        """Magic-formula lateral forces [N] and the brush trail's aligning moments [N m], (N, 8), from the slip,
        camber and load-change outputs (which do not depend on the tyres' forces themselves); ``held`` is the
        part from the driver target and road."""
        return self._tyre_forces_of(z @ self._tyre_map_state + torque[:, None] * self._tyre_map_torque + held)

    def output_parts(self, state, torque, target, exo) -> list:
        """The tyres' forces and aligning moments, the model's last inputs."""
        held = target[:, None] * self._tyre_map_target + exo @ self._tyre_map_exo
        return [self._tyre_forces_from(state, torque, held)]

    def transition_of(self, inputs: np.ndarray) -> None:
        return None

    def _exponential_constants(self) -> dict:
        """The exponential integrator's fields of ``NonlinearConstants`` (empty arrays under RK4)."""
        c = lambda x: np.ascontiguousarray(x, dtype=np.float64)
        if self.integrator != "exponential":
            n = self._A_T.shape[0]
            empty, vector = np.zeros((0, n)), np.zeros(n)
            return dict(Phi_T=empty, P1_T=empty, P2_T=empty, target_map=vector, exo_map=empty,
                        tyre_jacobian=np.zeros((0, 8)), b_torque=vector, slip_held=vector, slip_ramp=vector,
                        friction_stiffness=0.0, angle_index=int(self._angle_index))
        held, ramp = self._slip_response
        return dict(Phi_T=c(self._Phi_T), P1_T=c(self._P1_T), P2_T=c(self._P2_T),
                    target_map=c(self._target_map), exo_map=c(self._exo_map), tyre_jacobian=c(self._tyre_jacobian_T),
                    b_torque=c(self._b_torque), slip_held=c(held), slip_ramp=c(ramp),
                    friction_stiffness=float(self._friction_stiffness), angle_index=int(self._angle_index))

    _kernel_constants = None
    """The compiled plant's constants, built by the first ``kernel_constants()``."""

    def kernel_constants(self):
        """The constants of the compiled plant (``kernel_nonlinear.NonlinearConstants``, its fields give the
        units): this stepper's matrices and tyre maps, the magic formula's, the actuator's and the Dahl law's
        constants, as C-contiguous float64 arrays and scalars; built once."""
        if self._kernel_constants is None:
            from aarb_env.kernel.nonlinear import NonlinearConstants  # numba only for the compiled path

            a, s, t = self.params.actuator, self.params.steering, self.tyres
            f = t.formula
            c = lambda x: np.ascontiguousarray(x, dtype=np.float64)
            self._kernel_constants = NonlinearConstants(
                A_T=c(self._A_T), B_torque=c(self._B_torque), B_target=c(self._B_target), B_exo_T=c(self._B_exo_T),
                B_tyre_T=c(self._B_tyre_T), tyre_map_state=c(self._tyre_map_state),
                tyre_map_torque=c(self._tyre_map_torque), tyre_map_target=c(self._tyre_map_target),
                tyre_map_exo=c(self._tyre_map_exo), static_load_n=c(t.static_load_n),
                cornering_n_per_rad=c(t.cornering_n_per_rad), camber_n_per_rad=c(t.camber_n_per_rad),
                c2_n=c(t.peak_stiffness_load_n), pneumatic_trail_m=float(t.pneumatic_trail_m),
                camber_thrust_trail_m=float(t.camber_thrust_trail_m), friction=float(f.friction), shape=float(f.shape),
                curvature=float(f.curvature),
                static_law=c(np.sin(2.0 * np.arctan(t.static_load_n / t.peak_stiffness_load_n))),
                max_torque_nm=float(a.max_roll_torque_nm), lag_rate_per_s=float(2 * np.pi * a.bandwidth_hz),
                max_rate_nm_per_s=float(a.max_roll_torque_rate_nm_per_s),
                dahl_gain_per_rad=(0.0 if s.friction_torque_nm == 0.0
                                   else float(s.friction_stiffness_nm_per_rad / s.friction_torque_nm)),
                rate_index=int(self._rate_index), friction_index=int(self._friction_index), h_s=float(self.h),
                substeps=int(self.substeps), exponential=self.integrator == "exponential",
                **self._exponential_constants())
        return self._kernel_constants


def stepper_for(fidelity: Fidelity) -> type:
    """How a fidelity advances: a linear one by its exact discretisation, the nonlinear one by an integrator."""
    return LinearStepper if fidelity.linear else NonlinearStepper
"""The stepper of each fidelity."""
