"""The report works on the rows in memory: summarised once, written without reading results.json back; its
ratios and the best policy use the penalised cost (the running cost plus any early-termination penalty)."""

import pytest

from agents.evaluation.suite import parse_suite
from agents.protocol.report import summarize, summary_markdown, write_report

KPIS = ("peak_roll_deg", "rms_yaw_rate_error_degps", "peak_lateral_deviation_m", "rms_steering_wheel_torque_nm",
        "roll_torque_energy_kn2m2s")


def _row(policy, seed, cost, penalised, terminated=False):
    return {"policy": policy, "scenario": "bank", "setup": "setup1", "driver": "hands_off", "fidelity": "design",
            "seed": seed, "status": "ok", "error": "", "cost": cost, "penalised_cost": penalised,
            "terminated": terminated, "return": -penalised, **{k: 0.0 for k in KPIS}}


ROWS = [r for seed in (0, 1) for r in (
    _row("passive", seed, 2.0, 50.0, terminated=True),  # left the lane: its running cost alone looks small
    _row("lqr", seed, 4.0, 4.0),
    _row("clairvoyant", seed, 1.0, 1.0))]


def test_ratios_and_the_best_policy_use_the_penalised_cost():
    table = summarize(ROWS)["bank/setup1/hands_off/design"]
    assert table["passive"]["ratio_clairvoyant"][0] == pytest.approx(50.0)
    assert table["lqr"]["ratio_passive"][0] == pytest.approx(4.0 / 50.0)
    assert table["lqr"]["best"] and not table["passive"]["best"]  # by the running cost alone passive would win
    assert table["passive"]["penalised_cost"][0] == pytest.approx(50.0) and table["passive"]["terminated"] == 2


def test_the_report_is_written_from_memory(tmp_path):
    suite = parse_suite({"scenarios": ["bank"], "setups": ["setup1"], "drivers": ["hands_off"],
                         "fidelities": ["design"], "seeds": 2, "policies": ["passive", "lqr", "clairvoyant"]})
    summary = summarize(ROWS)
    path = write_report(tmp_path, ROWS, {}, suite, title="t", preamble="p")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures", "protocol.json", "report.md"]  # no results.json
    text = path.read_text()
    assert summary_markdown(summary) in text and "penalised cost / clairvoyant" in text
    assert "| **lqr** |" in text
    # the headline: normalised scores (passive 0, clairvoyant 1; lqr (50 - 4) / (50 - 1))
    assert "| passive | 0 [0, 0] |" in text and "| clairvoyant | 1 [1, 1] |" in text
    assert f"| lqr | {46 / 49:.3g} [" in text


def test_the_headline_is_repeated_like_for_like_when_an_agent_drives_fewer_setups(tmp_path):
    from agents.protocol.report import common_setups

    def agent_row(seed, train_seed, penalised):
        return {**_row("ppo", seed, penalised, penalised), "train_seed": train_seed}

    rows = [dict(r, setup=setup) for r in ROWS for setup in ("setup1", "setup2")]
    rows += [agent_row(seed, t, 3.0) for seed in (0, 1) for t in (0, 1)]  # setup1 only
    assert common_setups(rows) == ["setup1"]
    suite = parse_suite({"scenarios": ["bank"], "setups": ["setup1", "setup2"], "drivers": ["hands_off"],
                         "fidelities": ["design"], "seeds": 2, "policies": ["passive", "lqr", "clairvoyant"]})
    text = write_report(tmp_path, rows, {}, suite).read_text()
    like = text.split("Like for like - only the cells of setup1")[1].split("###")[0]
    assert f"| ppo | {47 / 49:.3g} [" in like and f"| lqr | {46 / 49:.3g} [" in like
