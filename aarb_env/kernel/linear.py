"""The compiled env step: one loop over the cars per fidelity, with numba (``njit``, cached on disk).

One call does what the numpy reference (``Fleet.step`` with ``backend="numpy"``) does for a control period:
the action to a torque, the driver's delayed target (``Simulator._driver_target``), the plant's period
(exact ZOH on the linear fidelities, ``steppers.LinearStepper``; RK4 with the magic formula, the Dahl
friction and the actuator on ``nonlinear``, ``kernel_nonlinear``), the signals the episode logic reads
(one map of the extended parts vector, ``Simulator.readout_map``), the cost terms and the termination
price (``rewards.CostModel``), the episode end (``termination``) and the observation
(``observation.ObservationModel``). Same arithmetic, same order, float64: the two agree to ~1e-12.

Sources of derived entries (``SOURCE_*``): a signal column of the readout is >= 0; the codes below stand
for what the fleet computes.

The two step loops repeat their few lines of bookkeeping around the period on purpose, and hand the cars' parts
vectors to one call of the shared episode logic per step: a helper called per car with the argument tuples
costs more than the work it does (numba counts a reference for every array it passes, per call).

numba caches each function by its own file; ``kernel_cache.drop_stale`` (run when ``kernel_nonlinear`` is
imported, before this module's loops are compiled) drops the cache when either file changed, so that
``step_nonlinear`` never keeps the old code of the functions it inlines.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from aarb_env.kernel.nonlinear import N_TYRE_OUTPUTS, advance_into, held_tyre_inputs_into, tyre_forces, work_length

FAST = {"reassoc", "contract", "nsz"}
"""Floating-point licences of the compiled loops: reassociated sums (SIMD) and fused multiply-adds; never
'nnan'/'ninf' (divergence is detected by NaN, inf and ``aarb_env.physics.simulator.DIVERGENCE_BOUND``)."""

SOURCE_YAW_RATE_ERROR = -1
"""yaw_rate - yaw_rate_ref [rad/s]."""
SOURCE_YAW_RATE_ERROR_INTEGRAL = -2
"""Its integral over the episode [rad]."""
SOURCE_PREVIOUS_ACTION = -3
"""The previous action [-]."""
SOURCE_ROLL_TORQUE_RATE = -4
"""The commanded torque's rate [N m/s]."""

LOGIC_CONSTANTS = ("dt", "r_min", "termination_penalty", "roll_limit_rad", "lane_limit_m", "observation_bound",
                   "divergence_bound")
"""The float64 constants of the episode logic, in order."""
LOGIC_COLUMNS = ("yaw_rate", "yaw_rate_ref", "roll", "lateral_deviation")
"""The readout columns the episode logic needs by name, in order."""


@njit(cache=True, fastmath=FAST, inline="always")
def _driver_target(i, z, k, in_loop, delay_steps, driver_gain, curvature_gain, curvature_ahead, delay_line):
    """The path layer's target over the coming period [rad], ``delay_steps`` periods late (the delay line
    advances); 0 hands off. ``driver_gain`` (n,), ``curvature_gain`` and ``delay_steps`` are car i's."""
    if not in_loop:
        return 0.0
    now = 0.0
    for j in range(z.shape[0]):
        now += z[j] * driver_gain[j]
    now += curvature_gain * curvature_ahead[i, k]
    if delay_steps == 0:
        return now
    slot = k % delay_steps
    late = delay_line[i, slot]
    delay_line[i, slot] = now
    return late


@njit(cache=True, fastmath=FAST, inline="always")
def _current_target(i, z, k, in_loop, delay_steps, driver_gain, curvature_gain, curvature_ahead, delay_line):
    """The target the arm pulls towards from now on (signals are read at the start of a period)."""
    if not in_loop:
        return 0.0
    if delay_steps > 0:
        return delay_line[i, k % delay_steps]
    now = 0.0
    for j in range(z.shape[0]):
        now += z[j] * driver_gain[j]
    return now + curvature_gain * curvature_ahead[i, k]


@njit(cache=True, fastmath=FAST)
def _episode_logic(actions, max_torque, parts, readout, simulator, model_of_car, logic, fleet, out):
    """The episode logic of every car after its period, from the cars' extended parts vectors (N, parts):
    signals, cost, end, reward and observation. Called once per step with the whole fleet (a call per car
    with these arguments costs more than the logic itself)."""
    readout, read_columns, read_counts = readout
    step_index, num_steps, diverged = simulator
    logic_constants, logic_columns, term_sources, term_weights, term_scales, observation_sources, inverse_scales, \
        preview, preview_on = logic
    previous_action, previous_torque, yaw_rate_error_integral, reference_cost, episode_cost = fleet
    obs, reward, terminated, truncated, cost, term_cost = out
    dt, r_min, penalty, bound = logic_constants[0], logic_constants[1], logic_constants[2], logic_constants[5]
    n_signals = observation_sources.shape[0]
    y = np.empty(readout.shape[1])
    for i in range(actions.shape[0]):
        row = model_of_car[i]
        action = min(max(actions[i], -1.0), 1.0)
        torque = action * max_torque[i]
        torque_rate = (torque - previous_torque[i]) / dt
        k = step_index[i]
        for c in range(y.shape[0]):  # the map's nonzero entries only
            acc = 0.0
            for t in range(read_counts[c]):
                p = read_columns[c, t]
                acc += parts[i, p] * readout[row, c, p]
            y[c] = acc
        yaw_rate_error = y[logic_columns[0]] - y[logic_columns[1]]
        yaw_rate_error_integral[i] += yaw_rate_error * dt
        previous_action[i] = action
        previous_torque[i] = torque
        total = 0.0
        for t in range(term_sources.shape[0]):
            source = term_sources[t]
            if source == SOURCE_YAW_RATE_ERROR:
                value = yaw_rate_error
            elif source == SOURCE_ROLL_TORQUE_RATE:
                value = torque_rate
            else:
                value = y[source]
            ratio = value / term_scales[t]
            term_cost[i, t] = dt * term_weights[t] * (ratio * ratio)
            total += term_cost[i, t]
        ended = diverged[i] or not np.isfinite(total)
        if ended:
            total = -r_min
        ended = (ended or abs(y[logic_columns[2]]) > logic_constants[3]
                 or abs(y[logic_columns[3]]) > logic_constants[4])
        terminated[i] = ended
        truncated[i] = k >= num_steps[i] and not ended
        cost[i] = total
        episode_cost[i] += total
        reward[i] = (-total + (penalty if ended else 0.0)) / reference_cost[i]
        for e in range(obs.shape[1]):
            if e < n_signals:
                source = observation_sources[e]
                if source >= 0:
                    value = y[source]
                elif source == SOURCE_YAW_RATE_ERROR:
                    value = yaw_rate_error
                elif source == SOURCE_YAW_RATE_ERROR_INTEGRAL:
                    value = yaw_rate_error_integral[i]
                else:
                    value = previous_action[i]
            elif preview_on:
                value = preview[i, min(k, preview.shape[1] - 1), e - n_signals]
            else:
                value = 0.0
            value *= inverse_scales[e]
            if value > bound:
                value = bound
            elif value < -bound:
                value = -bound
            elif value != value:  # NaN, which only a diverged state gives
                value = 0.0
            obs[i, e] = value


@njit(cache=True, fastmath=FAST)
def step_linear(actions, max_torque, simulator, model, readout, logic, fleet, out):
    """One control period of every car on a linear fidelity (see the module doc). ``simulator``: (state,
    roll_torque, roll_torque_command, step_index, num_steps, diverged, delay_line, forcing, exo,
    yaw_rate_ref, curvature_ahead); ``model``: per-model rows of (Phi, Gamma, driver_gain, curvature_gain,
    delay_steps), the driver mode (in_loop) and each car's row (model_of_car); ``readout``: the per-model
    maps (models, signals, parts) with each signal's nonzero columns and their count
    (``Simulator.readout_map``); ``logic``: (constants, columns, term_sources, term_weights, term_scales,
    observation_sources, inverse_scales, preview, preview_on); ``fleet``: (previous_action,
    previous_torque, yaw_rate_error_integral, reference_cost, episode_cost); ``out``: (obs, reward,
    terminated, truncated, cost, term_cost, target, parts): each car's extended parts vector after the
    period goes to parts (N, parts), what its signals are read from. The actions are clipped to [-1, 1];
    False (and nothing stepped) if one is not finite."""
    state, roll_torque, command, step_index, num_steps, diverged, delay_line, forcing, exo, yaw_ref, curvature = \
        simulator
    Phis, Gammas, driver_gains, curvature_gains, delays, in_loop, model_of_car = model
    target_out, parts = out[6], out[7]
    for i in range(actions.shape[0]):
        if not np.isfinite(actions[i]):
            return False  # nothing stepped: the caller names the bad action
    num_cars, n = state.shape
    n_exo = exo.shape[2]
    capacity = exo.shape[1]
    dt, bound = logic[0][0], logic[0][6]
    z_next = np.empty(n)
    for i in range(num_cars):
        row = model_of_car[i]
        torque = min(max(actions[i], -1.0), 1.0) * max_torque[i]
        k = min(step_index[i], capacity - 1)
        z = state[i]
        driver_gain, curvature_gain, delay_steps = driver_gains[row], curvature_gains[row], delays[row]
        target = _driver_target(i, z, k, in_loop, delay_steps, driver_gain, curvature_gain, curvature, delay_line)
        command[i] = torque
        for r in range(n):  # z[k+1] = Phi z + Gamma [torque, target] + forcing[k]
            acc = 0.0
            for c in range(n):
                acc += z[c] * Phis[row, r, c]
            z_next[r] = acc + (torque * Gammas[row, r, 0] + target * Gammas[row, r, 1]) + forcing[i, k, r]
        finite = True
        for r in range(n):
            z[r] = z_next[r]
            finite = finite and abs(z_next[r]) < bound  # False for NaN: diverged
        roll_torque[i] = torque
        step_index[i] += 1
        diverged[i] = diverged[i] or not finite
        k = min(step_index[i], capacity - 1)
        now = _current_target(i, z, k, in_loop, delay_steps, driver_gain, curvature_gain, curvature, delay_line)
        target_out[i] = now
        for r in range(n):
            parts[i, r] = z[r]
        parts[i, n], parts[i, n + 1] = torque, now
        for e in range(n_exo):
            parts[i, n + 2 + e] = exo[i, k, e]
        m = n + 2 + n_exo
        parts[i, m], parts[i, m + 1], parts[i, m + 2], parts[i, m + 3] = torque, yaw_ref[i, k], step_index[i] * dt, 1.0
    _episode_logic(actions, max_torque, parts, readout, (step_index, num_steps, diverged), model_of_car, logic, fleet,
                   out[:6])
    return True


@njit(cache=True, fastmath=FAST)
def step_nonlinear(actions, max_torque, simulator, model, plants, readout, logic, fleet, out):
    """One control period of every car on the nonlinear fidelity: ``step_linear``'s arguments, with the
    simulator's forcing replaced by the exogenous inputs per substep (N, K + 1, substeps, n_exo), ``model``
    the driver's per-model rows (driver_gain, curvature_gain, delay_steps), in_loop and model_of_car, and
    ``plants`` the nonlinear plants' constants per model (a list of ``kernel_nonlinear.NonlinearConstants``,
    of one vehicle or one per car); the tyre forces join the readout's parts."""
    for i in range(actions.shape[0]):
        if not np.isfinite(actions[i]):
            return False  # nothing stepped: the caller names the bad action
    state, roll_torque, command, step_index, num_steps, diverged, delay_line, exo_fine, exo, yaw_ref, curvature = \
        simulator
    driver_gains, curvature_gains, delays, in_loop, model_of_car = model
    target_out, parts = out[6], out[7]
    num_cars, n = state.shape
    n_exo = exo.shape[2]
    capacity = exo.shape[1]
    dt, bound = logic[0][0], logic[0][6]
    held = np.zeros(12)
    work = np.empty(work_length(plants[0]))
    for i in range(num_cars):
        row = model_of_car[i]
        plant = plants[row]
        driver_gain, curvature_gain, delay_steps = driver_gains[row], curvature_gains[row], delays[row]
        torque = min(max(actions[i], -1.0), 1.0) * max_torque[i]
        k = min(step_index[i], capacity - 1)
        z = state[i]
        target = _driver_target(i, z, k, in_loop, delay_steps, driver_gain, curvature_gain, curvature, delay_line)
        command[i] = torque
        applied = advance_into(z, roll_torque[i], torque, target, exo_fine[i, k], plant, work, z)
        finite = True
        for r in range(n):
            finite = finite and abs(z[r]) < bound  # False for NaN: diverged
        roll_torque[i] = applied
        step_index[i] += 1
        diverged[i] = diverged[i] or not finite
        k = min(step_index[i], capacity - 1)
        now = _current_target(i, z, k, in_loop, delay_steps, driver_gain, curvature_gain, curvature, delay_line)
        target_out[i] = now
        for r in range(n):
            parts[i, r] = z[r]
        parts[i, n], parts[i, n + 1] = applied, now
        for e in range(n_exo):
            parts[i, n + 2 + e] = exo[i, k, e]
        held_tyre_inputs_into(now, exo[i, k], plant, held)
        forces = tyre_forces(z, applied, held, plant)
        m = n + 2 + n_exo
        for w in range(N_TYRE_OUTPUTS):
            parts[i, m + w] = forces[w]
        m += N_TYRE_OUTPUTS
        parts[i, m], parts[i, m + 1], parts[i, m + 2], parts[i, m + 3] = torque, yaw_ref[i, k], step_index[i] * dt, 1.0
    _episode_logic(actions, max_torque, parts, readout, (step_index, num_steps, diverged), model_of_car, logic, fleet,
                   out[:6])
    return True


@njit(cache=True, fastmath=FAST)
def fold_forcing(exo_fine, forcing_map, out):
    """out[k] = exo_fine[k].ravel() @ forcing_map for every control step k: the exogenous inputs of a period's
    substeps folded into one forcing (``steppers.LinearStepper``). A plain loop, one thread: the product is
    small, and a threaded BLAS call once per episode waits milliseconds for its threads on a busy machine."""
    steps = exo_fine.shape[0]
    inputs = exo_fine.shape[1] * exo_fine.shape[2]
    flat = exo_fine.reshape(steps, inputs)
    for k in range(steps):
        for r in range(forcing_map.shape[1]):
            out[k, r] = 0.0
        for j in range(inputs):
            u = flat[k, j]
            if u != 0.0:
                for r in range(forcing_map.shape[1]):
                    out[k, r] += u * forcing_map[j, r]


@njit(cache=True, fastmath=FAST)
def linear_response(Phi, forcing, output_state, output_exo, exo, out):
    """out[k] = output_state . z[k] + output_exo . exo[k] along z[0] = 0, z[k+1] = Phi z[k] + forcing[k]: one
    output of a linear car under its exogenous inputs alone (no torque, no driver target), for every control
    step k of ``out``; what defines a hands-off lane (``Simulator._passive_yaw_rates``)."""
    n = Phi.shape[0]
    z = np.zeros(n)
    z_next = np.zeros(n)
    for k in range(out.shape[0]):
        acc = 0.0
        for r in range(n):
            acc += output_state[r] * z[r]
        for e in range(exo.shape[1]):
            acc += output_exo[e] * exo[k, e]
        out[k] = acc
        for r in range(n):
            total = 0.0
            for c in range(n):
                total += z[c] * Phi[r, c]
            z_next[r] = total + forcing[k, r]
        for r in range(n):
            z[r] = z_next[r]
