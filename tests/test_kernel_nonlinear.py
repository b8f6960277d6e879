"""The compiled nonlinear plant (``kernel_nonlinear``) against its numpy reference
(``NonlinearStepper.transition`` and ``_tyre_forces_from``), by either integrator: one car at a time against
the batched call, on the exogenous inputs of loaded episodes (bump, bank, corner, gust; driver in the loop and
hands off),
from random states that reach the nonlinearities (tyres past their peak, a lifted wheel, sliding rack
friction, a saturated and a rate-limited actuator), for the preset and randomised vehicles."""

from dataclasses import replace

import numpy as np
import pytest
from mutation import shared_scope

from aarb_env.kernel import nonlinear as kn
from aarb_env.physics.scenarios import make_scenario
from aarb_env.physics.simulator import Simulator
from aarb_env.physics.steppers import INTEGRATORS
from aarb_env.physics.vehicle import WHEELS, ActuatorParams, preset

SCENARIOS = ("bump", "bank", "corner", "gust")
DRIVERS = ("in_loop", "hands_off")
CARS_PER_SCENARIO = 6
RTOL = 1e-10

STATE_SCALES = {
    "z": 0.02, "z_dot": 0.2, "pitch": 0.01, "pitch_rate": 0.1, "roll": 0.03, "roll_rate": 0.3,
    "zu_fl": 0.01, "zu_fr": 0.01, "zu_rl": 0.01, "zu_rr": 0.01,
    "zu_fl_dot": 0.3, "zu_fr_dot": 0.3, "zu_rl_dot": 0.3, "zu_rr_dot": 0.3,
    "v_y": 1.0, "yaw_rate": 0.2, "steering_wheel_angle": 0.5, "steering_wheel_rate": 1.0,
    "lateral_deviation": 0.5, "heading": 0.05,
}
"""Spread of the random states [state units]; the rack friction is drawn within its Coulomb level."""
LARGE = {"zu_fl": 0.03, "zu_rr": 0.03, "v_y": 4.0, "steering_wheel_angle": 3.0}
"""Spreads of the cars drawn large [state units]: wheels lift (k_t * 0.03 m > F_z0), tyres pass their peak."""


@pytest.fixture(scope=shared_scope)
def preset_lanes():
    """The hands-off lanes of the preset car per scenario (its passive path: simulated once, then reused)."""
    sim = Simulator(preset(), "nonlinear", "hands_off", num_cars=len(SCENARIOS))
    sim.reset([make_scenario(name, np.random.default_rng(i)) for i, name in enumerate(SCENARIOS)])
    return [sim.passive_yaw_rate(c) for c in range(len(SCENARIOS))]


def _loaded(params, driver, lanes, integrator="exponential"):
    """A nonlinear simulator with CARS_PER_SCENARIO cars on each scenario (hands off on the given lanes)."""
    cars = CARS_PER_SCENARIO * len(SCENARIOS)
    sim = Simulator(params, "nonlinear", driver, num_cars=cars, integrator=integrator)
    scenarios = [make_scenario(SCENARIOS[c % len(SCENARIOS)], np.random.default_rng(c % len(SCENARIOS)))
                 for c in range(cars)]
    passive = [lanes[c % len(SCENARIOS)] if driver == "hands_off" else None for c in range(cars)]
    sim.reset(scenarios, passive_yaw_rates=passive)
    return sim


def _draw(sim, rng):
    """Random states, applied torques [N m], commands [N m], targets [rad] and control steps: steps where
    the road, wind or hand torque act (three cars in four), any step of the episode otherwise."""
    N, names = sim.num_cars, sim.state_names
    scales = np.array([STATE_SCALES.get(name, 0.0) for name in names])
    z = rng.normal(size=(N, len(names))) * scales
    large = rng.random(N) < 0.3
    for name, scale in LARGE.items():
        z[large, names.index(name)] = rng.normal(size=large.sum()) * scale
    friction = sim.params.steering.friction_torque_nm
    z[:, names.index("steering_friction_torque")] = rng.uniform(-1.0, 1.0, N) * friction
    a = sim.params.actuator
    torque = rng.uniform(-1.2, 1.2, N) * a.max_roll_torque_nm
    command = rng.uniform(-2.0, 2.0, N) * a.max_roll_torque_nm
    # the target near the wheel: the arm (1000 N m/rad) would whip the wheel past ~5 rad/s within a substep,
    # where explicit RK4 at 1 ms is unstable on the Dahl law's sliding term (sigma |omega| / T_c)
    target = z[:, names.index("steering_wheel_angle")] + rng.normal(size=N) * 0.01
    exo_fine = sim._inputs
    k = np.empty(N, dtype=np.int64)
    for car in range(N):
        n_steps = int(sim.num_steps[car])
        active = np.flatnonzero(np.abs(exo_fine[car, :n_steps + 1]).max(axis=(1, 2)) > 0)
        k[car] = rng.choice(active) if active.size and rng.random() < 0.75 else rng.integers(n_steps + 1)
    return z, torque, command, target, k


def _reached(sim, z, torque, command, target, k):
    """Which nonlinearities the draws reach, per car (numpy reference arithmetic)."""
    st, p = sim.stepper, sim.params
    exo = sim._inputs[np.arange(sim.num_cars), k, 0]
    held = target[:, None] * st._tyre_map_target + exo @ st._tyre_map_exo
    v = z @ st._tyre_map_state + torque[:, None] * st._tyre_map_torque + held
    slip, load = v[:, 0:4], st._static_loads + v[:, 8:12]
    zero = np.zeros_like(slip)
    past_peak = np.abs(st.tyres.force(1.001 * slip, zero, load)) < np.abs(st.tyres.force(slip, zero, load))
    a, coulomb = p.actuator, p.steering.friction_torque_nm
    limited = np.clip(command, -a.max_roll_torque_nm, a.max_roll_torque_nm)
    rate = z[:, sim.state_names.index("steering_wheel_rate")]
    friction = z[:, sim.state_names.index("steering_friction_torque")]
    return {
        "tyre past its peak": (past_peak & (load > 0)).any(axis=1),
        "lifted wheel": (load < 0).any(axis=1),
        "sliding friction": (coulomb > 0) & (np.abs(rate) > 0.5) & (np.abs(friction) > 0.5 * coulomb),
        "saturated command": np.abs(command) > a.max_roll_torque_nm,
        "rate limit": np.abs(2 * np.pi * a.bandwidth_hz * (limited - torque)) > a.max_roll_torque_rate_nm_per_s,
    }


def _assert_close(actual, desired, names):
    """Equal to RTOL relative, a column's entries near 0 (where rounding cancels) to RTOL of its largest."""
    size = np.abs(desired).max(axis=0)
    for column, name in enumerate(names):
        np.testing.assert_allclose(actual[:, column], desired[:, column], rtol=RTOL, atol=RTOL * size[column],
                                   err_msg=name)


def _assert_kernel_is_reference(sim, rng):
    """advance and tyre_forces, car by car, equal the stepper's batched numpy call."""
    st = sim.stepper
    constants = st.kernel_constants()
    z, torque, command, target, k = _draw(sim, rng)
    inputs_k = sim._inputs[np.arange(sim.num_cars), k]
    z_ref, torque_ref = st.transition(z, torque, command, target, inputs_k)
    assert np.isfinite(z_ref).all()
    exo = sim._exo[np.arange(sim.num_cars), k]
    forces_ref = st.output_parts(z, torque, target, exo)[0]
    z_next, torque_next, forces = np.empty_like(z_ref), np.empty_like(torque_ref), np.empty_like(forces_ref)
    for car in range(sim.num_cars):
        z_next[car], torque_next[car] = kn.advance(z[car], torque[car], command[car], target[car],
                                                   sim._inputs[car, k[car]], constants)
        held = kn.held_tyre_inputs(target[car], exo[car], constants)
        forces[car] = kn.tyre_forces(z[car], torque[car], held, constants)
    _assert_close(z_next, z_ref, sim.state_names)
    _assert_close(torque_next[:, None], torque_ref[:, None], ["roll_torque"])
    _assert_close(forces, forces_ref, [f"lateral_force_{w}" for w in WHEELS])
    # the batched compiled transition (what the iterative LQR steps on the numba backend)
    z_batch, torque_batch = st.transition(z, torque, command, target, inputs_k, compiled=True)
    np.testing.assert_array_equal(z_batch, z_next)
    np.testing.assert_array_equal(torque_batch, torque_next)
    return _reached(sim, z, torque, command, target, k)


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("driver", DRIVERS)
def test_advance_and_tyre_forces_are_the_numpy_reference(driver, integrator, preset_lanes):
    rng = np.random.default_rng(13)
    sim = _loaded(preset(), driver, preset_lanes, integrator)
    reached = _assert_kernel_is_reference(sim, rng)
    for what, cars in reached.items():
        assert cars.any(), f"no draw reached: {what}"


@pytest.mark.parametrize("seed", range(4))
def test_randomised_vehicles_step_as_the_reference(seed, preset_lanes):
    """Mass, CoG height, actuator and kinematic setup drawn; seed 1 has no rack friction (T_c = sigma = 0)."""
    rng = np.random.default_rng(100 + seed)
    base = preset(setup="setup2" if seed % 2 else "setup1")
    params = base.with_changes(
        mass_kg=rng.uniform(1200.0, 2600.0), cog_height_m=rng.uniform(0.45, 0.7),
        actuator=ActuatorParams(max_roll_torque_nm=rng.uniform(1000.0, 3000.0), bandwidth_hz=rng.uniform(3.0, 20.0),
                                max_roll_torque_rate_nm_per_s=rng.uniform(5e3, 4e4)))
    if seed == 1:
        params = params.with_changes(steering=replace(params.steering, friction_torque_nm=0.0,
                                                      friction_stiffness_nm_per_rad=0.0))
        assert params.steering.friction_torque_nm == 0.0 and params.steering.friction_stiffness_nm_per_rad == 0.0
    driver = DRIVERS[seed // 2]
    sim = _loaded(params, driver, preset_lanes)
    assert sim.stepper.kernel_constants().dahl_gain_per_rad == (0.0 if seed == 1 else 500.0)
    _assert_kernel_is_reference(sim, rng)


def test_a_stretch_of_each_episode_steps_as_the_reference(preset_lanes):
    """100 control periods from each event's start, state fed back, under a random command and a smooth
    target (a sine from 0): the kernel's path stays on the reference's; advance_into in place gives
    advance's numbers."""
    rng = np.random.default_rng(7)
    for driver in DRIVERS:
        sim = Simulator(preset(), "nonlinear", driver, num_cars=len(SCENARIOS))
        sim.reset([make_scenario(name, np.random.default_rng(i)) for i, name in enumerate(SCENARIOS)],
                  passive_yaw_rates=preset_lanes if driver == "hands_off" else None)
        st, constants = sim.stepper, sim.stepper.kernel_constants()
        k = np.array([np.flatnonzero(np.abs(sim._inputs[c]).max(axis=(1, 2)) > 0)[0] for c in range(sim.num_cars)])
        z, torque = np.zeros((sim.num_cars, len(sim.state_names))), np.zeros(sim.num_cars)
        z_kernel, torque_kernel = z.copy(), torque.copy()
        work = np.empty(kn.work_length(constants))
        frequency_hz = rng.uniform(0.2, 2.0, sim.num_cars)
        size = np.zeros(len(sim.state_names))  # each state's largest magnitude over the stretch
        for step in range(100):
            command = rng.uniform(-2500.0, 2500.0, sim.num_cars)
            target = 0.05 * np.sin(2 * np.pi * frequency_hz * step * sim.dt)
            z, torque = st.transition(z, torque, command, target, sim._inputs[np.arange(sim.num_cars), k])
            for car in range(sim.num_cars):
                exo = sim._inputs[car, k[car]]
                z_next, torque_next = kn.advance(z_kernel[car], torque_kernel[car], command[car], target[car], exo,
                                                 constants)
                torque_kernel[car] = kn.advance_into(z_kernel[car], torque_kernel[car], command[car], target[car],
                                                     exo, constants, work, z_kernel[car])
                np.testing.assert_array_equal(z_kernel[car], z_next)  # the same compiled arithmetic
                assert torque_kernel[car] == torque_next
            k = k + 1
            size = np.maximum(size, np.abs(z).max(axis=0))
        for i, name in enumerate(sim.state_names):  # states the event leaves at rounding level: to their size
            np.testing.assert_allclose(z_kernel[:, i], z[:, i], rtol=RTOL, atol=RTOL * size[i], err_msg=name)
        np.testing.assert_allclose(torque_kernel, torque, rtol=RTOL, atol=0.0)


def test_the_constants_are_built_once_as_contiguous_float64():
    st = Simulator(preset(), "nonlinear").stepper
    constants = st.kernel_constants()
    assert st.kernel_constants() is constants
    assert constants._fields == kn.NonlinearConstants._fields
    for name, value in constants._asdict().items():
        if isinstance(value, np.ndarray):
            assert value.dtype == np.float64 and value.flags["C_CONTIGUOUS"], name
    assert constants.substeps == 10 and constants.h_s * constants.substeps == pytest.approx(0.01, rel=1e-15)


@pytest.mark.slow
@pytest.mark.long
def test_the_nonlinear_floor_is_the_same_with_the_compiled_transition():
    """The iterative LQR steps its linearisation lab with the compiled plant on the numba backend (~6x faster);
    its floor equals the numpy backend's to 1e-6 (the ~1e-12 differences of a step, through the iterations)."""
    import baselines
    from aarb_env.envs.metrics import run_episodes
    from aarb_env.envs.vector import AARBVectorEnv
    from aarb_env.episode.config import make_config
    from agents.envspec import env_kwargs

    costs = {}
    for backend in ("numba", "numpy"):
        config = make_config(scenario="bump", driver="in_loop", fidelity="nonlinear", setup="setup1", normalize=False,
                             info_signals=True, backend=backend)
        venv = AARBVectorEnv(num_envs=1, **env_kwargs(config))
        costs[backend] = run_episodes(venv, baselines.make("clairvoyant", venv), [0])[0]["penalised_cost"]
    assert costs["numba"] == pytest.approx(costs["numpy"], rel=1e-6)
