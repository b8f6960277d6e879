"""``aarb reproduce``: every quantitative claim of the thesis's chapters 2, 4 and 5, recomputed on our model.

Thesis: A. B. Birur Satish, "Steering Effects of Active Suspensions", Master's thesis 2019:98, Chalmers
University of Technology; line numbers cite its OCR'd text (``THESIS_TEXT``). Every "ours" value is
computed by the run; the thesis's values are its printed numbers or words. One row per claim:

- chapter 2 and 3.2 (plant): appendix A.1 against our reduced model, poles, controllability (PBH),
  H-infinity norms, DC gains, understeer of the two setups (``aarb_env.analysis``, ``aarb_env.plant``);
- chapter 4 (K&C): tables 4.1/4.2 with the thesis's "BS 0.1", their ratios and sign patterns
  (``analysis.kc_reproduction``); fig. 4.4: which angle moves with a constant +-2000 N m hands off, the
  bar's yaw authority, and the in-loop steering torque under a constant torque in a corner;
- chapter 5 (scenarios): passive against LQR, LQI and H-infinity with the thesis's tunings (tables 3.3:
  roll weighting in the loop on bumps and the bank, yaw-rate weighting in the loop in the corner as
  5.3.1 asks, yaw-rate weighting hands off), setups 1 and 2, sensor noise 0.

Verdicts: ``reproduced`` (our value meets the row's rule), ``contradicted`` (it does not; the reason
says why where we know), ``not comparable`` (the thesis's quantity has no counterpart in our model).
Each row's reason states its rule so that a reader can check it against the "ours" column.

Metrics (chapter 5): ratio = controlled / passive of one metric. Bumps (transient): RMS over the
episode, because the bump's first instant acts before any feedback can. Bank and corner: the steady
value, the mean over the last ``STEADY_WINDOW_S``; hands-off runs that leave the lane (|y| > 1.5 m, the
env's termination) have no steady value and are reported with their exit time.

Output: ``reproduction.md`` (the table), ``reproduction.json`` (rows with the numbers behind them) and
PNG figures, each written atomically (a temporary file, then ``os.replace``).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import control
import gymnasium as gym
import numpy as np
from threadpoolctl import threadpool_limits

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env import analysis, plant
from aarb_env.config import EnvConfig
from aarb_env.scenarios import Scenario
from aarb_env.simulator import Simulator
from aarb_env.steering import vertical_load_lever_m
from aarb_env.units import DEG
from aarb_env.vehicle import KINEMATIC_SETUPS, preset
from agents.io import write_atomic_bytes
from baselines.base import Policy

THESIS_TEXT = "000_04770ffa29ff0750.txt"
"""The OCR'd thesis whose line numbers the rows cite."""

REPRODUCED, CONTRADICTED, NOT_COMPARABLE = "reproduced", "contradicted", "not comparable"
VERDICTS = (REPRODUCED, CONTRADICTED, NOT_COMPARABLE)

SETUPS = tuple(sorted(KINEMATIC_SETUPS))
CONTROLLERS = ("lqr", "lqi", "hinf")
POLICIES = ("passive",) + CONTROLLERS
LABELS = {"passive": "passive", "lqr": "LQR", "lqi": "LQI", "hinf": "Hinf"}
FIDELITIES = ("design", "full", "nonlinear")
DEFAULT_FIDELITY = "full"
STEADY_WINDOW_S = 1.0
"""Steady values are means over the last STEADY_WINDOW_S of an episode [s]."""
KC_STEP_NM = analysis.KC_STEP_NM
CONSTANT_TORQUE_START_S = 1.0
"""Fig. 4.4e/f analogue: the constant bar torque starts here [s] (zero before)."""
CONSTANT_TORQUE_DURATION_S = 8.0
SIGNALS = ("time", "roll", "yaw_rate", "yaw_rate_ref", "lateral_deviation", "lateral_acceleration",
           "steering_wheel_torque", "steering_wheel_angle", "front_steer_angle", "roll_torque",
           "steering_friction_torque")
"""Signals recorded per chapter-5 episode (SI units)."""


class ReproduceError(ValueError):
    """Bad input to ``aarb reproduce`` (names the value and what is allowed)."""


# --- rows ---------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Row:
    """One thesis claim against our model."""

    claim: str
    section: str
    line: int
    """Line of ``THESIS_TEXT`` that states it."""
    quote: str
    """Words of that line (the tests check them against the text)."""
    model: str
    """Our model behind "ours": design (reduced 8 states), full (16 states), or a named analysis."""
    thesis: str
    ours: str
    verdict: str
    reason: str
    values: dict = field(default_factory=dict)
    """The numbers behind ``ours``, by name (SI or the unit in the name)."""


def row(claim: str, section: str, line: int, quote: str, model: str, thesis: str, ours: str, ok: bool | None,
        rule: str, why: str = "", values: dict | None = None) -> Row:
    """A Row whose verdict follows from ``ok`` (None: not comparable); reason = rule (+ why)."""
    verdict = NOT_COMPARABLE if ok is None else REPRODUCED if ok else CONTRADICTED
    reason = f"rule: {rule}" + (f"; {why}" if why else "")
    return Row(claim, section, line, quote, model, thesis, ours, verdict, reason, dict(values or {}))


def g3(x: float) -> str:
    """Three significant digits."""
    return f"{x:.3g}"


def _per_controller(values: dict[str, float], fmt: Callable[[float], str] = g3) -> str:
    return ", ".join(f"{LABELS[c]} {fmt(values[c])}" for c in CONTROLLERS)


def _degrees(values: dict[str, float]) -> dict[str, float]:
    return {k: v / DEG for k, v in values.items()}


def _per_setup(by_setup: dict[str, dict[str, float]], fmt: Callable[[float], str] = g3) -> str:
    return "; ".join(f"s{s[-1]}: {_per_controller(by_setup[s], fmt)}" for s in by_setup)


# --- episodes -----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Episode:
    """One recorded episode: ``SIGNALS`` per control step after each step (SI)."""

    signals: dict[str, np.ndarray]
    terminated: bool
    dt: float

    def peak(self, name: str) -> float:
        return float(np.max(np.abs(self.signals[name])))

    def rms(self, name: str) -> float:
        return float(np.sqrt(np.mean(np.square(self.signals[name]))))

    def steady(self, name: str) -> float:
        """Mean over the last STEADY_WINDOW_S."""
        n = max(1, int(round(STEADY_WINDOW_S / self.dt)))
        return float(np.mean(self.signals[name][-n:]))

    def final(self, name: str) -> float:
        return float(self.signals[name][-1])

    @property
    def end_s(self) -> float:
        return float(self.signals["time"][-1])


def record_episode(env, policy: Policy, seed: int = 0) -> Episode:
    """Drive one episode with ``policy`` and record ``SIGNALS`` from ``info["signals"]``."""
    obs, _ = env.reset(seed=seed)
    policy.reset()
    trace: dict[str, list[float]] = {name: [] for name in SIGNALS}
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        for name in SIGNALS:
            trace[name].append(float(info["signals"][name]))
        if terminated or truncated:
            return Episode({k: np.array(v) for k, v in trace.items()}, bool(terminated), env.unwrapped.dt)


class ConstantTorque(Policy):
    """A constant bar torque [N m] (thesis 4.3: "constant 2000 Nm roll torque")."""

    name = "constant"

    def __init__(self, env, torque_nm: float):
        super().__init__(env)
        self.torque_nm = float(torque_nm)

    def torque(self, physical):
        return np.full(len(next(iter(physical.values()))), self.torque_nm)


@dataclass(frozen=True)
class Case:
    """One chapter-5 test: scenario x driver, with the thesis's weighting for it."""

    section: str
    scenario: str
    driver: str
    weighting: str
    env_id: str
    title: str


CASES = (
    Case("5.1.1", "double_bump", "in_loop", "roll", "AARB/DoubleBump-v0", "double bump, driver in the loop"),
    Case("5.1.2", "bump", "hands_off", "yaw_rate", "AARB/Bump-v0", "single bump, hands off"),
    Case("5.2.1", "bank", "in_loop", "roll", "AARB/Bank-v0", "4 % bank, driver in the loop"),
    Case("5.2.2", "bank", "hands_off", "yaw_rate", "AARB/Bank-v0", "4 % bank, hands off"),
    Case("5.3.1", "corner", "in_loop", "yaw_rate", "AARB/Corner-v0", "corner, driver in the loop"),
    Case("5.3.2", "corner", "hands_off", "yaw_rate", "AARB/Corner-v0", "corner with 1 N m hand torque, hands off"),
)
"""Weightings: roll in the loop on bumps and the bank (5.1.1, 5.2.1: "weighting body roll angle produces
better performance"), yaw rate in the loop in the corner (l. 1530: "yaw rate needs to be set as the
tracking variable"), yaw rate hands off (tables 3.3.5/3.3.6)."""
CASE_KEYS = tuple(c.section for c in CASES)

Runs = dict  # (setup, policy) -> Episode


def make_env(case: Case, setup: str, fidelity: str):
    return gym.make(case.env_id, scenario=case.scenario, driver=case.driver, setup=setup, fidelity=fidelity,
                    sensor_noise=0.0)


def make_policy(name: str, env, case: Case) -> Policy:
    """Passive, or a baseline with the thesis's tuning (tables 3.3) and the case's weighting."""
    if name == "passive":
        return baselines.make("passive", env)
    return baselines.make(name, env, tuning="thesis", weighting=case.weighting)


def run_case(case: Case, fidelity: str) -> Runs:
    """Every policy on both setups."""
    runs = {}
    for setup in SETUPS:
        env = make_env(case, setup, fidelity)
        for name in POLICIES:
            runs[setup, name] = record_episode(env, make_policy(name, env, case))
        env.close()
    return runs


# --- chapter 2 and 3.2: the plant ---------------------------------------------------------------------------

def a1_rows() -> list[Row]:
    """Appendix A.1 against our reduced model (setup 1, 100 km/h), entry by entry."""
    ours, published = plant.reduced_model(preset("sedan", "setup1")).A, plant.thesis_reference_model().A
    entries = [(i, j) for (i, j), v in np.ndenumerate(published) if v != 0.0]
    rel = {(i, j): abs(ours[i, j] / published[i, j] - 1.0) for i, j in entries}
    good = [e for e in entries if rel[e] <= 0.01]
    bad = sorted(set(entries) - set(good))
    name = lambda e: f"A({e[0] + 1},{e[1] + 1})"  # noqa: E731
    worst_good = max(rel[e] for e in good)
    rows = [row("A.1 reduced-model matrix: our A equals the published one", "A.2 (A.1)", 1753, "A_{AARB}",
                "design", f"{len(entries)} non-zero entries", f"{len(good)} of {len(entries)} within 1 % "
                f"(largest {100 * worst_good:.2g} %)", len(good) == len(entries),
                "every published non-zero entry within 1 % relative",
                f"outside: {', '.join(name(e) for e in bad)}" if bad else "",
                {"entries": len(entries), "within_1pct": len(good), "max_rel_error_within": worst_good})]
    why = ("ours follows from eqs. 2.35-2.36 with the preset's lumped lateral gradients, fitted to the published "
           "lateral row and A.5 (aarb_env.vehicle); the published yaw row is not consistent with them "
           "(plant.thesis_reference_model)")
    for e in bad:
        rows.append(row(f"A.1 entry {name(e)}", "A.2 (A.1)", 1753, "A_{AARB}", "design",
                        g3(published[e]), f"{ours[e]:.4g} ({100 * (ours[e] / published[e] - 1):+.0f} %)", False,
                        "within 1 % relative", why, {"published": float(published[e]), "ours": float(ours[e])}))
    return rows


def stability_rows() -> list[Row]:
    params = preset("sedan", "setup1")
    reduced, full = plant.reduced_model(params), plant.full_model(params)
    poles = [analysis.pole_summary(m, params, n) for m, n in ((reduced, "reduced"), (full, "full"))]
    ctrl = [analysis.controllability(m, n) for m, n in ((reduced, "reduced"), (full, "full"))]
    stable = all(p.all_in_left_half_plane for p in poles)
    rows = [row("all poles of the roll-yaw and reduced models in the left half plane", "2.9", 684,
                "All the poles of the system are in the negative half plane", "design + full", "stable",
                f"max Re: reduced {poles[0].max_real_part_per_s:.3g}, full {poles[1].max_real_part_per_s:.3g} 1/s",
                stable, "max real part < 0 for both models",
                values={"max_real_reduced": poles[0].max_real_part_per_s,
                        "max_real_full": poles[1].max_real_part_per_s})]
    ok = all((not c.controllable) and c.stabilisable for c in ctrl)
    motions = sorted({_motion_of(pole, p) for c, p in zip(ctrl, poles) for pole in c.uncontrollable_poles})
    rows.append(row("both models not controllable from the roll torque, but stabilisable", "2.9", 684,
                    "not controllable but satisfies the stabilizable condition", "design + full",
                    "not controllable, stabilisable",
                    f"PBH rank reduced {ctrl[0].rank}/8, full {ctrl[1].rank}/16; uncontrollable poles all stable",
                    ok, "PBH rank < n and every uncontrollable pole in the open left half plane",
                    f"the uncontrollable modes: {', '.join(motions)} (the bar acts antisymmetrically)",
                    {"rank_reduced": ctrl[0].rank, "rank_full": ctrl[1].rank}))
    return rows


def _motion_of(pole: complex, summary: analysis.PoleSummary) -> str:
    """The motion label of the mode whose pole is nearest ``pole``."""
    mode = min(summary.modes, key=lambda m: abs(complex(m.pole_real_per_s, abs(m.pole_imag_rad_per_s))
                                                - complex(pole.real, abs(pole.imag))))
    return mode.motion


def norm_rows() -> list[Row]:
    norms = analysis.hinf_norms(plant.reduced_model(preset("sedan", "setup1")))
    published = plant.thesis_reference_model()
    inputs = list(published.input_labels)
    names = plant.ROAD_INPUTS + plant.ROAD_RATE_INPUTS + plant.STEER_INPUTS
    with_rates = float(control.system_norm(published[:, [inputs.index(n) for n in names]], p="inf"))
    rows = [
        row("||G||_inf, roll torque -> 8 states", "3.2", 880, "7.9926e - 04", "design",
            f"{analysis.THESIS_G_HINF:.4e}", f"{norms.g:.4e}", abs(norms.g / analysis.THESIS_G_HINF - 1) <= 0.02,
            "within 2 %", values={"g": norms.g}),
        row("||Gd||_inf, road heights and steer angles -> 8 states", "3.2", 881, "29.1711", "design",
            f"{analysis.THESIS_GD_HINF:.4f}", f"{norms.gd_thesis_inputs:.4f} (published A/E: "
            f"{norms.gd_published_model:.4f}; with its road rates: {with_rates:.4f})",
            abs(norms.gd_thesis_inputs / analysis.THESIS_GD_HINF - 1) <= 0.02, "within 2 %",
            "the thesis's own appendix matrices (A.1, A.5) give ours, with or without the road-rate inputs: the "
            "printed figure is not reproducible from its appendix",
            {"gd": norms.gd_thesis_inputs, "gd_published": norms.gd_published_model, "gd_published_rates": with_rates}),
        row("small-gain condition ||G|| ||Gd|| < 1 (eq. 3.10)", "3.2", 878, "product of them is < 1", "design",
            f"< 1 ({norms.thesis_small_gain_product:.3g})", g3(norms.small_gain_product), norms.small_gain_product < 1,
            "product < 1", values={"product": norms.small_gain_product}),
    ]
    return rows


def dc_rows() -> list[Row]:
    """Thesis 2.11; tolerance 2.5 dB: half the 5 dB the thesis puts between the setups' yaw gains."""
    gains = {s: analysis.dc_gains(plant.reduced_model(preset("sedan", s)), s) for s in SETUPS}
    tol = 2.5
    roll = {s: gains[s].roll_db for s in SETUPS}
    rows = [row("DC gain roll torque -> roll, both setups", "2.11", 810, "about -85dB for both", "design",
                "about -85 dB", ", ".join(f"s{s[-1]} {roll[s]:.2f} dB" for s in SETUPS),
                all(abs(roll[s] - analysis.THESIS_ROLL_DC_DB) <= tol for s in SETUPS),
                f"within {tol} dB (half the thesis's 5 dB between the setups' yaw gains)",
                values={f"roll_db_{s}": roll[s] for s in SETUPS})]
    gap = gains["setup1"].yaw_rate_db - gains["setup2"].yaw_rate_db
    thesis_gap = analysis.THESIS_YAW_RATE_DC_DB["setup1"] - analysis.THESIS_YAW_RATE_DC_DB["setup2"]
    for s in SETUPS:
        ours, thesis = gains[s].yaw_rate_db, analysis.THESIS_YAW_RATE_DC_DB[s]
        rows.append(row(f"DC gain roll torque -> yaw rate, {s}", "2.11", 810, "-95dB and -100db", "design",
                        f"about {thesis:.0f} dB", f"{ours:.2f} dB ({gains[s].yaw_rate_rad_per_s_per_nm:+.3e} "
                        "(rad/s)/(N m))", abs(ours - thesis) <= tol, f"within {tol} dB",
                        f"setup 1 minus setup 2: ours {gap:+.2f} dB, thesis {thesis_gap:+.0f} dB (our setups differ "
                        "only in the bump-steer sign)" if abs(ours - thesis) > tol else "",
                        {"yaw_rate_db": ours, "yaw_rate_rad_per_s_per_nm": gains[s].yaw_rate_rad_per_s_per_nm}))
    return rows


def understeer_row() -> Row:
    """Steady yaw rate per front road-wheel angle: full model with the roll moment of the lateral forces
    (the reduced model's body does not roll in a turn, so its roll steer cannot act)."""
    gain = {}
    for s in SETUPS:
        model = plant.full_model(preset("sedan", s), roll_moment_of_lateral_force=True)
        inputs, out = list(model.input_labels), list(model.output_labels).index("yaw_rate")
        gain[s] = float(sum(control.dcgain(model[out, inputs.index(n)]) for n in ("steer_fl", "steer_fr")))
    neutral = plant.steady_state_yaw_rate_gain(preset("sedan", "setup1"))
    return row("setup 1 more understeered than setup 2", "2.11", 810, "setup-1 is more understeered", "full",
               "setup 1 more understeer", f"yaw rate per road-wheel angle s1 {gain['setup1']:.3f}, s2 "
               f"{gain['setup2']:.3f} 1/s (no roll steer {neutral:.3f})", gain["setup1"] < gain["setup2"],
               "smaller steady yaw-rate gain = more understeer", values={f"gain_{s}": gain[s] for s in SETUPS})


# --- chapter 4: K&C -------------------------------------------------------------------------------------------

def kc_rows() -> list[Row]:
    params = preset("sedan", "setup1")
    r = analysis.kc_reproduction(params, "setup1", "preset_scaled")
    u = analysis.kc_reproduction(params, "setup1", "uniform")
    model = "design (reduced, wheel locked)"
    bs = lambda k: "(" + ", ".join(f"{v:+.3f}" for v in k.bump_steer_rad_per_m) + ")"  # noqa: E731
    err = lambda x, ref: 100 * (x / ref - 1)  # noqa: E731
    rows = [
        row("yaw rate after +2000 N m, BS 0.1 alone, wheel held (BS = preset scaled to 0.1 front)", "4.4", 1110,
            "BS 0.1\t2.2839", model, f"{r.thesis_yaw_rate_deg_per_s} deg/s",
            f"{r.yaw_rate_deg_per_s:.4f} deg/s ({err(r.yaw_rate_deg_per_s, r.thesis_yaw_rate_deg_per_s):+.1f} %), "
            f"BS {bs(r)} rad/m", abs(err(r.yaw_rate_deg_per_s, r.thesis_yaw_rate_deg_per_s)) <= 15, "within 15 %",
            values={"yaw_rate_deg_per_s": r.yaw_rate_deg_per_s}),
        row("the same with all four gradients at 0.1 rad/m", "4.4", 1110, "BS 0.1\t2.2839", model,
            f"{u.thesis_yaw_rate_deg_per_s} deg/s",
            f"{u.yaw_rate_deg_per_s:.4f} deg/s ({err(u.yaw_rate_deg_per_s, u.thesis_yaw_rate_deg_per_s):+.1f} %), "
            f"BS {bs(u)} rad/m", abs(err(u.yaw_rate_deg_per_s, u.thesis_yaw_rate_deg_per_s)) <= 15, "within 15 %",
            "the rear gradients tripled: a different car from the one behind A.1 (the rear steers out of phase "
            "and adds yaw); the thesis varies the front only (l. 1037)",
            {"yaw_rate_deg_per_s": u.yaw_rate_deg_per_s}),
        row("BS 0.13 / BS 0.1, yaw rate", "4.4", 1111, "BS 0.13\t0\t2.8830", model, f"{r.thesis_yaw_rate_ratio:.3f}",
            f"{r.yaw_rate_ratio:.3f}", abs(err(r.yaw_rate_ratio, r.thesis_yaw_rate_ratio)) <= 5, "within 5 %",
            "linear model with no other yaw source: exactly 1.3" if abs(r.yaw_rate_ratio - 1.3) < 1e-9 else "",
            {"ratio": r.yaw_rate_ratio}),
        row("BS 0.13 / BS 0.1, steering-wheel torque", "4.4", 1099, "BS 0.13\t0\t17.0315", model,
            f"{r.thesis_torque_ratio:.3f}", f"{r.torque_ratio:.3f}",
            abs(err(r.torque_ratio, r.thesis_torque_ratio)) <= 5,
            "within 5 %", f"{'above' if r.torque_ratio > 1.3 else 'below'} 1.3 by the no-K&C caster moment of the "
            f"front load difference ({r.table.baseline_steering_wheel_torque_nm:+.3f} N m), which does not scale "
            "with BS",
            {"ratio": r.torque_ratio}),
    ]
    thesis_signs = {"BC": "+ / +", "toe": "- / +", "camber": "- / +"}
    for name, line, quote in (("BC", 1100, "BC 0.1\t13.8706"),
                              ("toe", 1102, "δ_{Toe} 0.01"), ("camber", 1104, "γ 0.01")):
        s = r.sign(name)
        sign = lambda x: "+" if x > 0 else "-"  # noqa: E731
        why = {
            "BC": f"our bump camber is a camber gain (negative camber in compression, "
                  f"{abs(params.kinematics.bump_camber_rad_per_m[0]):g} rad/m); under the bar's "
                  "roll all four camber thrusts push to -y, so the yaw and the aligning torque fall; the thesis's "
                  "positive cells need the opposite camber direction (CarMaker's r_x gradient taken unmirrored?); "
                  "not tuned",
            "toe": f"the torque cell is negative only through our no-K&C caster moment "
                   f"({r.table.baseline_steering_wheel_torque_nm:+.3f} N m): toe-in itself adds "
                   f"{s.torque_change_nm:+.3f} N m, the thesis's toe {s.thesis_torque_change_nm:+.3f} N m "
                   "(from its no-K&C estimate, analysis.thesis_kc_baseline)",
            "camber": f"the thesis's cells carry its no-K&C yaw rate ({analysis.thesis_kc_baseline()[1]:+.3f} "
                      "deg/s, which our model does not have: 0 without K&C); static camber alone moves the "
                      f"yaw by {s.yaw_rate_change_deg_per_s:+.4f} (ours) and {s.thesis_yaw_rate_change_deg_per_s:+.4f} "
                      "deg/s (thesis): both about nothing",
        }[name]
        rows.append(row(f"sign of the {name} cells alone (torque table 4.1 / yaw table 4.2), +2000 N m", "4.4", line,
                        quote, model + ", load-sensitive tyres for toe/camber",
                        f"{thesis_signs[name]} ({s.thesis_torque_nm:+.4f} N m, "
                        f"{s.thesis_yaw_rate_deg_per_s:+.4f} deg/s)",
                        f"{sign(s.torque_nm)} / {sign(s.yaw_rate_deg_per_s)} ({s.torque_nm:+.4f} N m, "
                        f"{s.yaw_rate_deg_per_s:+.4f} deg/s)", s.signs_agree, "both cell signs as the thesis's",
                        why, {"torque_nm": s.torque_nm, "yaw_rate_deg_per_s": s.yaw_rate_deg_per_s,
                              "torque_change_nm": s.torque_change_nm,
                              "yaw_rate_change_deg_per_s": s.yaw_rate_change_deg_per_s}))
    factor = r.remaining_torque_factor
    rows.append(row("absolute steering-wheel torque, BS 0.1 alone, +2000 N m", "4.4", 1098, "BS 0.1\t13.2024",
                    model, f"{r.thesis_torque_nm} N m", f"{r.unassisted_hold_torque_nm:.3f} N m unassisted "
                    f"(-M_kingpin / i_s; {r.hold_torque_nm:.3f} N m with the EPS assist): factor {factor:.2f} "
                    "remains", None, "a definition, not a parameter gap: compared without the assist",
                    f"closing it takes a steering ratio of {params.steering.ratio / factor:.1f} (ours "
                    f"{params.steering.ratio:g}) or about {factor:.1f}x our trails "
                    f"({params.steering.pneumatic_trail_m + params.kinematics.caster_trail_m:.2f} m), both outside "
                    "a sedan's range; the thesis's SteerTq is CarMaker's test-model torque, whose steering model "
                    "the thesis does not give", {"unassisted_nm": r.unassisted_hold_torque_nm,
                                                  "assisted_nm": r.hold_torque_nm, "factor": factor}))
    comparison = analysis.compare_kc(analysis.kc_table(params, "setup1"))
    rows.append(row("bump steer has the largest effect on steering torque and yaw rate", "4.4", 1121,
                    "bump steer has the largest effect", model, "BS dominates",
                    f"BS/BC: yaw rate {comparison.bs_to_bc_yaw_rate_ours:.1f}x, "
                    f"torque {comparison.bs_to_bc_torque_ours:.1f}x",
                    comparison.bump_steer_dominates_ours, "BS's effect and its growth on +30 % exceed BC's on both",
                    values={"bs_to_bc_yaw": comparison.bs_to_bc_yaw_rate_ours,
                            "bs_to_bc_torque": comparison.bs_to_bc_torque_ours}))
    return rows


# --- chapter 4.3, fig. 4.4 ------------------------------------------------------------------------------------

def constant_torque_runs(fidelity: str) -> dict[tuple[str, float], dict[str, np.ndarray]]:
    """Hands off on a straight flat road, constant bar torque +-2000 N m from CONSTANT_TORQUE_START_S
    (thesis 4.3, fig. 4.4e/f): the time series of both angles and the yaw rate, per (setup, torque)."""
    out = {}
    for setup in SETUPS:
        for torque in (KC_STEP_NM, -KC_STEP_NM):
            sim = Simulator(preset("sedan", setup), fidelity, "hands_off")
            sim.reset(Scenario("straight", duration_s=CONSTANT_TORQUE_DURATION_S))
            names = ("time", "steering_wheel_angle", "front_steer_angle", "yaw_rate", "steering_friction_torque")
            trace = []
            while not sim.time_up[0]:
                on = sim.signal("time")[0] >= CONSTANT_TORQUE_START_S - 1e-9
                sim.step(np.array([torque if on else 0.0]))
                trace.append(sim.signals(names)[0].copy())
            out[setup, torque] = dict(zip(names, np.array(trace).T))
    return out


def fig44_rows(runs: dict, fidelity: str, nonlinear: dict) -> list[Row]:
    """``nonlinear``: the same runs on the nonlinear fidelity (sliding rack friction), quoted in the reasons."""
    final = {key: {n: float(v[-1]) for n, v in trace.items()} for key, trace in runs.items()}
    slid = {key: {n: float(v[-1]) for n, v in trace.items()} for key, trace in nonlinear.items()}

    def nonlinear_note(signal, unit_factor, unit):
        return ("nonlinear fidelity, where the rack friction slides at its Coulomb level: +2000 N m -> "
                + ", ".join(f"s{s[-1]} {slid[s, KC_STEP_NM][signal] / unit_factor:+.4g} {unit}" for s in SETUPS))

    expected = {"setup1": 1.0, "setup2": -1.0}  # thesis: with the torque in setup 1, against it in setup 2

    def moves(signal):
        return {s: {t: math.copysign(1.0, final[s, t][signal]) * math.copysign(1.0, t)
                    for t in (KC_STEP_NM, -KC_STEP_NM)}
                for s in SETUPS}

    def text(signal):
        return "; ".join(f"s{s[-1]}: +2000 -> {final[s, KC_STEP_NM][signal] / DEG:+.3f} deg, -2000 -> "
                         f"{final[s, -KC_STEP_NM][signal] / DEG:+.3f} deg" for s in SETUPS)

    rows = []
    for signal, label, why in (
            ("front_steer_angle", "front road-wheel angle (with bump steer)",
             nonlinear_note("front_steer_angle", DEG, "deg")),
            ("steering_wheel_angle", "steering-wheel angle",
             "the wheel is held by the stuck rack friction and gives slightly to the kingpin moment, against the "
             "road wheels' bump steer: so the thesis's fig. 4.4e/f evidently plots the road-wheel angle; "
             + nonlinear_note("steering_wheel_angle", DEG, "deg"))):
        m = moves(signal)
        ok = all(m[s][t] == expected[s] for s in SETUPS for t in m[s])
        rows.append(row(f"hands off, constant +-2000 N m: '+ve roll torque produces +ve steering wheel angle' "
                        f"(setup 1), the opposite (setup 2); ours read as the {label}", "4.3", 1063,
                        "+ve roll torque produces +ve steering wheel angle", fidelity,
                        "s1 with the torque, s2 against", text(signal), ok,
                        "sign of the final angle times the torque's: +1 in setup 1, -1 in setup 2", why,
                        {f"{s}_{int(t)}": final[s, t][signal] for s in SETUPS for t in (KC_STEP_NM, -KC_STEP_NM)}))
    yaw = {s: final[s, KC_STEP_NM]["yaw_rate"] for s in SETUPS}
    rows.append(row("hands off: yaw authority of +2000 N m, and its sign by setup", "4.3", 1063,
                    "quite exactly the opposite", fidelity, "s1 yaws with the torque, s2 against (no number)",
                    f"s1 {yaw['setup1']:+.4f} rad/s, s2 {yaw['setup2']:+.4f} rad/s per +2000 N m "
                    f"(at {CONSTANT_TORQUE_DURATION_S:g} s)", yaw["setup1"] > 0 > yaw["setup2"],
                    "yaw rate positive in setup 1, negative in setup 2",
                    "the friction holds the wheel, so the road wheels' bump steer keeps its yaw authority; "
                    + nonlinear_note("yaw_rate", 1.0, "rad/s"),
                    {f"yaw_rate_{s}": yaw[s] for s in SETUPS}))
    return rows


def corner_constant_torque_row(fidelity: str) -> Row:
    """Thesis 4.3, fig. 4.4a-d: driver in the loop, positive yaw rate (our left corner), constant +2000 N m."""
    case = next(c for c in CASES if c.section == "5.3.1")
    torque = {}
    for setup in SETUPS:
        env = make_env(case, setup, fidelity)
        for t in (0.0, KC_STEP_NM):
            torque[setup, t] = record_episode(env, ConstantTorque(env, t)).steady("steering_wheel_torque")
        env.close()
    change = {s: torque[s, KC_STEP_NM] - torque[s, 0.0] for s in SETUPS}
    return row("in the loop, +ve yaw rate: constant +2000 N m decreases the steering-wheel torque with setup 1, "
               "the opposite with setup 2", "4.3", 1061, "+ve yaw rate, constant +2000Nm roll torque decreases",
               fidelity + ", corner scenario", "s1 decreases, s2 increases",
               f"steady torque change s1 {change['setup1']:+.4f} N m (of {torque['setup1', 0.0]:.3f}), s2 "
               f"{change['setup2']:+.4f} N m (of {torque['setup2', 0.0]:.3f})",
               change["setup1"] < 0 < change["setup2"], "steady torque (last 1 s) with the torque minus without",
               "in a steady corner the path fixes the front lateral force and so the aligning moment; the bar "
               "changes only the vertical-load moment (same sign in both setups), its roll steer only the "
               "steering angle", {f"change_{s}": change[s] for s in SETUPS})


# --- chapter 5 ---------------------------------------------------------------------------------------------

def _ratios(runs: Runs, setup: str, metric: str, name: str) -> dict[str, float]:
    base = getattr(runs[setup, "passive"], metric)(name)
    return {c: getattr(runs[setup, c], metric)(name) / base for c in CONTROLLERS}


def _spread(values: dict[str, float]) -> float:
    return max(values.values()) - min(values.values())


def _ratio_row(runs: Runs, case: Case, fidelity: str, claim: str, line: int, quote: str, thesis: str, metric: str,
               name: str, setups: tuple[str, ...], test: Callable[[float], bool], rule: str, why: str = "") -> Row:
    """A row on ratios controlled / passive of one metric, every controller, the given setups."""
    by_setup = {s: _ratios(runs, s, metric, name) for s in setups}
    ok = all(test(v) for s in setups for v in by_setup[s].values())
    return row(claim, case.section, line, quote, fidelity, thesis, f"{metric} {name} ratio " + _per_setup(by_setup),
               ok, rule, why, {f"{s}_{c}": by_setup[s][c] for s in setups for c in CONTROLLERS})


def _peak_torques(runs: Runs) -> str:
    return "; ".join(f"s{s[-1]}: " + _per_controller({c: runs[s, c].peak("roll_torque") for c in CONTROLLERS},
                                                      lambda v: f"{v:.0f}") for s in SETUPS)


def rows_5_1_1(runs: Runs, case: Case, fid: str) -> list[Row]:
    r = lambda *a, **k: _ratio_row(runs, case, fid, *a, **k)  # noqa: E731
    rows = [
        r("roll almost reduced to zero, both setups", 1155, "almost reduced to zero", "~0", "rms", "roll",
          SETUPS, lambda v: v <= 0.2, "ratio <= 0.2, every controller, both setups",
          f"the thesis's weights give finite gains: peak bar torque [N m] {_peak_torques(runs)}, below the "
          f"{preset('sedan', 'setup1').actuator.max_roll_torque_nm:g} N m limit"),
        r("yaw rate reduced with setup 1", 1157, "yaw rate with setup-1 is reduced", "reduced", "rms", "yaw_rate",
          ("setup1",), lambda v: v < 1, "ratio < 1"),
        r("yaw rate increased with setup 2", 1157, "while it increases with setup-2", "increased", "rms", "yaw_rate",
          ("setup2",), lambda v: v > 1, "ratio > 1"),
        r("lateral deviation decreased with setup 1", 1159, "setup-1 is decreased to a great extent", "decreased",
          "rms", "lateral_deviation", ("setup1",), lambda v: v < 1, "ratio < 1"),
        r("lateral deviation increased with setup 2", 1159, "increased with setup-2", "increased", "rms",
          "lateral_deviation", ("setup2",), lambda v: v > 1, "ratio > 1"),
        r("lateral acceleration reduced almost by 50 % with setup 1", 1161, "almost by 50%", "~0.5", "rms",
          "lateral_acceleration", ("setup1",), lambda v: 0.35 <= v <= 0.65, "ratio in [0.35, 0.65]"),
        r("steering-wheel torque decreases almost by half with setup 1", 1161, "decreases almost by half", "~0.5",
          "rms", "steering_wheel_torque", ("setup1",), lambda v: 0.35 <= v <= 0.65, "ratio in [0.35, 0.65]",
          "the bar's torque (rms [N m] "
          + _per_controller({c: runs['setup1', c].rms('roll_torque') for c in CONTROLLERS},
                                                         lambda v: f'{v:.0f}')
          + ") adds kingpin moments of its own through the front load difference and its roll steer"),
    ]
    for name, line, quote, label in (("lateral_acceleration", 1161,
                                      "comparatively less with setup-2", "lateral acceleration"),
                                     ("steering_wheel_torque", 1161, "steering torque reduction is quite small",
                                      "steering-wheel torque")):
        s1, s2 = _ratios(runs, "setup1", "rms", name), _ratios(runs, "setup2", "rms", name)
        ok = all(s1[c] < s2[c] < 1 for c in CONTROLLERS)
        rows.append(row(f"{label}: a smaller reduction with setup 2 than with setup 1", case.section, line, quote,
                        fid, "s2 reduction < s1 reduction",
                        f"rms {name} ratio " + _per_setup({"setup1": s1, "setup2": s2}),
                        ok, "s1 ratio < s2 ratio < 1, every controller",
                        values={f"{s}_{c}": v[c] for s, v in (("setup1", s1), ("setup2", s2)) for c in CONTROLLERS}))
    spreads = {(s, n): _spread(_ratios(runs, s, "rms", n)) for s in SETUPS
               for n in ("roll", "lateral_acceleration", "steering_wheel_torque")}
    worst = max(spreads, key=spreads.get)
    rows.append(row("LQR, LQI and H-inf perform similarly (roll, lateral acceleration, steering torque)", case.section,
                    1163, "all three controllers, LQR, LQI and", fid, "similar",
                    f"largest spread of the rms ratios {spreads[worst]:.3g} ({worst[1]}, {worst[0]})",
                    spreads[worst] <= 0.15, "max - min of the three controllers' ratios <= 0.15, each metric and setup",
                    "with the roll weighting LQR and LQI are practically one controller (integral weight 1 "
                    "against Q_roll 5e7, table 3.3.1)",
                    {f"{s}_{n}": v for (s, n), v in spreads.items()}))
    return rows


def rows_5_1_2(runs: Runs, case: Case, fid: str) -> list[Row]:
    r = lambda *a, **k: _ratio_row(runs, case, fid, *a, **k)  # noqa: E731
    rows = [
        r("roll decreased with setup 1", 1375, "roll angle has decreased in the case of setup-1", "decreased", "rms",
          "roll", ("setup1",), lambda v: v < 1, "ratio < 1"),
        r("roll increased with setup 2", 1375, "whereas it increases with setup-2", "increased", "rms", "roll",
          ("setup2",), lambda v: v > 1, "ratio > 1"),
    ]
    level = {s: 0.05 * runs[s, "passive"].peak("yaw_rate") for s in SETUPS}
    steady = {s: {c: runs[s, c].steady("yaw_rate") for c in CONTROLLERS} for s in SETUPS}
    rms1 = _ratios(runs, "setup1", "rms", "yaw_rate")
    ok1 = all(abs(steady["setup1"][c]) <= level["setup1"] and rms1[c] < 1 for c in CONTROLLERS)
    rows.append(row("setup 1: transient yaw oscillations reduced and the steady yaw rate reduced to zero", case.section,
                    1375, "steady state yaw rate is reduced to zero in setup-1", fid, "-> 0",
                    f"steady yaw rate [deg/s] {_per_controller({c: v / DEG for c, v in steady['setup1'].items()})}; "
                    f"rms ratio {_per_controller(rms1)}", ok1,
                    "|steady| <= 5 % of the passive peak and rms ratio < 1, every controller",
                    values={c: steady["setup1"][c] for c in CONTROLLERS}))
    ok2 = all(abs(steady["setup2"][c]) > level["setup2"] for c in CONTROLLERS)
    rows.append(row("setup 2: the yaw rate settles to a constant (non-zero) value", case.section, 1375,
                    "it settles to a constant yaw rate value", fid, "constant != 0",
                    f"steady yaw rate [deg/s] {_per_controller({c: v / DEG for c, v in steady['setup2'].items()})} "
                    f"(5 % of the passive peak: {level['setup2'] / DEG:.3g})", ok2,
                    "|steady| > 5 % of the passive peak, every controller",
                    f"passive steady yaw rate {runs['setup2', 'passive'].steady('yaw_rate') / DEG:+.2g} deg/s: our "
                    "hands-off car is stable and returns to zero yaw rate after the bump, with or without the bar",
                    values={c: steady["setup2"][c] for c in CONTROLLERS}))
    rows += [
        r("setup 1: large reduction in lateral deviation", 1377, "large reduction in lateral", "large reduction",
          "rms", "lateral_deviation", ("setup1",), lambda v: v <= 0.5, "ratio <= 0.5"),
        r("setup 2: lateral deviation almost the same with and without the controller", 1377,
          "setup-2 is almost the same", "same", "rms", "lateral_deviation", ("setup2",), lambda v: 0.8 <= v <= 1.25,
          "ratio in [0.8, 1.25]", "our setup-2 design model knows the opposite roll steer and uses it"),
        r("lateral acceleration decreases with setup 1", 1379, "lateral acceleration decreases with setup-1",
          "decreases", "rms", "lateral_acceleration", ("setup1",), lambda v: v < 1, "ratio < 1"),
        r("lateral acceleration increases with setup 2", 1379, "while it increases with setup-2", "increases", "rms",
          "lateral_acceleration", ("setup2",), lambda v: v > 1, "ratio > 1"),
    ]
    dev = {c: runs["setup1", c].rms("lateral_deviation") for c in CONTROLLERS}
    yaw, roll = _ratios(runs, "setup1", "rms", "yaw_rate"), _ratios(runs, "setup1", "rms", "roll")
    ok = min(dev, key=dev.get) == "hinf" and _spread(yaw) <= 0.15 and _spread(roll) <= 0.15
    rows.append(row("setup 1: H-inf reduces the lateral deviation most; yaw rate and roll similar", case.section, 1383,
                    "controller shows promising performance", fid, "H-inf best on deviation",
                    f"rms deviation [m] {_per_controller(dev)}; spread of rms ratios yaw {_spread(yaw):.3g}, roll "
                    f"{_spread(roll):.3g}", ok, "H-inf smallest rms deviation, spreads <= 0.15",
                    values={**{f"dev_{c}": dev[c] for c in CONTROLLERS}, "spread_yaw": _spread(yaw),
                            "spread_roll": _spread(roll)}))
    return rows


def _steady_abs_ratios(runs: Runs, setup: str, name: str) -> dict[str, float]:
    base = abs(runs[setup, "passive"].steady(name))
    return {c: abs(runs[setup, c].steady(name)) / base for c in CONTROLLERS}


def rows_5_2_1(runs: Runs, case: Case, fid: str) -> list[Row]:
    r = lambda *a, **k: _ratio_row(runs, case, fid, *a, **k)  # noqa: E731
    roll = {s: _steady_abs_ratios(runs, s, "roll") for s in SETUPS}
    rows = [row("roll almost completely reduced to zero, both setups", case.section, 1426,
                "almost completely reduced to zero", fid, "~0", "|steady roll| ratio " + _per_setup(roll),
                all(v <= 0.2 for s in SETUPS for v in roll[s].values()), "ratio <= 0.2, every controller, both setups",
                values={f"{s}_{c}": roll[s][c] for s in SETUPS for c in CONTROLLERS})]
    rows += [
        r("yaw rate considerably increased with setup 2", 1426, "yaw rate has considerably increased", "increased",
          "rms", "yaw_rate", ("setup2",), lambda v: v >= 1.5, "ratio >= 1.5"),
        r("no change in yaw rate with setup 1 (the driver compensates)", 1426,
          "There is no change in yaw rate for setup-1",
          "no change", "rms", "yaw_rate", ("setup1",), lambda v: 0.8 <= v <= 1.25, "ratio in [0.8, 1.25]",
          "the bar's roll steer takes over the driver's counter-steer (steady steering-wheel angle [deg] passive "
          f"{runs['setup1', 'passive'].steady('steering_wheel_angle') / DEG:+.2f}, "
          + _per_controller(_degrees({c: runs['setup1', c].steady('steering_wheel_angle') for c in CONTROLLERS}),
                            lambda v: f"{v:+.2f}") + "), and with it the transient yaw"),
        r("lateral deviation almost zero with setup 1", 1428, "lateral deviation seen with setup-1 is almost zero",
          "~0", "rms", "lateral_deviation", ("setup1",), lambda v: v <= 0.2, "ratio <= 0.2",
          "the bar acts only on the roll (roll weighting); the deviation during the bank's entry remains for the "
          "driver to correct"),
        r("lateral deviation larger with setup 2", 1428, "lateral deviation is more with setup-2", "more", "rms",
          "lateral_deviation", ("setup2",), lambda v: v > 1, "ratio > 1"),
        r("small reduction of lateral acceleration, not considerable (both setups)", 1428,
          "produces small reduction in lateral acceleration", "small reduction", "rms", "lateral_acceleration",
          SETUPS, lambda v: 0.7 <= v < 1.0, "ratio in [0.7, 1), every controller, both setups"),
    ]
    change = {s: {c: abs(runs[s, c].steady("steering_wheel_torque"))
                  - abs(runs[s, "passive"].steady("steering_wheel_torque"))
                  for c in CONTROLLERS} for s in SETUPS}
    passive = {s: runs[s, "passive"].steady("steering_wheel_torque") for s in SETUPS}
    lever_mm = 1e3 * vertical_load_lever_m(preset("sedan", "setup1"))
    why = ("on a steady bank the lateral forces are fixed by the slope, so the aligning moment is too; the bar "
           f"only adds its vertical-load moment ({lever_mm:.1f} mm lever) and its camber thrust, which our kingpin "
           "moment gives the same trail as the slip force")
    rows.append(row("about 0.4 N m reduction of the steady steering-wheel torque with setup 1", case.section, 1428,
                    "About 0.4Nm reduction in driving effort", fid, "-0.4 N m",
                    f"steady |torque| change [N m] {_per_controller(change['setup1'], lambda v: f'{v:+.4f}')} (passive "
                    f"{passive['setup1']:.3f})", all(-0.8 <= v <= -0.2 for v in change["setup1"].values()),
                    "change in [-0.8, -0.2] N m (within a factor 2), every controller", why,
                    {c: change["setup1"][c] for c in CONTROLLERS}))
    rows.append(row("steering-wheel torque increases with setup 2", case.section, 1428,
                    "while steering torque increases with setup-2", fid, "increase",
                    f"steady |torque| change [N m] {_per_controller(change['setup2'], lambda v: f'{v:+.4f}')} (passive "
                    f"{passive['setup2']:.3f})", all(v > 0 for v in change["setup2"].values()),
                    "change > 0, every controller",
                    why, {c: change["setup2"][c] for c in CONTROLLERS}))
    torque = {s: _ratios(runs, s, "rms", "steering_wheel_torque") for s in SETUPS}
    spreads = {(s, n): _spread(_ratios(runs, s, "rms", n)) for s in SETUPS
               for n in ("roll", "lateral_acceleration", "steering_wheel_torque")}
    worst = max(spreads, key=spreads.get)
    best = all(min(torque[s], key=torque[s].get) == "hinf" for s in SETUPS)
    rows.append(row("the three controllers similar, H-inf slightly better overall", case.section, 1430,
                    "slightly better performance", fid, "similar, H-inf best",
                    f"rms torque ratio {_per_setup(torque)}; largest spread {spreads[worst]:.3g} "
                    f"({worst[1]}, {worst[0]})",
                    best and spreads[worst] <= 0.15,
                    "H-inf lowest rms torque ratio in both setups and every spread <= 0.15",
                    values={f"spread_{s}_{n}": v for (s, n), v in spreads.items()}))
    return rows


def _exit(runs: Runs, setup: str, name: str) -> str:
    e = runs[setup, name]
    if e.terminated:
        return f"left the lane at {e.end_s:.1f} s"
    return f"final |y| {abs(e.final('lateral_deviation')):.3g} m"


def rows_5_2_2(runs: Runs, case: Case, fid: str) -> list[Row]:
    s1 = {c: runs["setup1", c] for c in POLICIES}
    level = 0.05 * s1["passive"].peak("yaw_rate")
    yaw = {c: s1[c].final("yaw_rate") for c in CONTROLLERS}
    kept = {c: not s1[c].terminated for c in CONTROLLERS}
    rows = [row("setup 1: yaw rate reduced to zero", case.section, 1490, "reduced to zero", fid, "-> 0",
                f"final yaw rate [deg/s] {_per_controller({c: v / DEG for c, v in yaw.items()})}; "
                + ", ".join(f"{LABELS[c]} {_exit(runs, 'setup1', c)}" for c in CONTROLLERS)
                + f"; passive {_exit(runs, 'setup1', 'passive')}",
                all(kept[c] and abs(yaw[c]) <= level for c in CONTROLLERS),
                "every controller stays in the lane with |final yaw rate| <= 5 % of the passive peak",
                "left the lane: " + ", ".join(LABELS[c] for c in CONTROLLERS if not kept[c])
                if not all(kept.values()) else "",
                {c: yaw[c] for c in CONTROLLERS})]
    dev = {c: abs(s1[c].final("lateral_deviation")) for c in ("lqi", "hinf")}
    drift = {c: _drift(s1[c]) for c in CONTROLLERS}
    rows.append(row("setup 1: close to zero lateral deviation (LQI, H-inf)", case.section, 1490,
                    "produces close to zero lateral deviations", fid, "~0",
                    ", ".join(f"{LABELS[c]} {_exit(runs, 'setup1', c)}" for c in ("lqi", "hinf")),
                    all(kept[c] and dev[c] <= 0.15 for c in ("lqi", "hinf")),
                    "in the lane with final |y| <= 0.15 m (a tenth of the 1.5 m lane limit)",
                    "one input cannot null both: with the yaw rate held at zero the car still slides down the "
                    "slope (lateral drift over the last second [m/s] "
                    f"{_per_controller(drift, lambda v: f'{v:+.3f}')}); "
                    "holding the lane needs an uphill heading, which yaw-angle tracking to zero does not give",
                    {**{c: dev[c] for c in dev}, **{f"drift_{c}": drift[c] for c in drift}}))
    ay = {c: s1[c].final("lateral_acceleration") for c in CONTROLLERS}
    level_ay = 0.05 * s1["passive"].peak("lateral_acceleration")
    rows.append(row("setup 1: lateral acceleration reduced to zero", case.section, 1490,
                    "lateral acceleration for the controller with setup-1 is reduced to zero", fid, "-> 0",
                    f"final a_y [m/s^2] {_per_controller(ay)}",
                    all(kept[c] and abs(ay[c]) <= level_ay for c in CONTROLLERS),
                    "every controller in the lane with |final a_y| <= 5 % of the passive peak", values=ay))
    s2 = {c: runs["setup2", c] for c in POLICIES}
    exit_p = s2["passive"].end_s if s2["passive"].terminated else math.inf
    ok = all(s2[c].terminated and s2[c].end_s <= exit_p for c in CONTROLLERS)
    rows.append(row("setup 2: the bar drives the car towards instability, lateral deviation larger than without",
                    case.section, 1492, "drives the system towards instability", fid,
                    "leaves the lane, worse than passive",
                    ", ".join(f"{LABELS[c]} {_exit(runs, 'setup2', c)}" for c in POLICIES)
                    + f"; H-inf final roll {s2['hinf'].final('roll') / DEG:+.2f} deg", ok,
                    "every controller leaves the lane (|y| > 1.5 m), no later than the passive car",
                    "the passive car leaves the lane too; our setup-2 controllers know the opposite roll steer and "
                    "delay the exit" if not ok else "",
                    {f"exit_{c}": (s2[c].end_s if s2[c].terminated else None) for c in POLICIES}))
    lqr_dev = abs(s1["lqr"].final("lateral_deviation"))
    ok = kept["lqr"] and all(kept[c] and dev[c] <= 0.15 < lqr_dev for c in ("lqi", "hinf"))
    rows.append(row("setup 1: deviation reaches zero with LQI and H-inf, LQR keeps an offset", case.section, 1494,
                    "there is some offset using LQR", fid, "LQI, H-inf ~0; LQR offset",
                    ", ".join(f"{LABELS[c]} {_exit(runs, 'setup1', c)}" for c in CONTROLLERS), ok,
                    "LQI and H-inf final |y| <= 0.15 m, LQR's larger, all in the lane",
                    values={"lqr": lqr_dev, **dev}))
    return rows


def _drift(e: Episode) -> float:
    """Mean lateral velocity relative to the lane over the last STEADY_WINDOW_S [m/s]."""
    n = max(2, int(round(STEADY_WINDOW_S / e.dt)))
    y, t = e.signals["lateral_deviation"][-n:], e.signals["time"][-n:]
    return float((y[-1] - y[0]) / (t[-1] - t[0]))


def _heading_error(e: Episode) -> float:
    """Yaw-angle tracking error at the end, integral of (yaw rate - reference) dt [rad] (thesis 3.1, eq. 3.5)."""
    return float(np.sum(e.signals["yaw_rate"] - e.signals["yaw_rate_ref"]) * e.dt)


def rows_5_3_1(runs: Runs, case: Case, fid: str) -> list[Row]:
    def steady(name):
        return {s: {c: runs[s, c].steady(name) / runs[s, "passive"].steady(name) for c in CONTROLLERS} for s in SETUPS}

    yaw = steady("yaw_rate")
    rows = [row("the desired yaw rate achieved with both setups", case.section, 1540,
                "sired yaw rate is achieved with both the kinematic setups", fid, "achieved",
                "steady yaw rate / passive " + _per_setup(yaw, lambda v: f"{v:.4f}"),
                all(abs(v - 1) <= 0.02 for s in SETUPS for v in yaw[s].values()),
                "within 2 % of the passive car's (the driver holds the lane), every controller, both setups",
                f"the bar's reference ({runs['setup1', 'passive'].steady('yaw_rate_ref') / DEG:.3f} deg/s, 1.1 x the "
                "lane's) is not reached: the driver holds the lane",
                {f"{s}_{c}": yaw[s][c] for s in SETUPS for c in CONTROLLERS})]
    dev = {s: {c: runs[s, c].steady("lateral_deviation") - runs[s, "passive"].steady("lateral_deviation")
               for c in CONTROLLERS} for s in SETUPS}
    rows.append(row("the same lateral deviation with both setups (as without the controller)", case.section, 1540,
                    "same lateral deviation is achieved", fid, "same",
                    "steady deviation minus passive [m] " + _per_setup(dev, lambda v: f"{v:+.3f}"),
                    all(abs(v) <= 0.05 for s in SETUPS for v in dev[s].values()),
                    "|difference| <= 0.05 m, every controller",
                    "our pure-pursuit driver's steady offset depends on the steer it needs, which the bar's roll "
                    "steer changes",
                    {f"{s}_{c}": dev[s][c] for s in SETUPS for c in CONTROLLERS}))
    ay = steady("lateral_acceleration")
    body = {s: {c: _body_lateral_acceleration(runs[s, c]) / _body_lateral_acceleration(runs[s, "passive"])
                for c in CONTROLLERS} for s in SETUPS}
    why = ("at a fixed path a_y = V yaw_rate, whatever the bar does; a body-fixed sensor, a_y cos(roll) + g sin(roll), "
           f"would read ratios {_per_setup(body)}")
    rows.append(row("setup 1: steady lateral acceleration decreases (same yaw rate)", case.section, 1542,
                    "lateral acceleration for the controller with setup-1 decreases", fid, "decreases",
                    "steady a_y / passive " + _per_setup({"setup1": ay["setup1"]}, lambda v: f"{v:.4f}"),
                    all(v < 0.98 for v in ay["setup1"].values()), "ratio < 0.98, every controller", why,
                    {c: ay["setup1"][c] for c in CONTROLLERS}))
    rows.append(row("setup 2: steady lateral acceleration unchanged", case.section, 1542,
                    "lateral acceleration with setup-2 remains unchanged", fid, "unchanged",
                    "steady a_y / passive " + _per_setup({"setup2": ay["setup2"]}, lambda v: f"{v:.4f}"),
                    all(abs(v - 1) <= 0.02 for v in ay["setup2"].values()), "within 2 %, every controller",
                    values={c: ay["setup2"][c] for c in CONTROLLERS}))
    torque = steady("steering_wheel_torque")
    bar = {c: runs["setup1", c].steady("roll_torque") for c in CONTROLLERS}
    why = ("the path fixes the front lateral force and with it the aligning moment; the bar changes only the "
           f"vertical-load moment (steady bar torque [N m] {_per_controller(bar, lambda v: f'{v:.0f}')})")
    rows.append(row("setup 1: considerable reduction in steady steering-wheel torque", case.section, 1542,
                    "considerable reduction in steady state steering wheel torque", fid, "considerable reduction",
                    "steady torque / passive " + _per_setup({"setup1": torque["setup1"]}, lambda v: f"{v:.4f}"),
                    all(v <= 0.9 for v in torque["setup1"].values()), "ratio <= 0.9 (at least 10 %), every controller",
                    why, {c: torque["setup1"][c] for c in CONTROLLERS}))
    rows.append(row("setup 2: no such reduction ('cannot be achieved by using setup-2'; l. 1542 says both)",
                    case.section,
                    1544, "cannot be achieved by using setup-2", fid, "no considerable reduction",
                    "steady torque / passive " + _per_setup({"setup2": torque["setup2"]}, lambda v: f"{v:.4f}"),
                    all(v > 0.9 for v in torque["setup2"].values()), "ratio > 0.9, every controller",
                    values={c: torque["setup2"][c] for c in CONTROLLERS}))
    roll = {s: {c: runs[s, c].steady("roll") for c in CONTROLLERS} for s in SETUPS}
    passive_roll = {s: runs[s, "passive"].steady("roll") for s in SETUPS}
    rows.append(row("setup 1: the body rolls into the corner", case.section, 1544, "body rolls into the corner",
                    fid, "into the corner", f"steady roll [deg] {_per_controller(_degrees(roll['setup1']))} "
                    f"(passive {passive_roll['setup1'] / DEG:+.3f}; left corner: into it is negative)",
                    all(v < 0 for v in roll["setup1"].values()), "steady roll < 0 (left side down), every controller",
                    values={c: roll["setup1"][c] for c in CONTROLLERS}))
    ratio = {c: abs(roll["setup2"][c]) / abs(passive_roll["setup2"]) for c in CONTROLLERS}
    rows.append(row("setup 2: roll slightly reduced", case.section, 1544, "roll angle is slightly reduced with setup-2",
                    fid, "slightly reduced", f"|steady roll| ratio {_per_controller(ratio)}",
                    all(0.5 <= v < 1 for v in ratio.values()), "ratio in [0.5, 1), every controller",
                    "to add yaw with setup 2 the bar rolls the body out of the corner", ratio))
    lqi, hinf = runs["setup1", "lqi"], runs["setup1", "hinf"]
    dyaw = abs(lqi.steady("yaw_rate") / hinf.steady("yaw_rate") - 1)
    t = _ratios(runs, "setup1", "rms", "steering_wheel_torque")
    rows.append(row("setup 1: LQI and H-inf perform equally well", case.section, 1546, "performed equally well", fid,
                    "equal", f"steady yaw rates differ by {100 * dyaw:.2g} %; rms torque ratio LQI {t['lqi']:.3g}, "
                    f"Hinf {t['hinf']:.3g}; steady roll LQI {lqi.steady('roll') / DEG:+.2f}, Hinf "
                    f"{hinf.steady('roll') / DEG:+.2f} deg", dyaw <= 0.01 and abs(t["lqi"] - t["hinf"]) <= 0.1,
                    "steady yaw rates within 1 % and rms torque ratios within 0.1",
                    values={"yaw_rel_diff": dyaw, "torque_lqi": t["lqi"], "torque_hinf": t["hinf"]}))
    return rows


def _body_lateral_acceleration(e: Episode) -> float:
    """Steady lateral specific force along the rolled body's y axis [m/s^2]: a_y cos(roll) + g sin(roll)
    (ISO 8855: positive roll lifts the left side, so +y tilts upwards)."""
    roll = e.steady("roll")
    return e.steady("lateral_acceleration") * math.cos(roll) + plant.GRAVITY_MPS2 * math.sin(roll)


def rows_5_3_2(runs: Runs, case: Case, fid: str) -> list[Row]:
    def steady(name):
        return {s: {c: runs[s, c].steady(name) / runs[s, "passive"].steady(name) for c in CONTROLLERS} for s in SETUPS}

    yaw = steady("yaw_rate")
    ref = runs["setup1", "passive"].steady("yaw_rate_ref") / runs["setup1", "passive"].steady("yaw_rate")
    rows = [
        row("setup 1: the bar raises the steady yaw rate", case.section, 1588,
            "increase the steady state yaw rate with setup-1", fid, "raised",
            "steady yaw rate / passive " + _per_setup({"setup1": yaw["setup1"]}, lambda v: f"{v:.4f}")
            + f" (reference {ref:.2f})", all(v >= 1.05 for v in yaw["setup1"].values()),
            "ratio >= 1.05 (half the 10 % asked), every controller", values={c: yaw["setup1"][c] for c in CONTROLLERS}),
        row("setup 2: no improvement of the yaw rate", case.section, 1588, "no improvements can be seen with setup-2",
            fid, "none", "steady yaw rate / passive " + _per_setup({"setup2": yaw["setup2"]}, lambda v: f"{v:.4f}"),
            all(v <= 1.02 for v in yaw["setup2"].values()), "ratio <= 1.02, every controller",
            "our setup-2 design model knows the opposite roll steer: a negative torque adds yaw (less well)",
            {c: yaw["setup2"][c] for c in CONTROLLERS}),
    ]
    gap = {s: abs(runs[s, "passive"].final("lateral_deviation")) for s in SETUPS}
    gain = {s: {c: runs[s, c].final("lateral_deviation") - runs[s, "passive"].final("lateral_deviation")
                for c in CONTROLLERS} for s in SETUPS}
    rows.append(row("setup 1: the lateral deviation (into the turn) increases considerably", case.section, 1588,
                    "lateral deviation with setup-1 increases considerably", fid, "increases",
                    "displacement into the turn vs passive [m] "
                    f"{_per_controller(gain['setup1'], lambda v: f'{v:+.4f}')} "
                    f"(passive {gap['setup1']:.4f} m short of the 1.1 x lane)",
                    all(v >= 0.5 * gap["setup1"] for v in gain["setup1"].values()),
                    "gain >= half the passive car's shortfall to the scaled lane, every controller",
                    values={c: gain["setup1"][c] for c in CONTROLLERS}))
    rows.append(row("setup 2: lateral deviation the same as without the controller", case.section, 1588,
                    "it remains same with setup-2", fid, "same",
                    f"displacement vs passive [m] {_per_controller(gain['setup2'], lambda v: f'{v:+.4f}')} (passive "
                    f"shortfall {gap['setup2']:.4f} m)",
                    all(abs(v) <= 0.2 * gap["setup2"] for v in gain["setup2"].values()),
                    "|gain| <= 20 % of the passive shortfall, every controller",
                    values={c: gain["setup2"][c] for c in CONTROLLERS}))
    wheel = {s: {c: runs[s, c].steady("front_steer_angle") - runs[s, "passive"].steady("front_steer_angle")
                 for c in CONTROLLERS} for s in SETUPS}
    hand = {s: {c: runs[s, c].steady("steering_wheel_angle") - runs[s, "passive"].steady("steering_wheel_angle")
                for c in CONTROLLERS} for s in SETUPS}
    fmt = lambda v: f"{v / DEG:+.4f}"  # noqa: E731
    for s, sign, quote in (("setup1", 1.0, "increase in steering wheel angle with setup-1"),
                           ("setup2", -1.0, "steering wheel angles decreases with setup-2")):
        rows.append(row(f"{s}: the 'steering wheel angle' {'increases' if sign > 0 else 'decreases'} (read as the "
                        "front road-wheel angle, see 4.3)", case.section, 1590, quote, fid,
                        "increases" if sign > 0 else "decreases",
                        f"road-wheel angle change [deg] {_per_controller(wheel[s], fmt)}; steering-wheel angle change "
                        f"[deg] {_per_controller(hand[s], fmt)}", all(sign * v > 0 for v in wheel[s].values()),
                        f"road-wheel angle change {'> 0' if sign > 0 else '< 0'}, every controller",
                        "" if sign > 0 else "with setup 2 our controllers add yaw with a negative torque, whose "
                        "roll steer also steers the road wheels into the turn", {c: wheel[s][c] for c in CONTROLLERS}))
    ay = steady("lateral_acceleration")
    rows.append(row("setup 1: lateral acceleration increases to a new steady state", case.section, 1592,
                    "setup-1 is increases to new steady state", fid, "increases",
                    "steady a_y / passive " + _per_setup({"setup1": ay["setup1"]}, lambda v: f"{v:.4f}"),
                    all(v >= 1.05 for v in ay["setup1"].values()), "ratio >= 1.05, every controller",
                    values={c: ay["setup1"][c] for c in CONTROLLERS}))
    rows.append(row("setup 2: lateral acceleration unchanged", case.section, 1592,
                    "setup-2 remains unchanged", fid, "unchanged",
                    "steady a_y / passive " + _per_setup({"setup2": ay["setup2"]}, lambda v: f"{v:.4f}"),
                    all(abs(v - 1) <= 0.02 for v in ay["setup2"].values()), "within 2 %, every controller",
                    "a_y = V yaw_rate follows the yaw rate, which our setup-2 controllers raise",
                    {c: ay["setup2"][c] for c in CONTROLLERS}))
    roll = {s: {c: runs[s, c].steady("roll") for c in CONTROLLERS} for s in SETUPS}
    p_roll = {s: runs[s, "passive"].steady("roll") for s in SETUPS}
    rows.append(row("setup 1: the body rolls into the corner", case.section, 1594,
                    "body rolls and reaches a steady state into the corner", fid, "into the corner",
                    f"steady roll [deg] {_per_controller(_degrees(roll['setup1']), lambda v: f'{v:+.4f}')} "
                    f"(passive {p_roll['setup1'] / DEG:+.4f})", all(v < 0 for v in roll["setup1"].values()),
                    "steady roll < 0 (left side down), every controller",
                    values={c: roll["setup1"][c] for c in CONTROLLERS}))
    rows.append(row("setup 2: roll close to zero", case.section, 1594, "roll angle is close to zero with setup-2", fid,
                    "~0", f"steady roll [deg] {_per_controller(_degrees(roll['setup2']), lambda v: f'{v:+.4f}')} "
                    f"(passive {p_roll['setup2'] / DEG:+.4f})",
                    all(abs(v) <= abs(p_roll["setup2"]) for v in roll["setup2"].values()),
                    "|steady roll| <= the passive car's, every controller",
                    "all rolls here are below 0.02 deg: the 1 N m corner is very gentle",
                    {c: roll["setup2"][c] for c in CONTROLLERS}))
    heading = {c: abs(_heading_error(runs["setup1", c])) for c in CONTROLLERS}
    dev = {c: abs(runs["setup1", c].final("lateral_deviation")) for c in CONTROLLERS}
    text = (f"final yaw-angle error [mrad] {_per_controller(heading, lambda v: f'{1e3 * v:.3f}')}; final |y| to the "
            f"1.1 x lane [m] {_per_controller(dev, lambda v: f'{v:.4f}')}")
    rows.append(row("setup 1: H-inf slightly better than LQI (tracking the yaw angle)", case.section, 1596,
                    "performed slightly better than LQI", fid, "H-inf < LQI", text, heading["hinf"] < heading["lqi"],
                    "H-inf's final |yaw-angle error| (integral of yaw rate - reference) smaller than LQI's",
                    values={**{f"heading_{c}": heading[c] for c in CONTROLLERS},
                            **{f"dev_{c}": dev[c] for c in CONTROLLERS}}))
    lqr = runs["setup1", "lqr"]
    rows.append(row("setup 1: LQR performance not satisfactory", case.section, 1596,
                    "LQR performance is not satisfactory",
                    fid, "LQR worst", text, max(heading, key=heading.get) == "lqr",
                    "LQR's final |yaw-angle error| the largest of the three",
                    "without integral action LQR keeps a steady yaw-rate error (steady yaw rate / reference "
                    f"{lqr.steady('yaw_rate') / lqr.steady('yaw_rate_ref'):.3f})",
                    {f"heading_{c}": heading[c] for c in CONTROLLERS}))
    return rows


CASE_ROWS = {"5.1.1": rows_5_1_1, "5.1.2": rows_5_1_2, "5.2.1": rows_5_2_1, "5.2.2": rows_5_2_2,
             "5.3.1": rows_5_3_1, "5.3.2": rows_5_3_2}


# --- figures (matplotlib object API, no pyplot state) ---------------------------------------------------

def _figure(rows: int, cols: int, size: tuple[float, float]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False)


def _save(fig, path: Path) -> Path:
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90)
    write_atomic_bytes(path, buffer.getvalue())
    return path


def plot_fig44(runs: dict, path: Path, fidelity: str) -> Path:
    """Thesis fig. 4.4e/f analogue: both angles against time and against the yaw rate, hands off, constant
    +-2000 N m from 1 s, setups 1 and 2."""
    fig, axes = _figure(2, 2, (10.0, 7.0))
    for i, setup in enumerate(SETUPS):
        for torque, color in ((KC_STEP_NM, "C0"), (-KC_STEP_NM, "C3")):
            t = runs[setup, torque]
            for name, style, label in (("steering_wheel_angle", "-", "steering-wheel angle"),
                                       ("front_steer_angle", "--", "front road-wheel angle")):
                axes[i, 0].plot(t["time"], t[name] / DEG, style, color=color, label=f"{label}, {torque:+.0f} N m")
                axes[i, 1].plot(t["yaw_rate"] / DEG, t[name] / DEG, style, color=color,
                                                 label=f"{label}, {torque:+.0f} N m")
        axes[i, 0].set_title(f"{setup}: angles, hands off, constant roll torque from {CONSTANT_TORQUE_START_S:g} s")
        axes[i, 1].set_title(f"{setup}: angle vs yaw rate (thesis fig. 4.4{'ef'[i]})")
        axes[i, 0].set_xlabel("time [s]")
        axes[i, 1].set_xlabel("yaw rate [deg/s]")
        for ax in axes[i]:
            ax.set_ylabel("angle [deg]")
            ax.grid(True, alpha=0.3)
        axes[i, 0].legend(fontsize=7)
    fig.suptitle(f"Fig. 4.4e/f analogue ({fidelity} fidelity)")
    return _save(fig, path)


PANELS = {
    "in_loop": (("roll", 1 / DEG, "roll [deg]"), ("yaw_rate", 1 / DEG, "yaw rate [deg/s]"),
                ("lateral_deviation", 1.0, "lateral deviation [m]"), ("lateral_acceleration", 1.0, "a_y [m/s^2]"),
                ("steering_wheel_torque", 1.0, "SW torque [N m]")),
    "hands_off": (("roll", 1 / DEG, "roll [deg]"), ("yaw_rate", 1 / DEG, "yaw rate [deg/s]"),
                  ("lateral_deviation", 1.0, "lateral deviation [m]"), ("lateral_acceleration", 1.0, "a_y [m/s^2]"),
                  ("front_steer_angle", 1 / DEG, "road-wheel angle [deg]")),
}
"""Per driver mode: (signal, factor from SI, axis label) of the chapter-5 figure rows."""


def plot_case(case: Case, runs: Runs, path: Path, fidelity: str) -> Path:
    """One chapter-5 figure: passive, LQR, LQI and H-inf, setup 1 and setup 2 side by side."""
    panels = PANELS[case.driver]
    fig, axes = _figure(len(panels), 2, (11.0, 12.0))
    colors = {"passive": "k", "lqr": "C0", "lqi": "C1", "hinf": "C2"}
    for j, setup in enumerate(SETUPS):
        for i, (name, factor, label) in enumerate(panels):
            ax = axes[i, j]
            for policy in POLICIES:
                e = runs[setup, policy]
                ax.plot(e.signals["time"], e.signals[name] * factor, color=colors[policy], label=LABELS[policy])
            if name == "yaw_rate" and np.any(runs[setup, "passive"].signals["yaw_rate_ref"]):
                e = runs[setup, "passive"]
                ax.plot(e.signals["time"], e.signals["yaw_rate_ref"] * factor, ":", color="grey", label="reference")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[0, j].set_title(f"{setup}")
        axes[-1, j].set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"Thesis {case.section}: {case.title} ({case.weighting} weighting, {fidelity} fidelity)")
    return _save(fig, path)


# --- model checks (not thesis claims) ----------------------------------------------------------------------

@dataclass(frozen=True)
class Check:
    """A check of our own model behind the rows: whether a linear fidelity's assumption holds there."""

    name: str
    text: str
    ok: bool
    values: dict = field(default_factory=dict)


def friction_checks(fidelity: str, constant: dict, nonlinear: dict, hands_off_runs: dict[str, Runs]) -> list[Check]:
    """Hands off, the linear fidelities hold the rack friction in its stuck limit, a spring sigma
    (``steering.friction_rate_linear``), which does not bound |T_f| by the Coulomb level T_c as Dahl's law
    does. Where |T_f| > T_c the nonlinear fidelity (the full Dahl law) slides; its result is given beside."""
    t_c = preset("sedan", "setup1").steering.friction_torque_nm
    peak = {s: float(np.max(np.abs(constant[s, KC_STEP_NM]["steering_friction_torque"]))) for s in SETUPS}
    final = lambda runs, s, n: float(runs[s, KC_STEP_NM][n][-1])  # noqa: E731
    text = "; ".join(
        f"s{s[-1]}: max |T_f| {peak[s]:.2f} N m; nonlinear: steering-wheel angle "
        f"{final(nonlinear, s, 'steering_wheel_angle') / DEG:+.2f} "
        f"deg, road-wheel angle {final(nonlinear, s, 'front_steer_angle') / DEG:+.3f} deg, yaw rate "
        f"{final(nonlinear, s, 'yaw_rate'):+.4f} rad/s (ours {final(constant, s, 'yaw_rate'):+.4f})" for s in SETUPS)
    checks = [Check(f"fig. 4.4e/f runs ({fidelity}): +2000 N m hands off, rack friction within T_c = {t_c:g} N m",
                    text, all(v <= t_c * 1.001 for v in peak.values()),
                    {f"peak_{s}": peak[s] for s in SETUPS} | {f"nonlinear_yaw_{s}": final(nonlinear, s, "yaw_rate")
                                                              for s in SETUPS})]
    for section, runs in hands_off_runs.items():
        worst = {key: float(np.max(np.abs(e.signals["steering_friction_torque"]))) for key, e in runs.items()}
        key = max(worst, key=worst.get)
        passive = max(worst[s, "passive"] for s in SETUPS)
        ok = worst[key] <= t_c * 1.001
        text = f"max |T_f| {worst[key]:.2f} N m ({key[0]}, {LABELS[key[1]]}), passive {passive:.2f} N m"
        if not ok:
            text += "; " + _nonlinear_passive(next(c for c in CASES if c.section == section), runs)
        checks.append(Check(f"{section} runs ({fidelity}): rack friction within T_c = {t_c:g} N m", text, ok,
                            {"max_friction_nm": worst[key], "passive_max_friction_nm": passive}))
    return checks


def _nonlinear_passive(case: Case, runs: Runs) -> str:
    """The passive car of ``case`` on the nonlinear fidelity against ours: rms and steady yaw rate."""
    parts = []
    for s in SETUPS:
        env = make_env(case, s, "nonlinear")
        e = record_episode(env, make_policy("passive", env, case))
        env.close()
        ours = runs[s, "passive"]
        parts.append(f"s{s[-1]} rms {e.rms('yaw_rate') / DEG:.3f} vs {ours.rms('yaw_rate') / DEG:.3f}, steady "
                     f"{e.steady('yaw_rate') / DEG:+.3f} vs {ours.steady('yaw_rate') / DEG:+.3f} deg/s")
    return "passive yaw rate, nonlinear vs ours: " + "; ".join(parts)


# --- the report ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Reproduction:
    rows: tuple[Row, ...]
    figures: tuple[str, ...]
    fidelity: str
    cases: tuple[str, ...]
    wall_time_s: float
    checks: tuple[Check, ...] = ()


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def command(rep: Reproduction) -> str:
    """The command line that regenerates ``rep`` (output directory aside)."""
    words = ["aarb reproduce"]
    if rep.fidelity != DEFAULT_FIDELITY:
        words.append(f"--fidelity {rep.fidelity}")
    if set(rep.cases) != set(CASE_KEYS):
        words.append("--cases " + " ".join(rep.cases))
    return " ".join(words)


def markdown(rep: Reproduction) -> str:
    """reproduction.md: the method, the verdict counts, the table, the figures."""
    counts = {v: sum(r.verdict == v for r in rep.rows) for v in VERDICTS}
    lines = [
        "# Reproduction of the thesis's quantitative claims",
        "",
        f"Thesis: A. B. Birur Satish, *Steering Effects of Active Suspensions*, Chalmers 2019:98; line numbers "
        f"cite `{THESIS_TEXT}`. Regenerate with `{command(rep)}` ({rep.wall_time_s:.0f} s).",
        "",
        f"Chapter 5 on the `{rep.fidelity}` fidelity (cases {', '.join(rep.cases) or 'none'}), sensor noise 0, "
        "seed 0, the thesis's tunings (tables 3.3: roll weighting in the loop on bumps and the bank, yaw-rate "
        f"weighting in the loop in the corner and hands off), in-loop driver delay {EnvConfig().driver_delay_s:g} s. "
        "Ratio = controlled / passive; bumps: RMS over the episode; bank and corner: steady value = mean over the "
        f"last {STEADY_WINDOW_S:g} s. Verdict: *reproduced* if ours meets the row's rule, *contradicted* if not, "
        "*not comparable* if the thesis's quantity has no counterpart here. Hands-off rows on a linear fidelity "
        "rest on its stuck rack friction: see the model checks below the table.",
        "",
        f"Verdicts: {counts[REPRODUCED]} reproduced, {counts[CONTRADICTED]} contradicted, {counts[NOT_COMPARABLE]} "
        "not comparable.",
        "",
        "| # | claim | thesis (line) | model | thesis value | ours | verdict | reason |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for i, r in enumerate(rep.rows, 1):
        lines.append("| " + " | ".join(_cell(x) for x in (i, r.claim, f"{r.section} (l. {r.line})", r.model, r.thesis,
                                                            r.ours, r.verdict, r.reason)) + " |")
    if rep.checks:
        lines += ["", "## Model checks (not thesis claims)", "",
                  "Hands off, the linear fidelities keep the rack friction stuck (a spring, "
                  "`steering.friction_rate_linear`), which does not bound it by its Coulomb level as the nonlinear "
                  "fidelity's Dahl law does. Where a check fails, rows on those runs rest on a wheel the real "
                  "friction would not hold.", ""]
        lines += [f"- {'ok' if c.ok else 'FAILS'}: {c.name}: {c.text}" for c in rep.checks]
    if rep.figures:
        lines += ["", "Figures: " + ", ".join(f"`{Path(f).name}`" for f in rep.figures)]
    return "\n".join(lines) + "\n"


def prepare_out_dir(out_dir: str | os.PathLike) -> Path:
    """Create ``out_dir`` (parents too) and check that it can be written; ReproduceError if not."""
    path = Path(out_dir)
    if path.exists() and not path.is_dir():
        raise ReproduceError(f"--out-dir {str(path)!r} exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-"):
            pass
    except OSError as error:
        raise ReproduceError(f"--out-dir {str(path)!r} is not writable: {error.strerror or error}") from None
    return path


def reproduce(out_dir: str | os.PathLike, cases: tuple[str, ...] = CASE_KEYS, fidelity: str = DEFAULT_FIDELITY,
              figures: bool = True, progress: Callable[[str], None] | None = None) -> Path:
    """Run every claim and write reproduction.md (+ .json, + figures) into ``out_dir``; returns the .md path."""
    if fidelity not in FIDELITIES:
        raise ReproduceError(f"fidelity {fidelity!r} is not allowed; allowed: {list(FIDELITIES)}")
    unknown = [c for c in cases if c not in CASE_KEYS]
    if unknown:
        raise ReproduceError(f"unknown case(s) {unknown}; allowed: {list(CASE_KEYS)}")
    out = prepare_out_dir(out_dir)
    with threadpool_limits(limits=1):  # small matrices: BLAS threads only contend (40 s -> 32 s on 2 cores)
        rep = run_all(out, cases, fidelity, figures, progress or (lambda message: None))
    path = out / "reproduction.md"
    write_atomic_bytes(path, markdown(rep).encode())
    payload = {"fidelity": fidelity, "cases": list(cases), "wall_time_s": rep.wall_time_s, "figures": list(rep.figures),
               "rows": [asdict(r) for r in rep.rows], "checks": [asdict(c) for c in rep.checks]}
    write_atomic_bytes(out / "reproduction.json", json.dumps(payload, indent=1, default=_json_default).encode())
    return path


def run_all(out: Path, cases: tuple[str, ...], fidelity: str, figures: bool,
            say: Callable[[str], None]) -> Reproduction:
    """Every row and check; the figures go to ``out``."""
    start = time.perf_counter()
    say("plant (chapter 2, 3.2)")
    rows = a1_rows() + stability_rows() + norm_rows() + dc_rows() + [understeer_row()]
    say("K&C (4.4)")
    rows += kc_rows()
    say("fig. 4.4 (4.3)")
    constant = constant_torque_runs(fidelity)
    nonlinear = constant if fidelity == "nonlinear" else constant_torque_runs("nonlinear")
    rows += fig44_rows(constant, fidelity, nonlinear) + [corner_constant_torque_row(fidelity)]
    written = [str(plot_fig44(constant, out / "fig4_4ef.png", fidelity))] if figures else []
    hands_off: dict[str, Runs] = {}
    for case in (c for c in CASES if c.section in cases):
        say(f"{case.section} {case.title}")
        runs = run_case(case, fidelity)
        rows += CASE_ROWS[case.section](runs, case, fidelity)
        if case.driver == "hands_off":
            hands_off[case.section] = runs
        if figures:
            name = f"ch{case.section.replace('.', '_')}_{case.scenario}_{case.driver}.png"
            written.append(str(plot_case(case, runs, out / name, fidelity)))
    say("model checks (rack friction, against the nonlinear fidelity)")
    checks = friction_checks(fidelity, constant, nonlinear, hands_off)
    return Reproduction(tuple(rows), tuple(written), fidelity, tuple(cases), time.perf_counter() - start, tuple(checks))


def _json_default(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def main_args(args) -> int:
    """The ``aarb reproduce`` command (``agents.cli``)."""
    out_dir = args.out_dir or str(Path("runs") / f"reproduce-{time.strftime('%Y%m%d-%H%M%S')}")
    path = reproduce(out_dir, tuple(args.cases or CASE_KEYS), args.fidelity, figures=not args.no_figures,
                     progress=lambda message: print(f"aarb reproduce: {message}", flush=True))
    print(path.read_text())
    print(f"report: {path}")
    return 0
