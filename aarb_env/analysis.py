"""What a vehicle engineer checks first about the plant, for one preset, kinematic setup and speed.

Pure functions return data (frozen dataclasses); the ``plot_*`` functions write PNGs with matplotlib's
object API (no pyplot state); ``format_report`` prints plain-text tables. ``analyze`` runs everything.

1. Poles of the reduced (8 states, eq. 2.44) and full (16 states, eq. 2.41) models: natural frequency
   [Hz] and damping ratio per mode, left half plane or not (thesis 2.9, fig. 2.8).
2. Controllability from ``roll_torque`` by the PBH rank test, and stabilisability (thesis 2.9).
3. H-infinity norms of G (roll torque -> states) and Gd (disturbances -> states), the small-gain
   product (thesis 3.2, eq. 3.10).
4. DC gains roll torque -> roll and -> yaw rate [dB] (thesis 2.11).
5. Bode plots of both, setup 1 and setup 2 overlaid (thesis fig. 2.14).
6. The K&C sensitivity table (thesis 4.4, tables 4.1/4.2): steering-wheel torque and yaw rate after a
   +-2000 N m roll-torque step at 100 km/h, steering wheel held at 0 deg; bump steer and camber, and
   static toe and camber through the tyres' load sensitivity; the thesis's figures with its "BS 0.1".

SI units inside; dB and degrees only in the outputs, named so (``*_db``, ``*_deg``, ``*_deg_per_s``).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace

import control
import numpy as np
import scipy.linalg

from aarb_env import assembly, plant
from aarb_env.driver import Driver
from aarb_env.tyres import LateralTyres
from aarb_env.vehicle import KINEMATIC_SETUPS, KMH, WHEELS, VehicleParams, preset

# --- thesis reference values ----------------------------------------------------------------------------

THESIS_G_HINF = 7.9926e-4
"""||G||_inf, roll torque -> 8 states, thesis 3.2 (mixed units: state units per N m)."""
THESIS_GD_HINF = 29.1711
"""||Gd||_inf, road heights and steer angles (eq. 2.43) -> 8 states, thesis 3.2 (mixed units)."""
THESIS_ROLL_DC_DB = -85.0
"""DC gain roll torque -> roll angle, "about -85 dB for both the kinematic setup[s]" (thesis 2.11)."""
THESIS_YAW_RATE_DC_DB = {"setup1": -95.0, "setup2": -100.0}
"""DC gain roll torque -> yaw, thesis 2.11: "about -95dB and -100db for setup-1 and setup-2". The text
prints it as TF(T_arb -> psi_ddot), but a yaw acceleration has no DC gain: it is the yaw rate."""

KC_AXES = ("BS base", "BS +30%", "BC base", "BC +30%", "toe base", "toe +30%", "camber base", "camber +30%")
"""Rows and columns of the K&C table, in the order of thesis tables 4.1/4.2 (BS 0.1, BS 0.13, BC 0.1,
BC 0.13, toe 0.01, toe 0.013, camber 0.01, camber 0.013): base value and +30 %."""

# Thesis table 4.1 (steering-wheel torque [N m]) and table 4.2 (yaw rate [deg/s]) after a roll-torque
# step at 100 km/h, steering wheel at 0 deg (thesis 4.4), copied from the text. Axes as KC_AXES
# (thesis: BS [rad/m] 0.1/0.13, BC [rad/m] 0.1/0.13, static toe [rad] 0.01/0.013, static camber [rad]
# 0.01/0.013). Diagonal: one parameter alone; off-diagonal: the pair; the printed 0 of a parameter
# paired with itself means "not applicable".
THESIS_KC_STEERING_WHEEL_TORQUE_NM = (  # thesis table 4.1
    (13.2024, 0, 13.8706, 14.0716, 10.4793, 9.6130, 13.0081, 12.9509),
    (0, 17.0315, 17.7127, 17.9115, 13.7386, 12.6751, 16.8077, 16.7386),
    (13.8706, 17.7127, 0.5091, 0, -0.1045, -0.2774, 0.4805, 0.4743),
    (14.0716, 17.9115, 0, 0.7046, 0.0555, -0.1292, 0.6721, 0.6646),
    (10.4793, 13.7386, -0.1045, 0.0555, -0.6333, 0, -0.5317, -0.4988),
    (9.6130, 12.6751, -0.2774, -0.1292, 0, -0.7669, -0.6259, -0.5815),
    (13.0081, 16.8077, 0.4805, 0.6721, -0.5317, -0.6259, -0.1549, 0),
    (12.9509, 16.7386, 0.4743, 0.6646, -0.4988, -0.5815, 0, -0.1569),
)
THESIS_KC_YAW_RATE_DEG_PER_S = (  # thesis table 4.2
    (2.2839, 0, 2.3700, 2.3959, 2.0475, 1.9814, 2.2635, 2.2575),
    (0, 2.8830, 2.9678, 2.9940, 2.5899, 2.5027, 2.8593, 2.8516),
    (2.3700, 2.9678, 0.2585, 0, 0.2318, 0.2394, 0.2565, 0.2561),
    (2.3959, 2.9940, 0, 0.2851, 0.2538, 0.2593, 0.2827, 0.2822),
    (2.0475, 2.5899, 0.2318, 0.2538, 0.1592, 0, 0.1670, 0.1696),
    (1.9814, 2.5027, 0.2394, 0.2593, 0, 0.1735, 0.1839, 0.1873),
    (2.2635, 2.8593, 0.2565, 0.2827, 0.1670, 0.1839, 0.1696, 0),
    (2.2575, 2.8516, 0.2561, 0.2822, 0.1696, 0.1873, 0, 0.1697),
)

KC_STEP_NM = 2000.0
"""Roll-torque step of thesis 4.4 [N m] (applied with both signs)."""
KC_SCALE = 1.3
"""The thesis varies each parameter by 30 % (4.4)."""
SETTLE_CHECK_TIME_S = 3.0
"""Time after the step at which the K&C response is checked against its steady state [s]."""


# --- 1. poles (thesis 2.9) ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Mode:
    """One mode: a complex-conjugate pair (listed by its upper pole) or a real pole."""

    pole_real_per_s: float
    pole_imag_rad_per_s: float
    natural_frequency_hz: float
    damping_ratio: float
    motion: str
    """Dominant motion in the eigenvector (heuristic: components turned into metres at the corners)."""


@dataclass(frozen=True)
class PoleSummary:
    model: str
    num_states: int
    modes: tuple[Mode, ...]
    all_in_left_half_plane: bool
    max_real_part_per_s: float


def _motion_label(vector: np.ndarray, pole: complex, states: tuple[str, ...], params: VehicleParams) -> str:
    """The largest eigenvector component, each as a displacement at a corner [m]: heave, pitch x a/b,
    roll x w/2, wheel travel (per axle, wheels in phase or not), lateral drift v_y/|s| and yaw x L/2/|s|."""
    index = {name: i for i, name in enumerate(states)}
    mag = np.abs(vector)
    rate = max(abs(pole), 1e-9)  # |s| [1/s]: velocity amplitude -> displacement amplitude
    half_base = params.wheelbase_m / 2
    size = {"heave": mag[index["z"]], "pitch": mag[index["pitch"]] * half_base,
            "roll": mag[index["roll"]] * params.track_m / 2,
            "lateral/yaw": max(mag[index["v_y"]], mag[index["yaw_rate"]] * half_base) / rate}
    if "zu_fl" in index:
        for axle, (left, right) in (("front", ("zu_fl", "zu_fr")), ("rear", ("zu_rl", "zu_rr"))):
            v_left, v_right = vector[index[left]], vector[index[right]]
            phase = "in phase" if (v_left * np.conj(v_right)).real > 0 else "anti-phase"
            size[f"wheel hop {axle}, {phase}"] = max(abs(v_left), abs(v_right))
    return max(size, key=size.get)


def pole_summary(sys: control.StateSpace, params: VehicleParams, model: str) -> PoleSummary:
    """Poles of ``sys`` (a plant model with named states) as modes, sorted by natural frequency."""
    values, vectors = np.linalg.eig(sys.A)
    states = tuple(sys.state_labels)
    modes = []
    for k, pole in enumerate(values):
        if pole.imag < 0:
            continue  # one entry per conjugate pair
        wn = abs(pole)
        modes.append(Mode(float(pole.real), float(pole.imag), wn / (2 * math.pi),
                          float(-pole.real / wn) if wn > 0 else 1.0,
                          _motion_label(vectors[:, k], pole, states, params)))
    modes.sort(key=lambda m: m.natural_frequency_hz)
    max_real = float(values.real.max())
    return PoleSummary(model, sys.nstates, tuple(modes), bool(max_real < 0), max_real)


# --- 2. controllability (thesis 2.9) --------------------------------------------------------------------

@dataclass(frozen=True)
class Controllability:
    model: str
    input_name: str
    num_states: int
    rank: int
    """Dimension of the controllable subspace (PBH: n minus the number of uncontrollable poles)."""
    controllable: bool
    stabilisable: bool
    """Every uncontrollable pole in the open left half plane."""
    uncontrollable_poles: tuple[complex, ...]
    pbh_zero_max: float
    """Largest relative smallest singular value of [A - sI, b] counted as zero (rank-deficient) [-]."""
    pbh_nonzero_min: float
    """Smallest relative smallest singular value counted as non-zero [-]; the gap to the above shows
    how clear the rank decision is."""
    krylov_rank: int
    """Cross-check: dimension of the Krylov space span{b, Ab, A^2 b, ...} built with orthonormal steps
    (the staircase algorithm; the Kalman matrix itself is too ill-conditioned for the full model)."""


def _pbh_sigmas(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Poles of A and, per pole s, the smallest singular value of [A - sI, b] relative to the largest.
    b is scaled to the norm of A (rank does not change; the test becomes scale-free)."""
    b_scaled = b * (np.linalg.norm(A, 2) / np.linalg.norm(b))
    poles = np.linalg.eigvals(A)
    eye = np.eye(A.shape[0])
    sigmas = []
    for s in poles:
        sv = np.linalg.svd(np.hstack([A - s * eye, b_scaled]), compute_uv=False)
        sigmas.append(sv[-1] / sv[0])
    return poles, np.array(sigmas)


def krylov_rank(A: np.ndarray, b: np.ndarray, rel_tol: float = 1e-9) -> int:
    """Dimension of the controllable subspace by Arnoldi steps with re-orthogonalisation: add A q of the
    newest basis vector q while its new part exceeds rel_tol * ||A|| (Van Dooren's staircase, one input)."""
    basis = [b[:, 0] / np.linalg.norm(b)]
    scale = np.linalg.norm(A, 2)
    while len(basis) < A.shape[0]:
        Q = np.column_stack(basis)
        w = A @ basis[-1]
        for _ in range(2):  # twice is enough (Giraud et al. 2005)
            w = w - Q @ (Q.T @ w)
        if np.linalg.norm(w) <= rel_tol * scale:
            break
        basis.append(w / np.linalg.norm(w))
    return len(basis)


def controllability(sys: control.StateSpace, model: str, input_name: str = "roll_torque",
                    rel_tol: float = 1e-9) -> Controllability:
    """PBH rank test (Hautus): pole s is uncontrollable from b iff rank [A - sI, b] < n. With simple
    poles (the roll-yaw models') the controllable subspace has dimension n - #uncontrollable; with
    repeated poles the rank is taken from the Krylov cross-check instead."""
    A = sys.A
    b = sys.B[:, [list(sys.input_labels).index(input_name)]]
    poles, sigmas = _pbh_sigmas(A, b)
    lost = sigmas < rel_tol
    uncontrollable = tuple(complex(s) for s in poles[lost])
    n = A.shape[0]
    gaps = np.abs(poles[:, None] - poles[None, :])
    np.fill_diagonal(gaps, np.inf)
    simple = bool(gaps.min() > 1e-6 * max(np.abs(poles).max(), 1.0))
    rank = n - int(lost.sum()) if simple else krylov_rank(A, b, rel_tol)
    return Controllability(
        model, input_name, n, rank, rank == n, all(s.real < 0 for s in uncontrollable), uncontrollable,
        float(sigmas[lost].max()) if lost.any() else 0.0,
        float(sigmas[~lost].min()) if (~lost).any() else math.inf,
        krylov_rank(A, b, rel_tol))


# --- 3. H-infinity norms (thesis 3.2) -------------------------------------------------------------------

@dataclass(frozen=True)
class HinfNorms:
    """H-infinity norms in mixed SI units (each state's unit per input's unit): the norm of a MIMO
    block with mixed units depends on the unit choice; these are SI, as in the thesis."""

    g: float
    """||G||_inf, roll_torque [N m] -> the 8 states."""
    g_peak_frequency_hz: float
    gd_thesis_inputs: float
    """||Gd||_inf over the thesis's eq. 2.43 inputs: road heights [m] and steer angles [rad]."""
    gd_all_exogenous: float
    """||Gd||_inf over every input of the reduced model but the roll torque (road heights and rates,
    steer angles, lateral gravity, wind force and yaw moment)."""
    g_published_model: float
    """||G||_inf of the thesis's published matrices (A.1, A.2; ``plant.thesis_reference_model``)."""
    gd_published_model: float
    """||Gd||_inf of the published matrices (A.1, A.5), road heights and steer angles."""
    thesis_g: float = THESIS_G_HINF
    thesis_gd: float = THESIS_GD_HINF

    @property
    def small_gain_product(self) -> float:
        """||G|| * ||Gd|| over the eq. 2.43 inputs (thesis eq. 3.10 asks for < 1)."""
        return self.g * self.gd_thesis_inputs

    @property
    def small_gain_product_all(self) -> float:
        return self.g * self.gd_all_exogenous

    @property
    def thesis_small_gain_product(self) -> float:
        return self.thesis_g * self.thesis_gd


def _block(sys: control.StateSpace, inputs: tuple[str, ...], outputs: tuple[str, ...]) -> control.StateSpace:
    labels_in, labels_out = list(sys.input_labels), list(sys.output_labels)
    return sys[[labels_out.index(o) for o in outputs], [labels_in.index(i) for i in inputs]]


def hinf_norms(reduced: control.StateSpace) -> HinfNorms:
    """The norms of thesis 3.2 for our reduced model, and for the published matrices."""
    states = plant.REDUCED_STATES
    disturbances = plant.ROAD_INPUTS + plant.STEER_INPUTS  # eq. 2.43
    exogenous = tuple(name for name in reduced.input_labels if name != "roll_torque")
    g, g_peak_rad_per_s = control.linfnorm(_block(reduced, ("roll_torque",), states))
    published = plant.thesis_reference_model()
    return HinfNorms(
        g=float(g), g_peak_frequency_hz=float(g_peak_rad_per_s) / (2 * math.pi),
        gd_thesis_inputs=float(control.system_norm(_block(reduced, disturbances, states), p="inf")),
        gd_all_exogenous=float(control.system_norm(_block(reduced, exogenous, states), p="inf")),
        g_published_model=float(control.system_norm(_block(published, ("roll_torque",), states), p="inf")),
        gd_published_model=float(control.system_norm(_block(published, disturbances, states), p="inf")))


# --- 4. DC gains and 5. Bode plots (thesis 2.11) ------------------------------------------------------

def to_db(gain: float) -> float:
    """20 log10 |gain| [dB] (re 1 SI unit of output per SI unit of input)."""
    return 20.0 * math.log10(abs(gain))


@dataclass(frozen=True)
class DcGains:
    setup: str
    roll_rad_per_nm: float
    roll_db: float
    """dB re 1 rad/(N m)."""
    yaw_rate_rad_per_s_per_nm: float
    yaw_rate_db: float
    """dB re 1 (rad/s)/(N m)."""
    thesis_roll_db: float
    thesis_yaw_rate_db: float | None


def dc_gains(reduced: control.StateSpace, setup: str) -> DcGains:
    """Steady-state gains of the reduced model from the roll torque, steer angles at zero (thesis 2.11)."""
    roll = float(control.dcgain(_block(reduced, ("roll_torque",), ("roll",))))
    yaw = float(control.dcgain(_block(reduced, ("roll_torque",), ("yaw_rate",))))
    return DcGains(setup, roll, to_db(roll), yaw, to_db(yaw), THESIS_ROLL_DC_DB, THESIS_YAW_RATE_DC_DB.get(setup))


@dataclass(frozen=True)
class BodeCurve:
    setup: str
    output: str
    output_unit: str
    frequency_hz: np.ndarray = field(repr=False)
    magnitude_db: np.ndarray = field(repr=False)
    """dB re 1 (output SI unit)/(N m)."""
    phase_deg: np.ndarray = field(repr=False)


def bode_curve(reduced: control.StateSpace, setup: str, output: str, frequency_hz: np.ndarray) -> BodeCurve:
    """Frequency response roll_torque -> ``output`` of the reduced model; phase unwrapped, and shifted
    by whole turns so that it starts within (-180, 180] deg."""
    response = control.frequency_response(_block(reduced, ("roll_torque",), (output,)),
                                          2 * np.pi * np.asarray(frequency_hz, dtype=float))
    magnitude = np.asarray(response.magnitude).reshape(-1)
    phase = np.unwrap(np.asarray(response.phase).reshape(-1))
    phase = phase - 2 * np.pi * np.round(phase[0] / (2 * np.pi) - 1e-9)
    return BodeCurve(setup, output, plant.UNITS[output], np.asarray(frequency_hz, dtype=float),
                     20 * np.log10(magnitude), np.degrees(phase))


def default_frequencies_hz() -> np.ndarray:
    """0.01 Hz to 100 Hz, 400 points, log-spaced."""
    return np.logspace(-2, 2, 400)


def plot_bode(curves: list[BodeCurve], path: str) -> str:
    """Magnitude [dB] and phase [deg] vs frequency [Hz] of one output, every setup on the same axes
    (thesis fig. 2.14). Writes a PNG; returns its path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax_mag, ax_phase = fig.subplots(2, 1, sharex=True)
    for curve in curves:
        ax_mag.semilogx(curve.frequency_hz, curve.magnitude_db, label=curve.setup)
        ax_phase.semilogx(curve.frequency_hz, curve.phase_deg, label=curve.setup)
    output, unit = curves[0].output, curves[0].output_unit
    ax_mag.set_title(f"roll_torque -> {output}, reduced model (thesis fig. 2.14)")
    ax_mag.set_ylabel(f"magnitude [dB re 1 {unit}/(N m)]")
    ax_phase.set_ylabel("phase [deg]")
    ax_phase.set_xlabel("frequency [Hz]")
    for ax in (ax_mag, ax_phase):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.savefig(path, dpi=100)
    return path


def plot_poles(summaries: list[PoleSummary], path: str) -> str:
    """Pole map of the models (thesis fig. 2.8): real part [1/s] vs imaginary part [rad/s]."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for summary, marker in zip(summaries, ("x", "o")):
        re = [m.pole_real_per_s for m in summary.modes for _ in (0, 1)]
        im = [sign * m.pole_imag_rad_per_s for m in summary.modes for sign in (1, -1)]
        ax.scatter(re, im, marker=marker, label=summary.model, facecolors="none" if marker == "o" else None,
                   edgecolors="C1" if marker == "o" else None)
    ax.axvline(0.0, color="k", linewidth=0.8)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.set_title("poles of the roll-yaw models (thesis fig. 2.8)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=100)
    return path


# --- 6. K&C sensitivity (thesis 4.4, tables 4.1/4.2) -------------------------------------------------

THESIS_KC_BUMP_STEER_RAD_PER_M = 0.1
""""BS 0.1" of tables 4.1/4.2: the base bump-steer gradient [rad/m] (front; see ``thesis_bump_steer``)."""
THESIS_KC_STATIC_TOE_RAD = 0.01
"""Base static toe of tables 4.1/4.2 [rad] (positive: toe-in, CarMaker's +r_z on the right wheel, 4.1)."""
THESIS_KC_STATIC_CAMBER_RAD = 0.01
"""Base static camber of tables 4.1/4.2 [rad] (taken as positive camber, top outward, thesis 2.1)."""
BUMP_STEER_VARIANTS = ("preset_scaled", "uniform")
"""How "BS 0.1" is put on our car (``thesis_bump_steer``)."""


def front_load_sensitivity(params: VehicleParams, static_toe_rad: float,
                           static_camber_rad: float) -> np.ndarray:
    """dF_y,i/dF_z,i [N/N] per wheel (fl, fr, rl, rr) that static toe and camber of the front wheels add.

    The thesis's K&C study varies the front axle only (4.1, l. 1037). Tyre law of ``aarb_env.tyres``:
    F_y,i = C(F_z,i) (alpha_i + delta_s,i) + K_gamma,i (F_z,i / F_z0,i) (gamma_i + gamma_s,i), with the
    magic formula's cornering-stiffness law C(F_z) (Bakker, Pacejka and Lidner 1989) and the camber
    force proportional to the load. Static toe-in delta_s: delta_s,fl = -delta_s, delta_s,fr = +delta_s
    (the left wheel steers right); static camber gamma_s, top outward: it pushes the left tyre to +y and
    the right one to -y (gamma_s,fl = +gamma_s, gamma_s,fr = -gamma_s in our force sign). At the static
    loads the static forces cancel left to right; to first order in alpha, gamma and dF_z the law is the
    linear tyre plus g_i dF_z,i with g_i = C'(F_z0,i) delta_s,i + K_gamma,i gamma_s,i / F_z0,i (the
    products C' dF_z alpha are second order). C' is the law's derivative at the static load, by central
    differences on ``LateralTyres.cornering_stiffness`` (0.6 C_alpha / F_z0 with the default c2 = 2 F_z0)."""
    tyres = LateralTyres(params)
    load = tyres.static_load_n
    step = 1e-4 * load
    slope = (tyres.cornering_stiffness(load + step) - tyres.cornering_stiffness(load - step)) / (2.0 * step)
    toe = np.array([-static_toe_rad, static_toe_rad, 0.0, 0.0])
    camber = np.array([static_camber_rad, -static_camber_rad, 0.0, 0.0])
    return slope * toe + np.array(params.kinematics.camber_stiffness_n_per_rad()) * camber / load


def _close_tyre_loop(sys: control.StateSpace, params: VehicleParams, sensitivity: np.ndarray) -> control.StateSpace:
    """``sys`` (built with tyre-force inputs) with those inputs closed by the linear tyre law plus the
    load terms: F_y,i = C_i alpha_i + K_gamma,i gamma_i + g_i dF_z,i (eq. 2.3, 2.35; ``front_load_sensitivity``).
    The slip, camber and load outputs do not depend on the tyre forces, so the loop is algebraic-free."""
    inputs, outputs = list(sys.input_labels), list(sys.output_labels)
    tyre = [inputs.index(name) for name in plant.TYRE_FORCE_INPUTS]
    other = [i for i in range(len(inputs)) if i not in tyre]
    rows = [outputs.index(f"{prefix}_{w}") for prefix in ("slip_angle", "camber", "wheel_load_change") for w in WHEELS]
    if np.any(sys.D[np.ix_(rows, tyre)]):
        raise ValueError("the tyre law's inputs depend on the tyre forces: an algebraic loop")
    cornering = params.per_wheel("cornering_stiffness_front_n_per_rad", "cornering_stiffness_rear_n_per_rad")
    law = np.hstack([np.diag(cornering), np.diag(params.kinematics.camber_stiffness_n_per_rad()),
                     np.diag(sensitivity)])  # F = law @ [slip; camber; load change]
    force_x, force_u = law @ sys.C[rows], law @ sys.D[rows][:, other]
    B_f, D_f = sys.B[:, tyre], sys.D[:, tyre]
    return control.ss(sys.A + B_f @ force_x, sys.B[:, other] + B_f @ force_u, sys.C + D_f @ force_x,
                      sys.D[:, other] + D_f @ force_u, states=list(sys.state_labels),
                      inputs=[inputs[i] for i in other], outputs=outputs, name=sys.name)


def _toe_lift_row(sys: control.StateSpace, params: VehicleParams,
                  static_toe_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """The kingpin moment [N m] that static toe adds through the kingpin inclination, as (C row, D row):
    per wheel the lift moment is -F_z,i d sin(lambda) delta_i (Gillespie 1992, ch. 8, the lift moment of
    the kingpin inclination, as in ``steering.kingpin_moment``, summed over the wheels on one rack); with delta_fl = -delta_s, delta_fr = +delta_s the static parts cancel and
    d sin(lambda) delta_s (dF_z,fl - dF_z,fr) remains."""
    outputs = list(sys.output_labels)
    fl, fr = outputs.index("wheel_load_change_fl"), outputs.index("wheel_load_change_fr")
    kc = params.kinematics
    lever = kc.scrub_radius_m * math.sin(kc.kingpin_inclination_rad) * static_toe_rad
    return lever * (sys.C[fl] - sys.C[fr]), lever * (sys.D[fl] - sys.D[fr])


def locked_wheel_system(params: VehicleParams, speed_mps: float, full: bool = False, static_toe_rad: float = 0.0,
                        static_camber_rad: float = 0.0) -> control.StateSpace:
    """The car with its steering wheel held at 0 rad, from ``roll_torque`` [N m] to
    ``steering_wheel_torque`` (the hand torque that holds it) [N m] and ``yaw_rate`` [rad/s].

    Built from ``assembly.vehicle_system`` with a hands-off driver, whose hand torque is the prescribed
    input: holding the wheel (angle = rate = 0, so acceleration = 0) fixes that input through the column
    equation, T_hand = -(a_row x + b_row T_arb) / b_hand. Lane states do not feed back and are dropped.
    The wheel is held from rest, so the rack friction never deflects (T_f = 0).

    Static toe-in and camber of the front wheels [rad] (thesis 4.4) enter as the linear perturbation of
    the tyre law through the tyres' load sensitivity (``front_load_sensitivity``) and, for the toe, of
    the kingpin moment through the kingpin inclination (``_toe_lift_row``). Neglected: the scrub-radius
    change of static camber (R_wheel * gamma_s: the parameters have no wheel radius; about 3 mm at 0.01 rad
    for a 0.3 m wheel, of the order of 1e-2 N m at the steering wheel) and the load dependence of the
    pneumatic trail.
    """
    sys = assembly.vehicle_system(params, speed_mps, full, Driver(mode="hands_off"),
                                  roll_moment_of_lateral_force=full, linear_tyres=False)
    sys = _close_tyre_loop(sys, params, front_load_sensitivity(params, static_toe_rad, static_camber_rad))
    states = list(sys.state_labels)
    car = [states.index(s) for s in (plant.FULL_STATES if full else plant.REDUCED_STATES)]
    torque = list(sys.input_labels).index("roll_torque")
    hand = list(sys.input_labels).index("prescribed_hand_torque")
    column = states.index("steering_wheel_rate")
    yaw = list(sys.output_labels).index("yaw_rate")
    lift_x, lift_u = _toe_lift_row(sys, params, static_toe_rad)
    to_column = 1.0 / (params.steering.ratio * params.steering.inertia_kgm2)  # steering.column_acceleration
    a_row = sys.A[column, car] + to_column * lift_x[car]
    b_row = sys.B[column, torque] + to_column * lift_u[torque]
    b_hand = sys.B[column, hand]
    C = np.vstack([-a_row / b_hand, sys.C[yaw, car]])
    D = np.array([[-b_row / b_hand], [sys.D[yaw, torque]]])
    return control.ss(sys.A[np.ix_(car, car)], sys.B[car][:, [torque]], C, D,
                      states=[states[i] for i in car], inputs=["roll_torque"],
                      outputs=["steering_wheel_torque", "yaw_rate"], name="locked_steering_wheel")


def unassisted_hold_torque_nm(params: VehicleParams, hold_torque_nm: float) -> float:
    """The holding torque without the EPS assist, -M_kingpin / i_s [N m]: the wheel held at rest
    (omega = 0, T_f = 0) makes ``steering.column_acceleration`` zero, (1 + k_assist) T_hand = -M_kingpin / i_s."""
    return (1.0 + params.steering.assist_gain) * hold_torque_nm


def step_values(sys: control.StateSpace, step: float, time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Outputs of a SISO-input system after a step of size ``step`` from rest: steady state, and exactly
    at ``time_s`` (x(t) = A^-1 (e^{At} - I) B u)."""
    A, B, C, D = sys.A, sys.B[:, 0] * step, sys.C, sys.D[:, 0] * step
    x_inf = -np.linalg.solve(A, B)
    x_t = np.linalg.solve(A, (scipy.linalg.expm(A * time_s) - np.eye(A.shape[0])) @ B)
    return C @ x_inf + D, C @ x_t + D


def kc_variant(params: VehicleParams, bump_steer_scale: float, bump_camber_scale: float) -> VehicleParams:
    """The car with its bump-steer and bump-camber gradients scaled (0 switches one off)."""
    kc = params.kinematics
    kinematics = replace(kc, bump_steer_rad_per_m=tuple(bump_steer_scale * v for v in kc.bump_steer_rad_per_m),
                         bump_camber_rad_per_m=tuple(bump_camber_scale * v for v in kc.bump_camber_rad_per_m))
    return params.with_changes(kinematics=kinematics)


def thesis_bump_steer(params: VehicleParams, variant: str = "preset_scaled",
                      front_rad_per_m: float = THESIS_KC_BUMP_STEER_RAD_PER_M) -> VehicleParams:
    """The car with the thesis's "BS 0.1" [rad/m] (tables 4.1/4.2), signs as the preset's gradients.

    ``preset_scaled``: the preset's four gradients times front_rad_per_m / |front gradient| (0.071 ->
    0.1 front, 0.031 -> 0.044 rear). The tests use this one: only the lumped gradients C s + K cb are
    identifiable from the published A.1/A.5, and scaling keeps their rear/front ratio, so the car stays
    the one behind A.1 up to one factor on its roll steer. ``uniform``: all four at front_rad_per_m
    (the rear tripled), a different car; reported beside it."""
    gradients = params.kinematics.bump_steer_rad_per_m
    if variant == "preset_scaled":
        scale = front_rad_per_m / abs(gradients[0])
        new = tuple(scale * g for g in gradients)
    elif variant == "uniform":
        new = tuple(math.copysign(front_rad_per_m, g) for g in gradients)
    else:
        raise ValueError(f"unknown bump-steer variant {variant!r}; allowed: {list(BUMP_STEER_VARIANTS)}")
    return params.with_changes(kinematics=replace(params.kinematics, bump_steer_rad_per_m=new))


@dataclass(frozen=True)
class KcSetting:
    """One simulated K&C combination: bump-steer and bump-camber scales of the car's gradients [-],
    static toe-in and static camber of the front wheels [rad]."""

    bump_steer_scale: float = 0.0
    bump_camber_scale: float = 0.0
    static_toe_rad: float = 0.0
    static_camber_rad: float = 0.0


_KC_LEVEL = {"BS": ("bump_steer_scale", 1.0), "BC": ("bump_camber_scale", 1.0),
             "toe": ("static_toe_rad", THESIS_KC_STATIC_TOE_RAD),
             "camber": ("static_camber_rad", THESIS_KC_STATIC_CAMBER_RAD)}
"""Per K&C parameter: the KcSetting field and its base value (BS, BC: the car's own gradients)."""


def _axis_level(axis: str) -> tuple[str, str, float]:
    """(parameter, KcSetting field, value) of a KC_AXES entry: base or +30 %."""
    name, level = axis.split(" ")
    field_name, base = _KC_LEVEL[name]
    return name, field_name, base * (1.0 if level == "base" else KC_SCALE)


def _cell_setting(row: str, col: str) -> tuple[str, KcSetting | None]:
    """Status of a table cell and the setting to simulate. Diagonal: that parameter alone (the others
    zero); off-diagonal: the two together; a parameter paired with itself: "n/a"."""
    (p_row, f_row, v_row), (p_col, f_col, v_col) = _axis_level(row), _axis_level(col)
    if row == col:
        return "value", KcSetting(**{f_row: v_row})
    if p_row == p_col:
        return "n/a", None
    return "value", KcSetting(**{f_row: v_row, f_col: v_col})


@dataclass(frozen=True)
class KcTable:
    """Thesis tables 4.1/4.2 for our model: one roll-torque step, steering wheel held at 0 deg.

    Values are the steady state of the linear locked-wheel system (``locked_wheel_system``); "BS" and
    "BC" stand for the car's own gradients (base) and 1.3 x them, "toe" and "camber" for the thesis's
    0.01 and 0.013 rad of static toe-in and camber at the front; a parameter paired with itself is None ("n/a")."""

    setup: str
    roll_torque_nm: float
    speed_mps: float
    axes: tuple[str, ...]
    status: tuple[tuple[str, ...], ...]
    steering_wheel_torque_nm: tuple[tuple[float | None, ...], ...]
    yaw_rate_deg_per_s: tuple[tuple[float | None, ...], ...]
    baseline_steering_wheel_torque_nm: float
    """No K&C at all (the caster moment of the front load difference remains)."""
    baseline_yaw_rate_deg_per_s: float
    bump_steer_rad_per_m: tuple[float, float, float, float]
    """The base bump-steer gradients (fl, fr, rl, rr) [rad/m] that "BS base" stands for."""
    bump_camber_rad_per_m: tuple[float, float, float, float]
    """The base bump-camber gradients (fl, fr, rl, rr) [rad/m] that "BC base" stands for."""
    settle_check_time_s: float
    max_change_after_check_time: float
    """max over cells of |y(check time) - y(steady state)| / max(|y(steady state)|, 1e-9) [-]."""

    def value(self, quantity: str, row: str, col: str) -> float | None:
        """``quantity``: "steering_wheel_torque_nm" or "yaw_rate_deg_per_s"."""
        return getattr(self, quantity)[self.axes.index(row)][self.axes.index(col)]


def kc_table(params: VehicleParams, setup: str, roll_torque_nm: float = KC_STEP_NM,
             check_time_s: float = SETTLE_CHECK_TIME_S) -> KcTable:
    """The K&C sensitivity table of thesis 4.4 at the parameters' speed; "BS base" and "BC base" are
    the parameters' gradients (``thesis_bump_steer`` puts the thesis's 0.1 on them)."""
    speed = params.speed_mps
    cache: dict[KcSetting, tuple[float, float]] = {}
    worst = 0.0

    def measure(setting: KcSetting) -> tuple[float, float]:
        nonlocal worst
        if setting not in cache:
            car = kc_variant(params, setting.bump_steer_scale, setting.bump_camber_scale)
            sys = locked_wheel_system(car, speed, static_toe_rad=setting.static_toe_rad,
                                      static_camber_rad=setting.static_camber_rad)
            y_inf, y_t = step_values(sys, roll_torque_nm, check_time_s)
            worst = max(worst, float(np.max(np.abs(y_t - y_inf) / np.maximum(np.abs(y_inf), 1e-9))))
            cache[setting] = (float(y_inf[0]), math.degrees(float(y_inf[1])))
        return cache[setting]

    status, torque, yaw = [], [], []
    for row in KC_AXES:
        s_row, t_row, y_row = [], [], []
        for col in KC_AXES:
            kind, setting = _cell_setting(row, col)
            s_row.append(kind)
            t, y = measure(setting) if setting is not None else (None, None)
            t_row.append(t)
            y_row.append(y)
        status.append(tuple(s_row))
        torque.append(tuple(t_row))
        yaw.append(tuple(y_row))
    base_torque, base_yaw = measure(KcSetting())
    return KcTable(setup, float(roll_torque_nm), speed, KC_AXES, tuple(status), tuple(torque), tuple(yaw),
                   base_torque, base_yaw, params.kinematics.bump_steer_rad_per_m,
                   params.kinematics.bump_camber_rad_per_m, check_time_s, worst)

@dataclass(frozen=True)
class KcComparison:
    """Bump steer against bump camber, ours (one table) against thesis tables 4.1/4.2 (thesis 4.4)."""

    bs_to_bc_torque_ours: float
    """|BS base| / |BC base| (diagonal entries: each alone) for the steering-wheel torque [-]."""
    bs_to_bc_torque_thesis: float
    bs_to_bc_yaw_rate_ours: float
    bs_to_bc_yaw_rate_thesis: float
    bs_increase_torque_pct_ours: float
    """Change of the BS-alone entry when BS is raised 30 % [%] (thesis: 13.2024 -> 17.0315)."""
    bs_increase_torque_pct_thesis: float
    bs_increase_yaw_rate_pct_ours: float
    bs_increase_yaw_rate_pct_thesis: float
    bc_increase_torque_pct_ours: float
    bc_increase_torque_pct_thesis: float
    bc_increase_yaw_rate_pct_ours: float
    bc_increase_yaw_rate_pct_thesis: float
    bump_steer_dominates_ours: bool
    """BS's effect and its growth on +30 % exceed BC's, on both quantities (absolute values)."""
    bump_steer_dominates_thesis: bool

    @property
    def agrees(self) -> bool:
        return self.bump_steer_dominates_ours == self.bump_steer_dominates_thesis

    def sentence(self) -> str:
        verdict = "agrees with" if self.agrees else "disagrees with"
        ours = "dominates" if self.bump_steer_dominates_ours else "does not dominate"
        return (f"Our model {verdict} the thesis: bump steer {ours}, its effect being "
                f"{self.bs_to_bc_yaw_rate_ours:.1f}x bump camber's on yaw rate (thesis "
                f"{self.bs_to_bc_yaw_rate_thesis:.1f}x) and {self.bs_to_bc_torque_ours:.1f}x on steering-wheel "
                f"torque (thesis {self.bs_to_bc_torque_thesis:.1f}x).")


def _pct(new: float, old: float) -> float:
    return 100.0 * (abs(new) / abs(old) - 1.0)


def _dominance(table, index) -> tuple[float, float, float, float]:
    """(|BS|/|BC|, BS +30 % change [%], BC +30 % change [%], BS growth / BC growth) of one quantity."""
    bs, bs13, bc, bc13 = (table[index(a)][index(a)] for a in ("BS base", "BS +30%", "BC base", "BC +30%"))
    growth = abs(abs(bs13) - abs(bs)) / max(abs(abs(bc13) - abs(bc)), 1e-12)
    return abs(bs) / abs(bc), _pct(bs13, bs), _pct(bc13, bc), growth


def compare_kc(table: KcTable) -> KcComparison:
    """Ratios of bump steer's to bump camber's effect, ours against the thesis's."""
    index = KC_AXES.index
    ours_t, ours_y = _dominance(table.steering_wheel_torque_nm, index), _dominance(table.yaw_rate_deg_per_s, index)
    th_t = _dominance(THESIS_KC_STEERING_WHEEL_TORQUE_NM, index)
    th_y = _dominance(THESIS_KC_YAW_RATE_DEG_PER_S, index)
    dominates = lambda t, y: t[0] > 1 and y[0] > 1 and t[3] > 1 and y[3] > 1  # noqa: E731
    return KcComparison(ours_t[0], th_t[0], ours_y[0], th_y[0], ours_t[1], th_t[1], ours_y[1], th_y[1],
                        ours_t[2], th_t[2], ours_y[2], th_y[2], dominates(ours_t, ours_y), dominates(th_t, th_y))


# --- the thesis's K&C numbers, one by one (thesis 4.4) --------------------------------------------------

def _diagonal(table, axis: str):
    return table[KC_AXES.index(axis)][KC_AXES.index(axis)]


def thesis_kc_baseline() -> tuple[float, float]:
    """(steering-wheel torque [N m], yaw rate [deg/s]) of the thesis's car with no front K&C, estimated
    from tables 4.1/4.2: the static-camber cells (0.01, 0.013 rad) extrapolated linearly to 0 rad. The
    thesis prints no such cell; camber barely acts there (0.1696 -> 0.1697 deg/s), so the estimate is
    close to the camber cells themselves."""
    def extrapolate(table):
        base, plus = _diagonal(table, "camber base"), _diagonal(table, "camber +30%")
        return base - (plus - base) / (KC_SCALE - 1.0)
    return extrapolate(THESIS_KC_STEERING_WHEEL_TORQUE_NM), extrapolate(THESIS_KC_YAW_RATE_DEG_PER_S)


def _same_sign(a: float, b: float) -> bool:
    return math.copysign(1.0, a) == math.copysign(1.0, b)


@dataclass(frozen=True)
class KcSign:
    """One K&C parameter alone at its base value (a diagonal cell of tables 4.1/4.2), ours against the
    thesis's: the cell itself and its change from the car with no K&C (``thesis_kc_baseline``)."""

    parameter: str
    torque_nm: float
    yaw_rate_deg_per_s: float
    thesis_torque_nm: float
    thesis_yaw_rate_deg_per_s: float
    torque_change_nm: float
    yaw_rate_change_deg_per_s: float
    thesis_torque_change_nm: float
    thesis_yaw_rate_change_deg_per_s: float

    @property
    def signs_agree(self) -> bool:
        """The cells' signs agree in both tables (the pattern the thesis prints)."""
        return (_same_sign(self.torque_nm, self.thesis_torque_nm)
                and _same_sign(self.yaw_rate_deg_per_s, self.thesis_yaw_rate_deg_per_s))

    @property
    def change_signs_agree(self) -> bool:
        """The changes from no K&C have the thesis's signs in both tables."""
        return (_same_sign(self.torque_change_nm, self.thesis_torque_change_nm)
                and _same_sign(self.yaw_rate_change_deg_per_s, self.thesis_yaw_rate_change_deg_per_s))


@dataclass(frozen=True)
class KcReproduction:
    """The thesis's K&C figures (4.4, tables 4.1/4.2, +2000 N m at 100 km/h, wheel held) for one way of
    putting "BS 0.1" on our car (``thesis_bump_steer``)."""

    setup: str
    variant: str
    bump_steer_rad_per_m: tuple[float, float, float, float]
    yaw_rate_deg_per_s: float
    """BS 0.1 alone [deg/s] (thesis 2.2839)."""
    yaw_rate_ratio: float
    """BS 0.13 / BS 0.1, yaw rate [-] (thesis 2.8830 / 2.2839 = 1.262)."""
    torque_ratio: float
    """BS 0.13 / BS 0.1, steering-wheel torque [-] (thesis 17.0315 / 13.2024 = 1.290)."""
    hold_torque_nm: float
    """BS 0.1 alone: the hand torque that holds the wheel, with the EPS assist [N m]."""
    unassisted_hold_torque_nm: float
    """The same without the assist, -M_kingpin / i_s [N m]: the quantity comparable to the thesis's 13.2024."""
    signs: tuple[KcSign, ...]
    """Bump camber, static toe, static camber alone."""
    table: KcTable = field(repr=False)

    thesis_yaw_rate_deg_per_s: float = THESIS_KC_YAW_RATE_DEG_PER_S[0][0]
    thesis_yaw_rate_ratio: float = THESIS_KC_YAW_RATE_DEG_PER_S[1][1] / THESIS_KC_YAW_RATE_DEG_PER_S[0][0]
    thesis_torque_ratio: float = THESIS_KC_STEERING_WHEEL_TORQUE_NM[1][1] / THESIS_KC_STEERING_WHEEL_TORQUE_NM[0][0]
    thesis_torque_nm: float = THESIS_KC_STEERING_WHEEL_TORQUE_NM[0][0]

    @property
    def remaining_torque_factor(self) -> float:
        """Thesis's 13.2024 N m / our unassisted holding torque [-]."""
        return self.thesis_torque_nm / self.unassisted_hold_torque_nm

    def sign(self, parameter: str) -> KcSign:
        return next(s for s in self.signs if s.parameter == parameter)


def kc_reproduction(params: VehicleParams, setup: str, variant: str = "preset_scaled") -> KcReproduction:
    """Tables 4.1/4.2 at +2000 N m for ``params`` with "BS 0.1" put on as ``variant``, and the numbers
    the thesis quotes from them."""
    table = kc_table(thesis_bump_steer(params, variant), setup, KC_STEP_NM)
    torque, yaw = table.steering_wheel_torque_nm, table.yaw_rate_deg_per_s
    thesis_torque0, thesis_yaw0 = thesis_kc_baseline()
    signs = []
    for name in ("BC", "toe", "camber"):
        axis = f"{name} base"
        ours_t, ours_y = _diagonal(torque, axis), _diagonal(yaw, axis)
        th_t, th_y = _diagonal(THESIS_KC_STEERING_WHEEL_TORQUE_NM, axis), _diagonal(THESIS_KC_YAW_RATE_DEG_PER_S, axis)
        signs.append(KcSign(name, ours_t, ours_y, th_t, th_y, ours_t - table.baseline_steering_wheel_torque_nm,
                            ours_y - table.baseline_yaw_rate_deg_per_s, th_t - thesis_torque0, th_y - thesis_yaw0))
    hold = _diagonal(torque, "BS base")
    return KcReproduction(
        setup, variant, table.bump_steer_rad_per_m, _diagonal(yaw, "BS base"),
        _diagonal(yaw, "BS +30%") / _diagonal(yaw, "BS base"), _diagonal(torque, "BS +30%") / hold,
        hold, unassisted_hold_torque_nm(params, hold), tuple(signs), table)


# --- the whole report --------------------------------------------------------------------------------

@dataclass(frozen=True)
class AnalysisReport:
    vehicle: str
    setup: str
    speed_kmh: float
    poles: tuple[PoleSummary, ...]
    """Reduced model, full model."""
    controllability: tuple[Controllability, ...]
    """Reduced model, full model."""
    norms: HinfNorms
    dc_gains: tuple[DcGains, ...]
    """One per kinematic setup, the chosen one first."""
    bode: tuple[BodeCurve, ...]
    kc_tables: tuple[KcTable, ...]
    """+2000 N m and -2000 N m steps."""
    kc_comparison: KcComparison
    """For the +2000 N m table."""
    kc_reproduction: tuple[KcReproduction, ...]
    """The thesis's K&C figures with "BS 0.1" (one per ``BUMP_STEER_VARIANTS``), +2000 N m."""
    figures: dict[str, str] = field(default_factory=dict)
    """PNG paths by name (empty without ``out_dir``)."""


def analyze(vehicle: str = "sedan", setup: str = "setup1", speed_kmh: float = 100.0,
            out_dir: str | None = None) -> AnalysisReport:
    """Run every check for the preset at ``speed_kmh``; with ``out_dir``, write the PNGs there."""
    params = preset(vehicle, setup).with_changes(speed_mps=float(speed_kmh) * KMH)
    speed = params.speed_mps
    reduced, full = plant.reduced_model(params, speed), plant.full_model(params, speed)
    setups = (setup,) + tuple(s for s in KINEMATIC_SETUPS if s != setup)
    reduced_by_setup = {s: plant.reduced_model(preset(vehicle, s), speed) for s in setups}
    frequencies = default_frequencies_hz()
    bode = tuple(bode_curve(reduced_by_setup[s], s, output, frequencies)
                 for output in ("roll", "yaw_rate") for s in sorted(setups))
    poles = (pole_summary(reduced, params, "reduced (eq. 2.44)"), pole_summary(full, params, "full (eq. 2.41)"))
    tables = tuple(kc_table(params, setup, sign * KC_STEP_NM) for sign in (1.0, -1.0))
    figures: dict[str, str] = {}
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
        for output in ("roll", "yaw_rate"):
            figures[f"bode_{output}"] = plot_bode([c for c in bode if c.output == output],
                                                  os.path.join(out_dir, f"bode_{output}.png"))
        figures["poles"] = plot_poles(list(poles), os.path.join(out_dir, "poles.png"))
    return AnalysisReport(
        vehicle, setup, float(speed_kmh), poles,
        (controllability(reduced, "reduced (eq. 2.44)"), controllability(full, "full (eq. 2.41)")),
        hinf_norms(reduced), tuple(dc_gains(reduced_by_setup[s], s) for s in setups), bode, tables,
        compare_kc(tables[0]), tuple(kc_reproduction(params, setup, v) for v in BUMP_STEER_VARIANTS), figures)


# --- plain-text report ----------------------------------------------------------------------------------

def _fmt(value: float | None, width: int = 9, digits: int = 4) -> str:
    return f"{'-':>{width}}" if value is None else f"{value:>{width}.{digits}f}"


def _format_poles(summary: PoleSummary) -> list[str]:
    lines = [f"  {summary.model}: {summary.num_states} states, all poles in the left half plane: "
             f"{'yes' if summary.all_in_left_half_plane else 'NO'} (max real part "
             f"{summary.max_real_part_per_s:.4f} 1/s)",
             f"    {'pole [1/s, rad/s]':>24} {'f_n [Hz]':>9} {'zeta [-]':>9}  motion"]
    for m in summary.modes:
        pole = f"{m.pole_real_per_s:.3f} +/- {m.pole_imag_rad_per_s:.3f}j"
        lines.append(f"    {pole:>24} {m.natural_frequency_hz:9.3f} {m.damping_ratio:9.3f}  {m.motion}")
    return lines


def _format_controllability(c: Controllability) -> list[str]:
    verdict = ("controllable" if c.controllable else
               "stabilisable, not controllable" if c.stabilisable else "NOT stabilisable")
    poles = ", ".join(f"{p.real:.2f}{p.imag:+.2f}j" for p in c.uncontrollable_poles) or "none"
    return [f"  {c.model}: rank {c.rank} of {c.num_states} from {c.input_name} (PBH; Krylov cross-check: "
            f"{c.krylov_rank}) -> {verdict}",
            f"    uncontrollable poles [1/s]: {poles}",
            f"    PBH relative singular values: zero <= {c.pbh_zero_max:.1e}, non-zero >= {c.pbh_nonzero_min:.1e}"]


def _format_norms(n: HinfNorms) -> list[str]:
    lines = [
        "  (mixed SI units: state units per input unit)      ours      published A/B/E   thesis",
        f"  ||G||_inf  roll_torque -> 8 states           {n.g:11.4e}  {n.g_published_model:11.4e}  "
        f"{n.thesis_g:11.4e}   (ours peaks at {n.g_peak_frequency_hz:.2f} Hz)",
        f"  ||Gd||_inf road heights + steer angles      {n.gd_thesis_inputs:11.4f}  {n.gd_published_model:11.4f}  "
        f"{n.thesis_gd:11.4f}",
        f"  ||Gd||_inf all exogenous inputs             {n.gd_all_exogenous:11.4f}",
        f"  small gain ||G||*||Gd|| (eq. 3.10, < 1)     {n.small_gain_product:11.4e}  "
        f"{n.g_published_model * n.gd_published_model:11.4e}  {n.thesis_small_gain_product:11.4e}"
        f"   (all exogenous: {n.small_gain_product_all:.4e}) -> "
        f"{'satisfied' if n.small_gain_product < 1 and n.small_gain_product_all < 1 else 'VIOLATED'}",
    ]
    if abs(n.gd_published_model / n.thesis_gd - 1) > 0.05:
        lines.append(f"  note: the thesis's own published matrices give ||Gd|| = {n.gd_published_model:.4f}, not "
                     f"{n.thesis_gd}; its figure is not reproducible from appendix A.")
    return lines


def _format_dc(gains: tuple[DcGains, ...]) -> list[str]:
    lines = [f"  {'setup':8} {'roll [rad/(N m)]':>17} {'roll [dB]':>10} {'thesis [dB]':>12} "
             f"{'yaw rate [(rad/s)/(N m)]':>25} {'yaw rate [dB]':>14} {'thesis [dB]':>12}"]
    for g in gains:
        thesis_yaw = "-" if g.thesis_yaw_rate_db is None else f"{g.thesis_yaw_rate_db:.0f}"
        lines.append(f"  {g.setup:8} {g.roll_rad_per_nm:17.4e} {g.roll_db:10.2f} {g.thesis_roll_db:12.0f} "
                     f"{g.yaw_rate_rad_per_s_per_nm:25.4e} {g.yaw_rate_db:14.2f} {thesis_yaw:>12}")
    return lines


def _format_bode(report: AnalysisReport) -> list[str]:
    lines = []
    for curve in report.bode:
        k = int(np.argmax(curve.magnitude_db))
        lines.append(f"  roll_torque -> {curve.output:8} {curve.setup}: peak {curve.magnitude_db[k]:.2f} dB at "
                     f"{curve.frequency_hz[k]:.3f} Hz, {curve.magnitude_db[0]:.2f} dB and "
                     f"{curve.phase_deg[0] + 0.0:.1f} deg at {curve.frequency_hz[0]:.2f} Hz")
    if report.figures:
        lines += [f"  figure {name}: {path}" for name, path in report.figures.items()]
    else:
        lines.append("  (no figures written: pass out_dir)")
    return lines


def _format_kc_matrix(title: str, ours, thesis) -> list[str]:
    """Ours above the thesis's, all eight rows and columns."""
    head = "".join(f"{a.replace(' base', '').replace(' +30%', '+'):>9}" for a in KC_AXES)
    lines = [f"  {title}  (columns: {', '.join(KC_AXES)}; '+' = +30 %)"]
    for label, table in (("ours", ours), ("thesis", thesis)):
        lines.append(f"    {label:12}{head}")
        for i, row in enumerate(KC_AXES):
            cells = "".join(_fmt(None if (i != j and row.split()[0] == col.split()[0]) else table[i][j], 9)
                            for j, col in enumerate(KC_AXES))
            lines.append(f"    {row:12}{cells}")
    return lines


def _gradients(values) -> str:
    return "(" + ", ".join(f"{v:+.4f}" for v in values) + ")"


def _format_kc_reproduction(items: tuple[KcReproduction, ...]) -> list[str]:
    lines = [f"  +2000 N m, {items[0].setup}, \"BS 0.1\" put on our car as (thesis_bump_steer):"]
    for r in items:
        lines += [
            f"    {r.variant}: BS {_gradients(r.bump_steer_rad_per_m)} rad/m",
            f"      yaw rate BS 0.1 alone {r.yaw_rate_deg_per_s:.4f} deg/s (thesis {r.thesis_yaw_rate_deg_per_s:.4f}, "
            f"{100 * (r.yaw_rate_deg_per_s / r.thesis_yaw_rate_deg_per_s - 1):+.1f} %)",
            f"      BS 0.13 / BS 0.1: yaw rate {r.yaw_rate_ratio:.3f} (thesis {r.thesis_yaw_rate_ratio:.3f}), "
            f"torque {r.torque_ratio:.3f} (thesis {r.thesis_torque_ratio:.3f})",
            f"      holding torque {r.hold_torque_nm:.4f} N m with the assist, {r.unassisted_hold_torque_nm:.4f} N m "
            f"without (-M_kingpin / i_s); thesis {r.thesis_torque_nm:.4f} N m: a factor "
            f"{r.remaining_torque_factor:.2f} remains"]
    lines.append("    alone at base value: cell (change from no K&C)   ours torque [N m] yaw [deg/s] | thesis")
    for s in items[0].signs:
        verdict = lambda ok: "agree" if ok else "DIFFER"  # noqa: E731
        lines.append(f"      {s.parameter:7} {s.torque_nm:+8.4f} ({s.torque_change_nm:+.4f}) "
                     f"{s.yaw_rate_deg_per_s:+8.4f} ({s.yaw_rate_change_deg_per_s:+.4f}) | "
                     f"{s.thesis_torque_nm:+8.4f} ({s.thesis_torque_change_nm:+.4f}) "
                     f"{s.thesis_yaw_rate_deg_per_s:+8.4f} ({s.thesis_yaw_rate_change_deg_per_s:+.4f})  cell signs "
                     f"{verdict(s.signs_agree)}, change signs {verdict(s.change_signs_agree)}")
    lines.append("    (the thesis's no-K&C car estimated from its camber cells: thesis_kc_baseline)")
    return lines


def _format_kc(report: AnalysisReport) -> list[str]:
    lines = []
    for table in report.kc_tables:
        lines.append(f"  step {table.roll_torque_nm:+.0f} N m at {table.speed_mps / KMH:.0f} km/h, {table.setup}, "
                     f"steering wheel held at 0 deg; steady state (changes <= {table.max_change_after_check_time:.1e} "
                     f"relative after {table.settle_check_time_s:.0f} s)")
        lines += _format_kc_matrix("steering-wheel torque [N m] (thesis table 4.1)",
                                   table.steering_wheel_torque_nm, THESIS_KC_STEERING_WHEEL_TORQUE_NM)
        lines += _format_kc_matrix("yaw rate [deg/s] (thesis table 4.2)",
                                   table.yaw_rate_deg_per_s, THESIS_KC_YAW_RATE_DEG_PER_S)
        lines.append(f"    no K&C: {table.baseline_steering_wheel_torque_nm:.4f} N m, "
                     f"{table.baseline_yaw_rate_deg_per_s:.4f} deg/s")
    lines += ["  Static toe-in and camber (front, 0.01 and 0.013 rad) act through the tyres' load sensitivity",
              "  (a linear perturbation, front_load_sensitivity). '-': a parameter paired with itself (n/a).",
              "  Diagonal: that parameter alone (the others zero); off-diagonal: both. Base gradients",
              f"  (fl, fr, rl, rr) [rad/m]: ours BS {_gradients(table.bump_steer_rad_per_m)}, BC "
              f"{_gradients(table.bump_camber_rad_per_m)}; the thesis's 0.1."]
    c = report.kc_comparison
    lines += [
        f"  {'+2000 N m':24}{'ours':>10}{'thesis':>10}",
        f"  {'BS/BC, torque [-]':24}{c.bs_to_bc_torque_ours:10.2f}{c.bs_to_bc_torque_thesis:10.2f}",
        f"  {'BS/BC, yaw rate [-]':24}{c.bs_to_bc_yaw_rate_ours:10.2f}{c.bs_to_bc_yaw_rate_thesis:10.2f}",
        f"  {'BS +30%, torque [%]':24}{c.bs_increase_torque_pct_ours:10.1f}{c.bs_increase_torque_pct_thesis:10.1f}",
        f"  {'BS +30%, yaw rate [%]':24}{c.bs_increase_yaw_rate_pct_ours:10.1f}"
        f"{c.bs_increase_yaw_rate_pct_thesis:10.1f}",
        f"  {'BC +30%, torque [%]':24}{c.bc_increase_torque_pct_ours:10.1f}{c.bc_increase_torque_pct_thesis:10.1f}",
        f"  {'BC +30%, yaw rate [%]':24}{c.bc_increase_yaw_rate_pct_ours:10.1f}"
        f"{c.bc_increase_yaw_rate_pct_thesis:10.1f}",
        f"  {c.sentence()}",
    ]
    return lines + _format_kc_reproduction(report.kc_reproduction)


def format_report(report: AnalysisReport) -> str:
    """The report as plain-text tables, one section per check, thesis values alongside."""
    lines = [f"Plant analysis: {report.vehicle}, {report.setup}, {report.speed_kmh:.1f} km/h", "",
             "1. Poles (thesis 2.9, fig. 2.8)"]
    for summary in report.poles:
        lines += _format_poles(summary)
    lines += ["", "2. Controllability from roll_torque (thesis 2.9: 'not controllable but stabilizable')"]
    for c in report.controllability:
        lines += _format_controllability(c)
    lines += ["", "3. H-infinity norms (thesis 3.2, eq. 3.10)"] + _format_norms(report.norms)
    lines += ["", "4. DC gains from roll_torque, reduced model (thesis 2.11)"] + _format_dc(report.dc_gains)
    lines += ["", "5. Bode plots roll_torque -> roll, yaw_rate (thesis fig. 2.14)"] + _format_bode(report)
    lines += ["", "6. K&C sensitivity (thesis 4.4, tables 4.1/4.2)"] + _format_kc(report)
    return "\n".join(lines) + "\n"
