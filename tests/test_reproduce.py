"""The thesis's K&C figures (4.4) and ``aarb reproduce`` (every quantitative claim of chapters 2, 4, 5).

Thesis line numbers refer to the OCR'd text agents.reproduce.THESIS_TEXT."""

import json
import math
import os
import re
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env import analysis
from aarb_env.physics import assembly, plant
from aarb_env.physics.driver import Driver
from aarb_env.physics.tyres import LateralTyres
from aarb_env.physics.vehicle import preset
from agents import cli, reproduce

THESIS_TXT = Path(os.environ.get("AARB_THESIS_TXT", Path(__file__).resolve().parents[2] / "shared" / "thesis"
                                  / reproduce.THESIS_TEXT))
"""The thesis's text: the project's shared folder beside the clone, or AARB_THESIS_TXT."""


@pytest.fixture(scope="module")
def kc():
    """Tables 4.1/4.2 at +2000 N m with "BS 0.1" as the preset scaled (the tests' variant) and uniform."""
    params = preset("large_suv", "setup1")
    tables = {v: analysis.kc_reproduction(params, "setup1", v) for v in analysis.BUMP_STEER_VARIANTS}
    body = params.with_changes(kinematics=replace(params.kinematics, lean_camber_rad_per_rad=(0.0,) * 4))
    tables["camber_to_the_body"] = analysis.kc_reproduction(body, "setup1")  # the thesis's eq. 2.35
    return tables


# --- task (a)-(d): the K&C figures of thesis 4.4 ---------------------------------------------------------

def test_bs_01_yaw_rate_within_15_percent_of_the_thesis_with_camber_to_the_body(kc):
    """Thesis table 4.2, l. 1110: BS 0.1 alone, +2000 N m, wheel held: 2.2839 deg/s. With camber to the body (the
    thesis's eq. 2.35) ours is within 15 %; camber to the road adds the lean's yaw, the no-K&C car's (+1.14 deg/s,
    the thesis's +0.169), on top: +43 %, contradicted."""
    r = kc["preset_scaled"]
    assert r.bump_steer_rad_per_m[0] == pytest.approx(-0.1) and r.bump_steer_rad_per_m[1] == pytest.approx(0.1)
    rear_to_front = np.array(r.bump_steer_rad_per_m[2:]) / 0.1
    np.testing.assert_allclose(rear_to_front, np.array(preset().kinematics.bump_steer_rad_per_m[2:]) / 0.071085)
    body = kc["camber_to_the_body"]
    assert body.yaw_rate_deg_per_s == pytest.approx(2.2839, rel=0.15)
    lean = r.table.baseline_yaw_rate_deg_per_s
    assert body.table.baseline_yaw_rate_deg_per_s == 0.0 and lean == pytest.approx(1.14, abs=0.01)
    assert r.yaw_rate_deg_per_s == pytest.approx(body.yaw_rate_deg_per_s + lean, rel=1e-3)  # superposition
    u = kc["uniform"]  # all four at 0.1: reported beside it, a different car (rear tripled)
    assert u.bump_steer_rad_per_m == pytest.approx((-0.1, 0.1, 0.1, -0.1))
    assert u.yaw_rate_deg_per_s > r.yaw_rate_deg_per_s


def test_bs_013_over_01_ratios_within_5_percent(kc):
    """Thesis tables 4.1/4.2, l. 1098-1099 and 1110-1111: 17.0315 / 13.2024 = 1.290 and 2.8830 / 2.2839 = 1.262."""
    r = kc["camber_to_the_body"]  # with camber to the road the lean's yaw, which BS does not scale, lowers them
    assert r.thesis_torque_ratio == pytest.approx(17.0315 / 13.2024)
    assert r.thesis_yaw_rate_ratio == pytest.approx(2.8830 / 2.2839)
    assert r.yaw_rate_ratio == pytest.approx(1.262, rel=0.05)
    assert r.torque_ratio == pytest.approx(1.290, rel=0.05)
    assert kc["preset_scaled"].yaw_rate_ratio == pytest.approx(1.195, abs=0.005)


def test_sign_pattern_of_bump_camber_toe_and_camber(kc):
    """Thesis tables 4.1/4.2, l. 1100/1112 (BC 0.1: +0.5091 N m, +0.2585 deg/s), l. 1102/1114 (toe 0.01:
    -0.6333 N m, +0.1592 deg/s), l. 1104/1116 (camber 0.01: -0.1549 N m, +0.1696 deg/s). Ours, with camber to
    the road: toe's and camber's cells have the thesis's signs (both carry the no-K&C yaw of the lean, as the
    thesis's carry theirs); bump camber's yaw cell too, its torque cell the opposite (contradicted, not tuned).
    With camber to the body the yaw cells of bump camber and camber had the wrong sign."""
    r = kc["preset_scaled"]
    toe, bc, camber = r.sign("toe"), r.sign("BC"), r.sign("camber")
    assert (toe.thesis_torque_nm, toe.thesis_yaw_rate_deg_per_s) == (-0.6333, 0.1592)
    assert toe.signs_agree and toe.torque_nm < 0 < toe.yaw_rate_deg_per_s
    assert not bc.signs_agree and bc.torque_nm < 0 < bc.yaw_rate_deg_per_s
    assert camber.signs_agree and camber.torque_nm < 0 < camber.yaw_rate_deg_per_s
    body = kc["camber_to_the_body"]
    assert body.sign("BC").yaw_rate_deg_per_s < 0 and body.sign("camber").yaw_rate_deg_per_s < 0
    # the thesis's no-K&C car, estimated from its camber cells (l. 1104/1116): -0.148 N m, +0.169 deg/s
    assert analysis.thesis_kc_baseline() == pytest.approx((-0.1549 - 0.0020 / 0.3 * -1, 0.1696 - 0.0001 / 0.3))


def test_static_toe_and_camber_act_linearly_through_the_load_sensitivity():
    """The perturbation of l. 1037's static toe and camber: independent of the tyre law's
    cornering_stiffness, the magic formula's force derivative by load at a tiny slip (or camber) gives
    the same dF_y/dF_z; cells are linear in the static angle; without it the system is unchanged."""
    params = preset("large_suv", "setup1")
    tyres, eps = LateralTyres(params), 1e-5
    load = tyres.static_load_n
    dload = 1e-3 * load

    def by_load(slip, camber):
        return (tyres.force(slip, camber, load + dload) - tyres.force(slip, camber, load - dload)) / (2 * dload)

    toe = analysis.front_load_sensitivity(params, eps, 0.0)
    np.testing.assert_allclose(toe[:2], by_load(np.array([-eps, eps, 0, 0]), np.zeros(4))[:2], rtol=1e-4)
    assert toe[0] == pytest.approx(-0.6 * params.cornering_stiffness_front_n_per_rad / load[0] * eps, rel=1e-6)
    camber = analysis.front_load_sensitivity(params, 0.0, eps)
    np.testing.assert_allclose(camber[:2], by_load(np.zeros(4), np.array([eps, -eps, 0, 0]))[:2], rtol=1e-6)
    assert toe[2:].tolist() == [0.0, 0.0] and camber[2:].tolist() == [0.0, 0.0]  # front only (l. 1037)

    table = analysis.kc_table(params, "setup1")
    base_t, base_y = table.baseline_steering_wheel_torque_nm, table.baseline_yaw_rate_deg_per_s
    for axis in ("toe", "camber"):
        for quantity, base in (("steering_wheel_torque_nm", base_t), ("yaw_rate_deg_per_s", base_y)):
            plus = table.value(quantity, f"{axis} +30%", f"{axis} +30%") - base
            assert plus == pytest.approx(1.3 * (table.value(quantity, f"{axis} base", f"{axis} base") - base), rel=1e-9)
    sys = analysis.locked_wheel_system(params, params.speed_mps)
    plain = assembly.vehicle_system(params, params.speed_mps, False, Driver(mode="hands_off"))
    keep = [list(plain.state_labels).index(s) for s in plant.REDUCED_STATES]
    np.testing.assert_allclose(sys.A, plain.A[np.ix_(keep, keep)], atol=1e-9)


def test_unassisted_holding_torque_is_the_kingpin_moment_over_the_ratio(kc):
    """Thesis table 4.1, l. 1098 (13.2024 N m): compared without the EPS assist. Independently: hold the
    free hands-off car with that torque, and read the kingpin moment of the assembled model."""
    r = kc["preset_scaled"]
    params = analysis.thesis_bump_steer(analysis.kc_variant(preset("large_suv", "setup1"), 1.0, 0.0))
    sys = assembly.vehicle_system(params, params.speed_mps, False, Driver(mode="hands_off"))
    inputs = list(sys.input_labels)
    u = np.zeros(len(inputs))
    u[inputs.index("roll_torque")], u[inputs.index("prescribed_hand_torque")] = 2000.0, r.hold_torque_nm
    x = assembly.steady_state(params, sys.A, sys.B @ u, sys.state_labels)
    car = [i for i, s in enumerate(sys.state_labels) if s not in assembly.LANE_STATES]
    kingpin = list(sys.output_labels).index("kingpin_moment")
    moment = sys.C[kingpin, car] @ x + sys.D[kingpin] @ u
    assert r.unassisted_hold_torque_nm == pytest.approx(-moment / params.steering.ratio, rel=1e-6)
    assert 1.0 < r.remaining_torque_factor  # the thesis's figure is larger still: reported, not tuned


# --- aarb reproduce -----------------------------------------------------------------------------------

def _table(markdown: str) -> list[list[str]]:
    cells = []
    for line in markdown.splitlines():
        if re.match(r"^\| \d+ \|", line):
            cells.append([c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line)[1:-1]])
    return cells


def _numbers_after(text: str, label: str) -> float:
    match = re.search(re.escape(label) + r" ([+-]?[0-9.]+(?:e[+-]?\d+)?)", text)
    assert match, (label, text)
    return float(match.group(1))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The full command, as the README quotes it (about 30 s)."""
    out = tmp_path_factory.mktemp("reproduce") / "out"
    assert cli.main(["reproduce", "--out-dir", str(out)]) == 0
    return out


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_reproduce_writes_the_table_json_and_figures(run):
    text = (run / "reproduction.md").read_text()
    rows = _table(text)
    data = json.loads((run / "reproduction.json").read_text())
    assert len(rows) == len(data["rows"]) > 30
    assert all(len(r) == 9 for r in rows)
    assert {r[6] for r in rows} <= set(reproduce.VERDICTS)
    # the thesis column cites a section, table or figure by number (A.2, 5.1.2, ...), never a line of the OCR'd text
    assert all(re.match(r"^[A-Z0-9]+(\.\d+)*", r[2]) and "l. " not in r[2] for r in rows), [r[2] for r in rows]
    assert all(r[7].startswith("rule: ") for r in rows)
    # every contradicted row in one of the four groups, with its cause; the others in none
    from agents.reproduce.groups import GROUPS
    for r, d in zip(rows, data["rows"], strict=True):
        if r[6] == "contradicted":
            assert d["group"] in GROUPS and d["cause"] and r[8].startswith(d["group"] + ": "), r[1]
        else:
            assert d["group"] == "" and r[8] == "", r[1]
    assert len({r["claim"] for r in data["rows"]}) == len(data["rows"])  # a claim names one row
    sections = {r["section"] for r in data["rows"]}
    assert {"2.9", "2.11", "3.2", "4.3", "4.4"} | set(reproduce.CASE_KEYS) <= sections
    assert len(data["figures"]) == 1 + len(reproduce.CASES)
    for name in data["figures"]:
        assert Path(name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in run.iterdir() if p.name.startswith(".")]  # atomic writes leave no temporary files


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_report_rows_are_computed_not_copied(run):
    """Two rows recomputed here by other means: the DC roll gain (thesis 2.11, l. 810) by solving
    A x = -B with numpy, and the bank's steady steering-torque change (5.2.1, l. 1428) by driving the
    envs with our own loop."""
    rows = {r[1]: r for r in _table((run / "reproduction.md").read_text())}
    dc = rows["DC gain roll torque -> roll, both setups"][5]
    for setup in ("setup1", "setup2"):
        model = plant.reduced_model(preset("large_suv", setup))
        inputs, outputs = list(model.input_labels), list(model.output_labels)
        x = np.linalg.solve(model.A, -model.B[:, inputs.index("roll_torque")])
        gain = model.C[outputs.index("roll")] @ x + model.D[outputs.index("roll"), inputs.index("roll_torque")]
        assert _numbers_after(dc, f"s{setup[-1]}") == pytest.approx(20 * math.log10(abs(gain)), abs=0.006)

    cell = rows["about 0.4 N m reduction of the steady steering-wheel torque with setup 1"][5]
    steady = {}
    env = gym.make("AARB/Bank-v2", driver="in_loop", setup="setup1", fidelity="full", sensor_noise=0.0)
    for name in ("passive", "lqr", "hinf"):
        policy = baselines.make(name, env) if name == "passive" else baselines.make(name, env, tuning="thesis",
                                                                                   weighting="roll")
        obs, _ = env.reset(seed=0)
        torques = []
        while True:
            obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
            torques.append(info["signals"]["steering_wheel_torque"])
            if terminated or truncated:
                break
        steady[name] = abs(np.mean(torques[-100:]))  # the last 1 s at 100 Hz
    for name, label in (("lqr", "LQR"), ("hinf", "Hinf")):
        assert _numbers_after(cell, label) == pytest.approx(steady[name] - steady["passive"], abs=6e-5)


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_every_row_quotes_its_thesis_line(run):
    if not THESIS_TXT.exists():
        pytest.skip(f"thesis text not found at {THESIS_TXT} (set AARB_THESIS_TXT)")
    lines = THESIS_TXT.read_text().splitlines()
    for r in json.loads((run / "reproduction.json").read_text())["rows"]:
        assert r["quote"] in lines[r["line"] - 1], (r["claim"], r["line"])


@pytest.mark.integration
def test_bad_input_gives_a_clear_error(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    cases = ((blocker, "is not a directory;"), (blocker / "sub", f"(its parent {str(blocker)!r} is a file)"))
    for out_dir, message in cases:
        with pytest.raises(SystemExit) as exit_:  # refused as the arguments are parsed
            cli.main(["reproduce", "--out-dir", str(out_dir)])
        assert exit_.value.code == 2 and message in capsys.readouterr().err
    assert cli.main(["reproduce", "--out-dir", str(tmp_path / "x"), "--cases", "5.9"]) == 2
    assert "unknown case(s) ['5.9']" in capsys.readouterr().err
    assert cli.main(["reproduce", "--out-dir", str(tmp_path / "x"), "--fidelity", "exact"]) == 2
    assert "allowed: ['design', 'full', 'nonlinear']" in capsys.readouterr().err


@pytest.mark.long
@pytest.mark.integration
@pytest.mark.slow
def test_compare_puts_an_earlier_runs_verdicts_beside_ours(run, tmp_path):
    """``--compare``: the earlier run's verdict per claim in a column "before", the changes counted; here the earlier
    run is the full one with one verdict flipped by hand and one claim renamed, against a run of one case."""
    data = json.loads((run / "reproduction.json").read_text())
    flipped = next(r for r in data["rows"] if r["section"] == "5.1.1")
    flipped["verdict"] = "reproduced" if flipped["verdict"] == "contradicted" else "contradicted"
    data["rows"][0]["claim"] = "a claim no longer made"
    earlier = tmp_path / "earlier.json"
    earlier.write_text(json.dumps(data))
    path = reproduce.reproduce(tmp_path / "out", cases=("5.1.1",), figures=False, compare=earlier)
    text = path.read_text()
    rows = {r[1]: r for r in _table(text)}
    gone = {r["claim"] for r in data["rows"]} - set(rows)  # the other cases' rows and the renamed claim
    assert f"Against `{earlier}` (column *before*): 1 verdicts changed" in text
    assert f"1 new rows, {len(gone)} rows gone (" in text and "a claim no longer made" in gone
    assert rows[flipped["claim"]][7] == flipped["verdict"] != rows[flipped["claim"]][6]
    assert rows[data["rows"][1]["claim"]][7] == rows[data["rows"][1]["claim"]][6]


def test_compare_refuses_a_file_that_is_not_a_reproduction(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{\"rows\": 3}")
    with pytest.raises(reproduce.ReproduceError, match=r"--compare .*bad.json' is not a reproduction.json"):
        reproduce.reproduce(tmp_path / "out", compare=bad)
    with pytest.raises(reproduce.ReproduceError, match=r"--compare .*missing.json' cannot be read"):
        reproduce.reproduce(tmp_path / "out", compare=tmp_path / "missing.json")


def test_every_cause_is_in_one_of_the_four_groups():
    """The groups' table itself (the full run's check that every contradicted row has one is under ``long``)."""
    from agents.reproduce import groups

    assert groups.GROUPS == ("thesis inconsistency", "different reading", "modelling choice", "missing effect")
    for claim, (group, cause) in groups.CAUSES.items():
        assert group in groups.GROUPS and len(cause) > 20, claim
    assert groups.group_of("a claim nobody makes") == (groups.UNCLASSIFIED, "")
