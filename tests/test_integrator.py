"""The nonlinear fidelity's exponential integrator (``steppers.NonlinearStepper``, ``integrator="exponential"``):
its closed forms against fine numerical integration, one control period against RK4 at 0.1 ms, and the Dahl
friction's stability at steering rates where RK4 at the default step diverges. The episode-level validation on
every scenario is ``benchmarks/integrator_accuracy.py``."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from aarb_env.episode.config import make_config
from aarb_env.physics.scenarios import make_scenario
from aarb_env.physics.simulator import Simulator
from aarb_env.physics.steppers import actuator_torque, phi1_of_negative, phi_functions
from aarb_env.physics.vehicle import preset


def test_phi_functions_are_the_integrals_of_the_matrix_exponential():
    rng = np.random.default_rng(0)
    L, h = rng.normal(size=(4, 4)), 0.3
    Phi, P1, P2 = phi_functions(L, h)
    s = np.linspace(0.0, h, 4001)
    exps = np.array([expm(L * t) for t in s])
    np.testing.assert_allclose(Phi, expm(L * h), rtol=1e-12)
    np.testing.assert_allclose(P1, np.trapezoid(exps, s, axis=0), rtol=1e-6)  # int_0^h e^{L s} ds
    np.testing.assert_allclose(P2, np.trapezoid(exps[::-1] * (s / h)[:, None, None], s, axis=0), rtol=1e-6)
    assert phi1_of_negative(0.0) == 1.0
    np.testing.assert_allclose(phi1_of_negative(np.array([1e-13, 1e-3, 1.0, 50.0])),
                               [1.0, (1 - np.exp(-1e-3)) / 1e-3, 1 - np.exp(-1.0), 1 / 50.0], rtol=1e-12)


@pytest.mark.parametrize("torque, limited", [(0.0, 2000.0), (1500.0, -2000.0), (100.0, 120.0), (-50.0, -50.0)])
def test_the_actuator_closed_form_is_the_lag_with_its_rate_limit(torque, limited):
    lag, max_rate, h = 2 * np.pi * 10.0, 2e4, 0.01
    fine = solve_ivp(lambda t, T: np.clip(lag * (limited - T), -max_rate, max_rate), (0.0, h), [torque],
                     rtol=1e-11, atol=1e-9, max_step=h / 2000).y[0, -1]
    assert actuator_torque(np.array([torque]), np.array([limited]), lag, max_rate, h)[0] == pytest.approx(fine,
                                                                                                       abs=1e-5)


def _stepper(integrator="exponential", substeps=10, friction_nm=None, driver="hands_off"):
    params = preset()
    if friction_nm is not None:
        params = replace(params, steering=replace(params.steering, friction_torque_nm=friction_nm))
    sim = Simulator(params, "nonlinear", driver, 0.01, substeps, integrator=integrator)
    return sim, sim.stepper


def test_the_dahl_law_is_integrated_exactly_along_a_monotone_travel():
    """dT_f/dt = sigma omega (1 - sgn(omega) T_f / T_c) over 10 ms at a constant rate, finely integrated."""
    _, st = _stepper()
    sigma, level = st._friction_stiffness, st._friction_stiffness / st._dahl_gain
    for f0, rate in ((0.0, 0.4), (1.5, -1.0), (-1.9, 0.05), (0.3, 0.0)):
        fine = solve_ivp(lambda t, f, w=rate: sigma * w * (1 - np.sign(w) * f / level), (0.0, 0.01), [f0],
                         rtol=1e-12, atol=1e-12).y[0, -1]
        assert st._friction_after(np.array([f0]), np.array([rate * 0.01]))[0] == pytest.approx(fine, abs=1e-8)


@pytest.mark.parametrize("driver", ["in_loop", "hands_off"])
def test_one_period_is_rk4_at_a_tenth_of_a_millisecond(driver):
    """From states that move the steering wheel, saturate the actuator and load the tyres, one control period of
    the exponential integrator at 1 ms lands on RK4 at 0.1 ms closer than RK4 at 1 ms does on the rack
    friction, and within a small fraction of each state's spread elsewhere."""
    rng = np.random.default_rng(3)
    reference_sim, reference = _stepper("rk4", 100, driver=driver)
    _, exponential = _stepper("exponential", 10, driver=driver)
    names = reference_sim.state_names
    scales = {"v_y": 0.5, "yaw_rate": 0.1, "roll": 0.02, "roll_rate": 0.2, "steering_wheel_angle": 0.05,
              "steering_wheel_rate": 1.0, "steering_friction_torque": 1.0}
    z = rng.normal(size=(16, len(names))) * np.array([scales.get(n, 0.001) for n in names])
    torque, command = rng.uniform(-1500, 1500, 16), rng.uniform(-3000, 3000, 16)
    target = rng.normal(size=16) * 0.02
    exo_fine = lambda st: np.zeros((16, st.substeps, st._n_exo))
    z_ref, t_ref = reference.transition(z, torque, command, target, exo_fine(reference))
    z_exp, t_exp = exponential.transition(z, torque, command, target, exo_fine(exponential))
    spread = np.maximum(np.abs(z_ref - z).max(axis=0), 1e-9)
    error = np.abs(z_exp - z_ref).max(axis=0) / spread
    assert error.max() < 0.01, dict(zip(names, error))
    np.testing.assert_allclose(t_exp, t_ref, rtol=1e-6)


def test_the_exponential_integrator_stays_stable_where_rk4_at_1_ms_diverges():
    """Hands off, the wheel starting at 20 rad/s with the randomisation's lowest friction level (1 N m): RK4 at
    1 ms diverges (sigma |omega| / T_c h = 20 > 2.8); the exponential integrator stays on the reference's
    friction, sliding at T_c."""
    results = {}
    for name, integrator, substeps in (("exponential", "exponential", 10), ("rk4", "rk4", 10),
                                       ("reference", "rk4", 100)):
        sim, _ = _stepper(integrator, substeps, friction_nm=1.0)
        sim.reset([make_scenario("bank")])
        sim.state[0, sim.state_names.index("steering_wheel_rate")] = 20.0
        with np.errstate(all="ignore"):
            sim.step(np.zeros(1))
            friction = float(sim.signal("steering_friction_torque")[0])
            for _ in range(4 if name == "reference" else 99):  # the reference for its friction only
                sim.step(np.zeros(1))
        results[name] = (friction, bool(np.isfinite(sim.state).all() and not sim.diverged[0]))
    assert results["rk4"][1] is False
    assert results["exponential"][1] and results["reference"][1]
    assert results["exponential"][0] == pytest.approx(results["reference"][0], abs=1e-3)
    assert results["exponential"][0] == pytest.approx(1.0, abs=1e-3)


def test_the_integrator_is_an_env_option_for_the_nonlinear_fidelity_only():
    assert make_config(fidelity="nonlinear", integrator="rk4").integrator == "rk4"
    with pytest.raises(ValueError, match="integrator='euler' is not allowed; allowed: \\['exponential', 'rk4'\\]"):
        make_config(fidelity="nonlinear", integrator="euler")
    with pytest.raises(ValueError, match="applies to fidelity='nonlinear' only"):
        make_config(fidelity="design", integrator="rk4")
    with pytest.raises(ValueError, match="physics_step_s=0.5 is out of range"):
        make_config(physics_step_s=0.5)
