"""The plant analysis against the thesis (2.9, 2.11, 3.2, 4.4) and against the assembled model."""

import math
import os
from pathlib import Path

import numpy as np
import pytest
from mutation import shared_scope

from aarb_env import analysis
from aarb_env.physics import assembly, plant
from aarb_env.physics.driver import Driver
from aarb_env.physics.vehicle import preset

THESIS_TXT = Path(os.environ.get("AARB_THESIS_TXT", Path(__file__).resolve().parents[2] / "shared" / "thesis"
                                  / "000_04770ffa29ff0750.txt"))
"""The thesis's text: the project's shared folder beside the clone, or AARB_THESIS_TXT."""


@pytest.fixture(scope=shared_scope)
def report(tmp_path_factory):
    return analysis.analyze("sedan", "setup1", 100.0, out_dir=str(tmp_path_factory.mktemp("analysis")))


def test_poles_of_both_models_are_stable(report):
    reduced, full = report.poles
    assert reduced.num_states == 8 and full.num_states == 16
    assert reduced.all_in_left_half_plane and full.all_in_left_half_plane
    assert len(reduced.modes) == 4 and len(full.modes) == 8  # all complex pairs
    assert {m.motion for m in reduced.modes} == {"heave", "pitch", "roll", "lateral/yaw"}
    roll = next(m for m in reduced.modes if m.motion == "roll")
    # A(6,5) = -186.1, A(6,6) = -10.64 (thesis A.1): f_n = sqrt(186.1)/2pi, zeta = 10.64 / (2 sqrt(186.1))
    assert roll.natural_frequency_hz == pytest.approx(math.sqrt(186.1) / (2 * math.pi), rel=5e-3)
    assert roll.damping_ratio == pytest.approx(10.64 / (2 * math.sqrt(186.1)), rel=5e-3)


def test_reduced_model_is_stabilisable_not_controllable_rank_4(report):
    reduced, full = report.controllability
    assert reduced.rank == 4 and reduced.krylov_rank == 4
    assert reduced.stabilisable and not reduced.controllable
    # the uncontrollable modes are heave and pitch (left-right symmetric; the bar acts antisymmetrically)
    heave_pitch = {round(m.natural_frequency_hz, 6) for m in report.poles[0].modes if m.motion in ("heave", "pitch")}
    assert {round(abs(p) / (2 * math.pi), 6) for p in reduced.uncontrollable_poles} == heave_pitch
    assert reduced.pbh_zero_max < 1e-12 < 1e-6 < reduced.pbh_nonzero_min  # a clear rank decision
    # full model: roll, lateral and the two anti-phase wheel hops are reachable; heave, pitch, in-phase hops not
    assert full.rank == full.krylov_rank == 8 and full.stabilisable and not full.controllable


def test_hinf_norms_match_the_thesis_and_pass_the_small_gain_check(report):
    norms = report.norms
    assert norms.g == pytest.approx(analysis.THESIS_G_HINF, rel=1e-2)
    assert norms.g == pytest.approx(norms.g_published_model, rel=1e-2)
    assert norms.gd_thesis_inputs == pytest.approx(norms.gd_published_model, rel=1e-2)
    assert norms.gd_all_exogenous >= norms.gd_thesis_inputs * (1 - 1e-6)  # more inputs, no smaller norm
    assert norms.small_gain_product < 1 and norms.small_gain_product_all < 1  # eq. 3.10


def test_dc_roll_gain_is_about_minus_85_db(report):
    gains = {g.setup: g for g in report.dc_gains}
    assert set(gains) == {"setup1", "setup2"}
    for g in gains.values():
        assert g.roll_db == pytest.approx(-85.0, abs=2.5)  # thesis 2.11
        assert g.roll_db == pytest.approx(analysis.to_db(g.roll_rad_per_nm))
    assert gains["setup1"].yaw_rate_rad_per_s_per_nm > 0 > gains["setup2"].yaw_rate_rad_per_s_per_nm


def test_bode_pngs_are_written_and_curves_start_at_the_dc_gain(report):
    assert set(report.figures) >= {"bode_roll", "bode_yaw_rate"}
    for path in report.figures.values():
        with open(path, "rb") as f:
            data = f.read()
        assert len(data) > 5000 and data[:8] == b"\x89PNG\r\n\x1a\n"
    gains = {g.setup: g for g in report.dc_gains}
    for curve in report.bode:
        dc = gains[curve.setup].roll_db if curve.output == "roll" else gains[curve.setup].yaw_rate_db
        assert curve.magnitude_db[0] == pytest.approx(dc, abs=0.1)  # 0.01 Hz is quasi-static
        assert curve.frequency_hz.shape == curve.magnitude_db.shape == curve.phase_deg.shape


def test_kc_table_layout(report):
    positive, negative = report.kc_tables
    assert positive.roll_torque_nm == 2000.0 and negative.roll_torque_nm == -2000.0
    assert positive.axes == analysis.KC_AXES and len(analysis.KC_AXES) == 8
    for table in (positive.steering_wheel_torque_nm, positive.yaw_rate_deg_per_s, positive.status,
                  analysis.THESIS_KC_STEERING_WHEEL_TORQUE_NM, analysis.THESIS_KC_YAW_RATE_DEG_PER_S):
        assert len(table) == 8 and all(len(row) == 8 for row in table)
    for i, row in enumerate(positive.axes):
        for j, col in enumerate(positive.axes):
            status = positive.status[i][j]
            value = positive.yaw_rate_deg_per_s[i][j]
            if i != j and row.split()[0] == col.split()[0]:
                assert status == "n/a" and value is None
            else:
                assert status == "value" and value is not None
    assert positive.value("yaw_rate_deg_per_s", "BS base", "BC base") == pytest.approx(
        positive.value("yaw_rate_deg_per_s", "BC base", "BS base"))  # symmetric, as the thesis's


def _thesis_table(lines: list[str], header: str) -> list[list[float]]:
    start = next(i for i, line in enumerate(lines) if line.startswith(header + "\t"))
    return [[float(x) for x in lines[start + 1 + r].split("\t")[1:]] for r in range(8)]


def test_copied_kc_tables_are_the_thesis_tables():
    """Tables 4.1 and 4.2 as printed in the thesis text (l. 1097-1117), every entry."""
    if not THESIS_TXT.exists():
        pytest.skip(f"thesis text not found at {THESIS_TXT} (set AARB_THESIS_TXT)")
    lines = THESIS_TXT.read_text().splitlines()
    assert _thesis_table(lines, "SteerTq") == [list(row) for row in analysis.THESIS_KC_STEERING_WHEEL_TORQUE_NM]
    assert _thesis_table(lines, "YawRate") == [list(row) for row in analysis.THESIS_KC_YAW_RATE_DEG_PER_S]


def test_kc_cells_are_settled_by_the_check_time(report):
    """The table's cells are steady states, and a step from rest is there by 3 s: each parameter alone,
    integrated here with an adaptive Runge-Kutta scheme (scipy's RK45), is within 1e-3 of its cell at 3 s."""
    from scipy.integrate import solve_ivp
    params = preset("sedan", "setup1")
    table = report.kc_tables[0]
    cases = {"BS base": (analysis.kc_variant(params, 1.0, 0.0), {}),
             "BC base": (analysis.kc_variant(params, 0.0, 1.0), {}),
             "toe base": (analysis.kc_variant(params, 0.0, 0.0), {"static_toe_rad": 0.01}),
             "camber base": (analysis.kc_variant(params, 0.0, 0.0), {"static_camber_rad": 0.01})}
    for axis, (car, static) in cases.items():
        sys = analysis.locked_wheel_system(car, car.speed_mps, **static)
        u = np.zeros(sys.ninputs)
        u[0] = 2000.0
        run = solve_ivp(lambda t, x, sys=sys, u=u: sys.A @ x + sys.B @ u, (0.0, 3.0), np.zeros(sys.nstates),
                        method="RK45", rtol=1e-9, atol=1e-12)
        torque, yaw_rate = sys.C @ run.y[:, -1] + sys.D @ u
        assert torque == pytest.approx(table.value("steering_wheel_torque_nm", axis, axis), rel=1e-3), axis
        assert np.degrees(yaw_rate) == pytest.approx(table.value("yaw_rate_deg_per_s", axis, axis), rel=1e-3), axis


def test_bump_steer_dominates_and_grows_with_30_percent(report):
    table = report.kc_tables[0]
    for quantity in ("yaw_rate_deg_per_s", "steering_wheel_torque_nm"):
        bs = table.value(quantity, "BS base", "BS base")
        bs13 = table.value(quantity, "BS +30%", "BS +30%")
        bc = table.value(quantity, "BC base", "BC base")
        assert abs(bs) > abs(bc)
        if quantity == "yaw_rate_deg_per_s":
            assert 1.10 < bs13 / bs < 1.50
            # with bump camber present too (the preset itself against BS +30 %)
            both, both13 = table.value(quantity, "BS base", "BC base"), table.value(quantity, "BS +30%", "BC base")
            assert 1.10 < both13 / both < 1.50
    comparison = report.kc_comparison
    assert comparison.bump_steer_dominates_ours and comparison.bump_steer_dominates_thesis and comparison.agrees
    assert comparison.bs_to_bc_yaw_rate_thesis == pytest.approx(2.2839 / 0.2585)
    assert comparison.bs_to_bc_torque_thesis == pytest.approx(13.2024 / 0.5091)


def test_locked_wheel_hold_torque_keeps_the_free_wheel_at_zero():
    """Independent check of ``locked_wheel_system``: prescribing its hold torque to the hands-off car
    (steering free) leaves the steering wheel at 0 rad in steady state, with the same yaw rate."""
    params = preset("sedan", "setup1")
    hold_nm, yaw_rad_per_s = analysis.step_values(analysis.locked_wheel_system(params, params.speed_mps), 2000.0,
                                                  3.0)[0]
    sys = assembly.vehicle_system(params, params.speed_mps, False, Driver(mode="hands_off"))
    keep = [i for i, s in enumerate(sys.state_labels) if s not in assembly.LANE_STATES]
    inputs = list(sys.input_labels)
    u = np.zeros(len(inputs))
    u[inputs.index("roll_torque")], u[inputs.index("prescribed_hand_torque")] = 2000.0, hold_nm
    x = assembly.steady_state(params, sys.A, sys.B @ u, sys.state_labels)
    states = [sys.state_labels[i] for i in keep]
    assert abs(x[states.index("steering_wheel_angle")]) < 1e-9
    assert x[states.index("yaw_rate")] == pytest.approx(yaw_rad_per_s, rel=1e-9)
    preset_cell = analysis.kc_table(params, "setup1").value("yaw_rate_deg_per_s", "BS base", "BC base")
    assert preset_cell == pytest.approx(math.degrees(yaw_rad_per_s))
    plant_dc = analysis.dc_gains(plant.reduced_model(params), "setup1").yaw_rate_rad_per_s_per_nm
    assert preset_cell == pytest.approx(math.degrees(2000.0 * plant_dc))  # the plant's DC gain, steer at 0


def test_format_report_mentions_every_section(report):
    text = analysis.format_report(report)
    for heading in ("1. Poles", "2. Controllability", "3. H-infinity norms", "4. DC gains", "5. Bode plots",
                    "6. K&C sensitivity"):
        assert heading in text
    for phrase in ("stabilisable, not controllable", "7.9926e-04", "29.1711", "front_load_sensitivity", "13.2024",
                   report.kc_comparison.sentence(), report.figures["bode_roll"]):
        assert phrase in text
