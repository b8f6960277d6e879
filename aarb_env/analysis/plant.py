"""The plant as a vehicle engineer checks it first, for one preset, kinematic setup and speed (thesis 2.9,
2.11, 3.2).

Pure functions return data (frozen dataclasses); the ``plot_*`` functions write PNGs through
``aarb_env.plotting`` (matplotlib's object API, no pyplot state).

1. Poles of the reduced (8 states, eq. 2.44) and full (16 states, eq. 2.41) models: natural frequency
   [Hz] and damping ratio per mode, left half plane or not (thesis 2.9, fig. 2.8).
2. Controllability from ``roll_torque`` by the PBH rank test, and stabilisability (thesis 2.9).
3. H-infinity norms of G (roll torque -> states) and Gd (disturbances -> states), the small-gain
   product (thesis 3.2, eq. 3.10).
4. DC gains roll torque -> roll and -> yaw rate [dB] (thesis 2.11).
5. Bode plots of both, setup 1 and setup 2 overlaid (thesis fig. 2.14).

SI units inside; dB and degrees only in the outputs, named so (``*_db``, ``*_deg``, ``*_deg_per_s``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np

from aarb_env.physics import plant
from aarb_env.physics.vehicle import VehicleParams
from aarb_env.plotting import new_figure, save_png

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
    fig = new_figure(7.0, 6.0, layout="constrained")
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
    save_png(fig, path, dpi=100)
    return path


def plot_poles(summaries: list[PoleSummary], path: str) -> str:
    """Pole map of the models (thesis fig. 2.8): real part [1/s] vs imaginary part [rad/s]."""
    fig = new_figure(7.0, 5.0, layout="constrained")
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
    save_png(fig, path, dpi=100)
    return path
