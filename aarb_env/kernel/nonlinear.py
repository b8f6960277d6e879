"""The nonlinear fidelity's plant for one car, compiled (numba ``njit``, cached on disk): the period of
``steppers.NonlinearStepper.transition`` and the tyre forces of its ``_tyre_forces_from``, float64, with
the arithmetic in the order the numpy code writes it (its matrix products sum in BLAS's order, and
sin(2 atan x) is evaluated as 2x / (1 + x^2)), so that the two agree to ~1e-12.

Over one control period: the command clipped to the actuator's peak torque, the first-order lag with its
rate limit, the exponential integrator or fixed-step RK4 at the physics substep over the plant
(``NonlinearConstants.exponential``; ``steppers`` describes both), the magic-formula tyres (thesis eq. 2.2)
with the load-dependent cornering stiffness of Bakker, Pacejka and Lidner (1989, SAE 890087) and the brush
model's pneumatic trail (``tyres``), and the
full Dahl law of the rack friction (Dahl 1968). The numpy stepper stays the reference; these functions
are what a compiled loop over the cars calls for each car, with the constants of
``NonlinearStepper.kernel_constants()`` (``NonlinearConstants``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from aarb_env.kernel.cache import drop_stale

drop_stale()  # before the functions below are compiled or loaded from the cache

N_TYRE_INPUTS = 12
"""Inputs of the tyres per car: slip angle [rad], camber [rad] and wheel-load change [N] of each wheel."""
SLIP_ITERATIONS = 3
"""Fixed-point iterations of the rack friction's slip per step (``steppers.SLIP_ITERATIONS``)."""
N_TYRE_OUTPUTS = 8
"""Outputs of the tyres per car, the plant's tyre inputs: lateral force [N], then aligning moment [N m], of each
wheel."""


class NonlinearConstants(NamedTuple):
    """The constants of one vehicle's nonlinear plant, in the order the kernels read them; every array
    is C-contiguous float64, n states, n_exo exogenous inputs, wheels (fl, fr, rl, rr)."""

    A_T: np.ndarray
    """(n, n) the plant's state matrix, transposed [1/s in the states' units]."""
    B_torque: np.ndarray
    """(n,) state derivative per applied bar torque [state units/s per N m]."""
    B_target: np.ndarray
    """(n,) state derivative per driver's target angle [state units/s per rad]."""
    B_exo_T: np.ndarray
    """(n_exo, n) state derivative per exogenous input, transposed [state units/s per input unit]."""
    B_tyre_T: np.ndarray
    """(8, n) state derivative per tyre output (lateral force, then aligning moment, per wheel), transposed
    [state units/s per N or N m]."""
    tyre_map_state: np.ndarray
    """(n, 12) slip [rad], camber [rad] and load change [N] per state [per state unit]."""
    tyre_map_torque: np.ndarray
    """(12,) the same per applied bar torque [per N m]."""
    tyre_map_target: np.ndarray
    """(12,) the same per driver's target angle [per rad]."""
    tyre_map_exo: np.ndarray
    """(n_exo, 12) the same per exogenous input [per input unit]."""
    static_load_n: np.ndarray
    """(4,) static wheel loads F_z0 [N]."""
    cornering_n_per_rad: np.ndarray
    """(4,) cornering stiffness at the static load C_alpha [N/rad] (eq. 2.25, 2.26)."""
    camber_n_per_rad: np.ndarray
    """(4,) camber stiffness at the static load K_gamma [N/rad] (eq. 2.35)."""
    c2_n: np.ndarray
    """(4,) the load c2 of the stiffness law sin(2 atan(F_z / c2)) [N]."""
    pneumatic_trail_m: float
    """Pneumatic trail of the slip force at the static load and small slip t_p [m]."""
    camber_thrust_trail_m: float
    """Trail of the camber thrust t_gamma [m]."""
    friction: float
    """Peak friction coefficient mu [-]: the formula's peak D = mu * F_z."""
    shape: float
    """Shape factor C [-]."""
    curvature: float
    """Curvature factor E [-]."""
    static_law: np.ndarray
    """(4,) sin(2 atan(F_z0 / c2)) [-], the stiffness law at the static load."""
    max_torque_nm: float
    """Peak bar torque [N m]: the command is clipped to +-max_torque_nm."""
    lag_rate_per_s: float
    """2 pi times the actuator's bandwidth [1/s]."""
    max_rate_nm_per_s: float
    """Slew-rate limit of the applied torque [N m/s]."""
    dahl_gain_per_rad: float
    """sigma / T_c of the rack friction [1/rad]; 0 without friction (T_c = 0)."""
    rate_index: int
    """Index of steering_wheel_rate [rad/s] in the state."""
    friction_index: int
    """Index of steering_friction_torque [N m] in the state."""
    h_s: float
    """Physics substep [s]."""
    substeps: int
    """Substeps per control period [-]."""
    exponential: bool
    """True: the exponential integrator (the fields below); False: RK4 at the physics substep."""
    Phi_T: np.ndarray
    """(n, n) exp(L h), transposed: the linear part with the tyres linearised, over a physics substep h."""
    P1_T: np.ndarray
    """(n, n) h phi_1(L h), transposed: the state change per residual held over the substep [s]."""
    P2_T: np.ndarray
    """(n, n) h phi_2(L h), transposed: the state change per residual rising linearly over the substep [s]."""
    target_map: np.ndarray
    """(n,) the state change over a step per driver's target angle held over it [state units per rad]."""
    exo_map: np.ndarray
    """(n_exo, n) the state change over a substep per road input held over it [state units per input unit]."""
    tyre_jacobian: np.ndarray
    """(12, 8) the tyres' forces and moments per tyre input, linearised at the static load [N or N m per input]."""
    b_torque: np.ndarray
    """(n,) state derivative per applied bar torque with the tyres linearised [state units/s per N m]."""
    slip_held: np.ndarray
    """(n,) the state change over a step per N m of friction slip held over it [state units per N m]."""
    slip_ramp: np.ndarray
    """(n,) the same for a slip rising linearly in time over it [state units per N m]."""
    friction_stiffness: float
    """sigma of the Dahl law [N m/rad]."""
    angle_index: int
    """Index of steering_wheel_angle [rad] in the state."""


@njit(cache=True)
def held_tyre_inputs_into(target, exo, k, out):
    """The tyre inputs' part from the driver's target angle [rad] and the exogenous inputs exo (n_exo,)
    into out (12,): target * tyre_map_target + exo @ tyre_map_exo (slip [rad], camber [rad], load change [N])."""
    m_target, m_exo = k.tyre_map_target, k.tyre_map_exo
    for i in range(N_TYRE_INPUTS):
        acc = 0.0
        for e in range(m_exo.shape[0]):
            acc += exo[e] * m_exo[e, i]
        out[i] = target * m_target[i] + acc


@njit(cache=True)
def held_tyre_inputs(target, exo, k):
    """``held_tyre_inputs_into`` into a new (12,) array."""
    out = np.empty(N_TYRE_INPUTS)
    held_tyre_inputs_into(target, exo, k, out)
    return out


@njit(cache=True)
def _tyre_inputs_into(z, torque, held, m_state, m_torque, v):
    """v (12,) = z @ m_state + torque * m_torque + held: slip [rad], camber [rad] and load change [N] of
    each wheel at state z (n,) and applied bar torque [N m]."""
    for i in range(N_TYRE_INPUTS):
        v[i] = 0.0
    for j in range(z.shape[0]):
        zj = z[j]
        for i in range(N_TYRE_INPUTS):
            v[i] += zj * m_state[j, i]
    for i in range(N_TYRE_INPUTS):
        v[i] = v[i] + torque * m_torque[i] + held[i]


@njit(cache=True)
def _wheel_force(slip, camber, load, static_load, cornering, camber_stiffness, c2, static_law, mu, shape, curvature,
                 trail, camber_trail):
    """(lateral force [N], aligning moment [N m]) of one wheel (``LateralTyres.forces_and_moments``): the magic
    formula (thesis eq. 2.2) with peak D = mu * F_z and B*C*D = C_alpha * sin(2 atan(F_z/c2)) / sin(2 atan(F_z0/c2))
    (Bakker, Pacejka and Lidner 1989), plus the camber thrust K_gamma * (F_z/F_z0) * gamma; the slip force at the
    brush model's pneumatic trail, the thrust at its own; slip and camber [rad], load [N], trails [m]. A lifted
    wheel (load <= 0) has none. sin(2 atan x) is evaluated as 2x / (1 + x^2), the same value within rounding and
    two transcendental calls fewer."""
    if load < 0.0:  # NaN passes, as with np.maximum
        load = 0.0
    peak = mu * load
    floor = peak
    if floor < 1e-9:
        floor = 1e-9
    x = load / c2
    stiffness = cornering * (2.0 * x / (1.0 + x * x)) / static_law  # B*C*D [N/rad]
    bx = stiffness / (shape * floor) * slip
    slip_force = peak * math.sin(shape * math.atan(bx - curvature * (bx - math.atan(bx))))  # eq. 2.2
    camber_force = camber_stiffness * (load / static_load) * camber
    load_floor = load
    if load_floor < 1e-9:
        load_floor = 1e-9
    u = stiffness / (3.0 * mu * load_floor) * abs(math.tan(slip))  # brush model: theta |tan(slip)|
    if u > 1.0:
        u = 1.0
    factor = (1.0 - u) ** 3 / (1.0 - u + u * u / 3.0)
    moment = -(trail * math.sqrt(load / static_load) * factor) * slip_force - camber_trail * camber_force
    return slip_force + camber_force, moment


@njit(cache=True)
def tyre_forces(z, torque, held, k):
    """Lateral force [N] then aligning moment [N m] per wheel, (8,), of one car
    (``NonlinearStepper._tyre_forces_from``): state z (n,), applied bar torque [N m], held (12,) the tyre inputs'
    part from the driver's target and the road (``held_tyre_inputs``)."""
    v = np.empty(N_TYRE_INPUTS)
    forces = np.empty(N_TYRE_OUTPUTS)
    _tyre_inputs_into(z, torque, held, k.tyre_map_state, k.tyre_map_torque, v)
    static_load, cornering, camber, c2, static_law = (k.static_load_n, k.cornering_n_per_rad, k.camber_n_per_rad,
                                                      k.c2_n, k.static_law)
    for w in range(4):
        forces[w], forces[4 + w] = _wheel_force(v[w], v[4 + w], static_load[w] + v[8 + w], static_load[w],
                                                cornering[w], camber[w], c2[w], static_law[w], k.friction, k.shape,
                                                k.curvature, k.pneumatic_trail_m, k.camber_thrust_trail_m)
    return forces


@njit(cache=True)
def _clip(x, low, high):
    """x limited to [low, high]; NaN passes (as with np.clip)."""
    if x < low:
        return low
    if x > high:
        return high
    return x


@njit(cache=True)
def _work_views(work, n):
    """The parts of ``advance_into``'s work array: four vectors of the n states, the tyre inputs' held part, the
    tyre inputs (12 each) and the tyres' forces and moments (8)."""
    tyres = 4 * n + N_TYRE_INPUTS
    return (work[0:n], work[n:2 * n], work[2 * n:3 * n], work[3 * n:4 * n], work[4 * n:tyres],
            work[tyres:tyres + N_TYRE_INPUTS], work[tyres + N_TYRE_INPUTS:tyres + N_TYRE_INPUTS + N_TYRE_OUTPUTS])


@njit(cache=True)
def work_length(k):
    """Length of the work array ``advance_into`` needs [-]."""
    return 4 * k.A_T.shape[0] + 2 * N_TYRE_INPUTS + N_TYRE_OUTPUTS


@njit(cache=True)
def _phi1_of_negative(x):
    """phi_1(-x) = (1 - exp(-x)) / x for x >= 0 [-] (``steppers.phi1_of_negative``)."""
    if x > 1e-12:
        return -math.expm1(-x) / x
    return 1.0 - 0.5 * x


@njit(cache=True)
def _sign(x):
    """np.sign of a float."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 * x  # 0, or NaN for NaN


@njit(cache=True)
def _friction_over(friction, angle, rate, angle_end, rate_end, h, sigma, gain):
    """(end, mean) of the rack friction torque [N m] over a step (``NonlinearStepper._friction_over``)."""
    reverses = rate * rate_end < 0.0
    first = h * rate / (rate - rate_end) if reverses else h
    turn = angle + 0.5 * first * rate if reverses else angle_end
    total = 0.0
    for leg in range(2 if reverses else 1):
        duration, travel = (first, turn - angle) if leg == 0 else (h - first, angle_end - turn)
        level = _sign(travel) * (sigma / gain)
        x = gain * abs(travel)
        total += duration * (level - (level - friction) * _phi1_of_negative(x))
        friction = level - (level - friction) * math.exp(-x)
    return friction, total / h


@njit(cache=True)
def actuator_torque(torque, limited, lag, max_rate, h):
    """The applied bar torque [N m] after h [s] of the lag with its rate limit, in closed form
    (``steppers.actuator_torque``)."""
    error = limited - torque
    ramp_s = max(abs(error) - max_rate / lag, 0.0) / max_rate
    ramped = torque + _sign(error) * max_rate * min(ramp_s, h)
    return limited - (limited - ramped) * math.exp(-lag * max(h - ramp_s, 0.0))


@njit(cache=True)
def _advance_exponential(z, torque, command, target, exo_fine, k, work, z_out):
    """``advance_into`` by the exponential integrator (``NonlinearStepper._exponential``, the same steps)."""
    n, n_exo = z.shape[0], k.B_exo_T.shape[0]
    start, end, predicted, current, tyre_held, v, forces = _work_views(work, n)
    Phi_T, P1_T, P2_T, target_map, exo_map = k.Phi_T, k.P1_T, k.P2_T, k.target_map, k.exo_map
    m_state, m_torque, J, B_tyre_T, b_torque = k.tyre_map_state, k.tyre_map_torque, k.tyre_jacobian, k.B_tyre_T, \
        k.b_torque
    static_load, cornering, camber, c2, static_law = (k.static_load_n, k.cornering_n_per_rad, k.camber_n_per_rad,
                                                      k.c2_n, k.static_law)
    mu, shape, curvature = k.friction, k.shape, k.curvature
    trail, camber_trail = k.pneumatic_trail_m, k.camber_thrust_trail_m
    m_target, m_exo, slip_held, slip_ramp = k.tyre_map_target, k.tyre_map_exo, k.slip_held, k.slip_ramp
    angle, rate, friction = k.angle_index, k.rate_index, k.friction_index
    sigma, gain, h = k.friction_stiffness, k.dahl_gain_per_rad, k.h_s
    limited = _clip(command, -k.max_torque_nm, k.max_torque_nm)
    for i in range(n):
        current[i] = z[i]
    for s in range(k.substeps):
        torque_end = actuator_torque(torque, limited, k.lag_rate_per_s, k.max_rate_nm_per_s, h)
        for i in range(N_TYRE_INPUTS):  # target * tyre_map_target + exo @ tyre_map_exo, held over the substep
            acc = 0.0
            for e in range(n_exo):
                acc += exo_fine[s, e] * m_exo[e, i]
            tyre_held[i] = target * m_target[i] + acc
        for phase in range(2):  # the residual at the substep's start, the prediction, the residual at its end
            src, tq, out = (current, torque, start) if phase == 0 else (predicted, torque_end, end)
            _tyre_inputs_into(src, tq, tyre_held, m_state, m_torque, v)  # (F(v) - v @ J) @ B_tyre^T + tq b_torque
            for w in range(4):
                forces[w], forces[4 + w] = _wheel_force(v[w], v[4 + w], static_load[w] + v[8 + w], static_load[w],
                                                        cornering[w], camber[w], c2[w], static_law[w], mu, shape,
                                                        curvature, trail, camber_trail)
            for i in range(N_TYRE_INPUTS):
                vi = v[i]
                for o in range(N_TYRE_OUTPUTS):
                    forces[o] -= vi * J[i, o]
            for r in range(n):
                out[r] = tq * b_torque[r]
            for o in range(N_TYRE_OUTPUTS):
                fo = forces[o]
                for r in range(n):
                    out[r] += fo * B_tyre_T[o, r]
            if phase == 1:
                break
            for r in range(n):  # exp(L h) z + h phi_1(L h) (start + target and road parts)
                predicted[r] = target * target_map[r]
            for e in range(n_exo):
                u = exo_fine[s, e]
                if u != 0.0:
                    for r in range(n):
                        predicted[r] += u * exo_map[e, r]
            for c in range(n):
                zc, sc = current[c], start[c]
                for r in range(n):
                    predicted[r] += zc * Phi_T[c, r] + sc * P1_T[c, r]
        for c in range(n):
            d = end[c] - start[c]
            for r in range(n):
                predicted[r] += d * P2_T[c, r]
        if gain != 0.0:
            f0, a0, w0 = current[friction], current[angle], current[rate]
            held, ramp = 0.0, 0.0
            for _ in range(SLIP_ITERATIONS):
                a1 = predicted[angle] + held * slip_held[angle] + ramp * slip_ramp[angle]
                w1 = predicted[rate] + held * slip_held[rate] + ramp * slip_ramp[rate]
                f1, mean = _friction_over(f0, a0, w0, a1, w1, h, sigma, gain)
                slip_end = f1 - (f0 + sigma * (a1 - a0))
                slip_mean = mean - (f0 + sigma * h * (w0 / 3 + w1 / 6))
                held, ramp = 2 * slip_mean - slip_end, 2 * (slip_end - slip_mean)
            for r in range(n):
                predicted[r] += held * slip_held[r] + ramp * slip_ramp[r]
            predicted[friction] = _friction_over(f0, a0, w0, predicted[angle], predicted[rate], h, sigma, gain)[0]
        for r in range(n):
            current[r] = predicted[r]
        torque = torque_end
    for r in range(n):
        z_out[r] = current[r]
    return torque


@njit(cache=True)
def advance_into(z, torque, command, target, exo_fine, k, work, z_out):
    """One control period of one car into z_out (n,) (which may be z itself); returns the applied torque
    [N m] after it. Arguments as ``advance``; work is a float64 array of ``work_length(k)``.

    Per substep, RK4 over [state, applied torque]: the state derivative z @ A^T + torque * B_torque +
    held + [F_y, M_z] @ B_tyre^T, with the magic-formula forces F_y and the brush trail's moments M_z, plus the
    Dahl law's sliding term
    -sigma |omega| T_f / T_c (Dahl 1968); the torque's rate 2 pi f_bw (command - torque), limited to the
    slew rate. The constants are unpacked once here and the stages' array loops written out: numba
    counts references on every access to an array in the tuple, and a call with many array arguments
    costs about as much as the loop it calls."""
    if k.exponential:
        return _advance_exponential(z, torque, command, target, exo_fine, k, work, z_out)
    A_T, B_torque, B_target, B_exo_T, B_tyre_T = k.A_T, k.B_torque, k.B_target, k.B_exo_T, k.B_tyre_T
    m_state, m_torque, m_target, m_exo = k.tyre_map_state, k.tyre_map_torque, k.tyre_map_target, k.tyre_map_exo
    static_load, cornering, camber, c2, static_law = (k.static_load_n, k.cornering_n_per_rad, k.camber_n_per_rad,
                                                      k.c2_n, k.static_law)
    mu, shape, curvature = k.friction, k.shape, k.curvature
    trail, camber_trail = k.pneumatic_trail_m, k.camber_thrust_trail_m
    lag, max_rate, dahl_gain = k.lag_rate_per_s, k.max_rate_nm_per_s, k.dahl_gain_per_rad
    rate_index, friction_index = k.rate_index, k.friction_index
    n, n_exo = z.shape[0], B_exo_T.shape[0]
    held, z_stage, z_dot, total, tyre_held, v, forces = _work_views(work, n)
    for i in range(n):
        z_out[i] = z[i]
    limited = _clip(command, -k.max_torque_nm, k.max_torque_nm)
    h = k.h_s
    half = 0.5 * h
    sixth = h / 6
    for s in range(k.substeps):
        for i in range(n):  # inputs held over the substep: exo @ B_exo_T + target * B_target
            acc = 0.0
            for e in range(n_exo):
                acc += exo_fine[s, e] * B_exo_T[e, i]
            held[i] = acc + target * B_target[i]
        for i in range(N_TYRE_INPUTS):  # target * tyre_map_target + exo @ tyre_map_exo
            acc = 0.0
            for e in range(n_exo):
                acc += exo_fine[s, e] * m_exo[e, i]
            tyre_held[i] = target * m_target[i] + acc
        for i in range(n):
            z_stage[i] = z_out[i]
        torque_stage = torque
        rate_total = 0.0
        for stage in range(4):  # RK4: total accumulates k1 + 2 k2 + 2 k3 + k4 in that order
            _tyre_inputs_into(z_stage, torque_stage, tyre_held, m_state, m_torque, v)
            for w in range(4):
                forces[w], forces[4 + w] = _wheel_force(v[w], v[4 + w], static_load[w] + v[8 + w], static_load[w],
                                                        cornering[w], camber[w], c2[w], static_law[w], mu, shape,
                                                        curvature, trail, camber_trail)
            for i in range(n):  # z @ A_T + torque * B_torque + held + forces @ B_tyre_T
                z_dot[i] = 0.0
            for j in range(n):
                zj = z_stage[j]
                for i in range(n):
                    z_dot[i] += zj * A_T[j, i]
            for i in range(n):
                acc = 0.0
                for w in range(N_TYRE_OUTPUTS):
                    acc += forces[w] * B_tyre_T[w, i]
                z_dot[i] = z_dot[i] + torque_stage * B_torque[i] + held[i] + acc
            if dahl_gain != 0.0:  # sliding rack friction (``steering.dahl_correction``)
                z_dot[friction_index] += -dahl_gain * abs(z_stage[rate_index]) * z_stage[friction_index]
            rate = _clip(lag * (limited - torque_stage), -max_rate, max_rate)  # actuator lag and slew rate
            if stage == 0:
                rate_total = rate
                for i in range(n):
                    total[i] = z_dot[i]
                    z_stage[i] = z_out[i] + half * z_dot[i]
                torque_stage = torque + half * rate
            elif stage < 3:
                rate_total = rate_total + 2 * rate
                step = half if stage == 1 else h
                for i in range(n):
                    total[i] = total[i] + 2 * z_dot[i]
                    z_stage[i] = z_out[i] + step * z_dot[i]
                torque_stage = torque + step * rate
            else:
                rate_total = rate_total + rate
                for i in range(n):
                    z_out[i] = z_out[i] + sixth * (total[i] + z_dot[i])
        torque = torque + sixth * rate_total
    return torque


@njit(cache=True)
def advance(z, torque, command, target, exo_fine, k):
    """One control period of one car (``NonlinearStepper.transition``): the state (n,) and applied bar
    torque [N m] after it, from state z (n,) and applied torque [N m], under the commanded torque [N m]
    and the driver's target angle [rad] held over it, with the car's exogenous inputs of this control
    step per substep, exo_fine (substeps, n_exo); k the constants (``NonlinearConstants``)."""
    z_next = np.empty(z.shape[0])
    work = np.empty(work_length(k))
    torque_next = advance_into(z, torque, command, target, exo_fine, k, work, z_next)
    return z_next, torque_next


@njit(cache=True)
def advance_cars(z, torque, command, target, exo_fine, steps, k):
    """``NonlinearStepper.transition`` compiled: one control period of every car, a pure function. z (N, n)
    and torque [N m] (N,) are the states and applied torques, command [N m] and target [rad] (N,) the
    commanded torque and the driver's target held over the period, exo_fine (N, K + 1, substeps, n_exo) the
    cars' exogenous inputs and steps (N,) each car's control step in it. Returns (z_next, torque_next)."""
    num_cars, n = z.shape
    z_next = np.empty((num_cars, n))
    torque_next = np.empty(num_cars)
    work = np.empty(work_length(k))
    for car in range(num_cars):
        torque_next[car] = advance_into(z[car], torque[car], command[car], target[car], exo_fine[car, steps[car]], k,
                                        work, z_next[car])
    return z_next, torque_next
