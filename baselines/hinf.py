"""Robust H-infinity control (thesis 3.2, fig. 3.1, eqs. 3.10-3.14): a dynamic output-feedback controller
K from ``hinfsyn`` on the generalised plant P built around the design model, stepped in discrete time.

draft
"""

from __future__ import annotations

import control
import numpy as np
import slycot

from aarb_env import plant as plant_models
from aarb_env.config import OBSERVATION_SCALES
from aarb_env.plant import REDUCED_STATES
from baselines.base import Policy

THESIS_WP = {
    ("in_loop", "setup1", "roll"): ("roll", 1e6, 0.01),
    ("in_loop", "setup1", "yaw_rate"): ("yaw_rate", 1e5, 0.01),
    ("in_loop", "setup2", "roll"): ("roll", 1e5, 0.01),
    ("in_loop", "setup2", "yaw_rate"): ("yaw_rate", 1e5, 0.01),
    ("hands_off", "setup1", "yaw_rate"): ("yaw_rate", 1e5, 0.001),
    ("hands_off", "setup2", "yaw_rate"): ("yaw_rate", 1e4, 0.1),
}
TUNINGS, WEIGHTINGS = ("thesis",), ("roll", "yaw_rate")

# design knobs (to be fixed)
KNOBS = dict(
    wp_scale=1e-5,
    wu_dc=0.1, wu_hf=None,
    road_m=0.05, road_hz=2.0,
    steer_rad=np.deg2rad(0.3), steer_hz=1.0,
    ref_radps=np.deg2rad(1.0), ref_hz=0.5,
    noise=0.01, w_im=0.3,
    method="tustin", cutoff=None,
)


def makeweight(dc: float, crossover_rad_s: float, hf: float) -> control.TransferFunction:
    """First-order weight with |W(0)| = dc, |W(j crossover)| = 1, |W(inf)| = hf (MATLAB's makeweight)."""
    if not (dc < 1.0 < hf or hf < 1.0 < dc):
        raise ValueError(f"makeweight needs dc < 1 < hf or hf < 1 < dc, got dc={dc}, hf={hf}")
    pole = crossover_rad_s * np.sqrt((hf**2 - 1.0) / (1.0 - dc**2))
    return control.tf([hf, pole * dc], [1.0, pole])


def _ss(tf, inp, out, name):
    return control.ss(tf, inputs=[inp], outputs=[out], name=name)


def generalised_plant(params, max_torque, weighted_state, k, a, knobs):
    """P with inputs [u_delta, r, d_road(4), d_steer, n(8), u], outputs [y_delta, z_u, z_p(8), y(8)]."""
    model = plant_models.reduced_model(params, params.speed_mps)
    labels = list(model.input_labels)
    col = lambda names: model.B[:, [labels.index(n) for n in names]]  # noqa: E731
    sx = np.array([OBSERVATION_SCALES[n] for n in REDUCED_STATES])
    to_n = np.diag(1.0 / sx)
    lat = -plant_models.GRAVITY_MPS2 / (2.0 * params.track_m) * np.array([[1.0, -1.0, 1.0, -1.0]])
    B = np.hstack([
        col(["roll_torque"]) * max_torque,
        col(["steer_fl", "steer_fr"]).sum(axis=1, keepdims=True),
        col(plant_models.ROAD_INPUTS) + col(["lateral_gravity"]) @ lat,
        col(plant_models.ROAD_RATE_INPUTS),
    ])
    G = control.ss(to_n @ model.A @ np.diag(sx), to_n @ B, np.eye(8), 0,
                   inputs=["u_p", "steer"] + [f"h{i}" for i in range(4)] + [f"hr{i}" for i in range(4)],
                   outputs=[f"x{i}" for i in range(8)], name="G")
    c = knobs["wp_scale"]
    j = REDUCED_STATES.index(weighted_state)
    blocks = []
    for i in range(8):
        w = control.tf([c * k * sx[i]], [1.0, a]) if i == j else control.tf([c * sx[i]], [1.0])
        blocks.append(_ss(w, f"e{i}", f"zp{i}", f"Wp{i}"))
    rate = params.actuator.max_roll_torque_rate_nm_per_s / max_torque
    bw = 2 * np.pi * params.actuator.bandwidth_hz
    hf = knobs["wu_hf"] if knobs["wu_hf"] is not None else bw / rate
    blocks.append(_ss(makeweight(knobs["wu_dc"], knobs.get("wu_wc") or rate, hf), "u_p" if knobs.get("wu_on", "perturbed") == "perturbed" else "u", "z_u", "Wu"))
    wd = 2 * np.pi * knobs["road_hz"]
    for i in range(4):
        blocks.append(_ss(control.tf([knobs["road_m"]], [1 / wd, 1]), f"d{i}", f"h{i}", f"Wd{i}"))
        blocks.append(_ss(control.tf([knobs["road_m"], 0], [1 / wd, 1]), f"d{i}", f"hr{i}", f"Wdr{i}"))
    ws = 2 * np.pi * knobs["steer_hz"]
    blocks.append(_ss(control.tf([knobs["steer_rad"]], [1 / ws, 1]), "ds", "steer", "Ws"))
    wr = 2 * np.pi * knobs["ref_hz"]
    blocks.append(_ss(control.tf([knobs["ref_radps"] / sx[-1]], [1 / wr, 1]), "r_in", "r", "Wr"))
    blocks.append(control.summing_junction(["u", "u_dw"], "u_p", name="sum_u"))
    blocks.append(control.ss([], [], [], [[knobs["w_im"]]], inputs=["u_delta"], outputs=["u_dw"], name="Wim"))
    blocks.append(control.ss([], [], [], [[1.0]], inputs=["u"], outputs=["y_delta"], name="y_delta"))
    for i in range(8):
        blocks.append(control.summing_junction([f"x{i}"] + (["-r"] if i == 7 else []), f"e{i}", name=f"se{i}"))
        blocks.append(control.summing_junction([f"e{i}", f"nw{i}"], f"y{i}", name=f"sy{i}"))
    blocks.append(control.ss([], [], [], np.eye(8) * knobs["noise"], inputs=[f"n{i}" for i in range(8)],
                             outputs=[f"nw{i}" for i in range(8)], name="Wn"))
    inplist = ["u_delta", "r_in"] + [f"d{i}" for i in range(4)] + ["ds"] + [f"n{i}" for i in range(8)] + ["u"]
    outlist = ["y_delta", "z_u"] + [f"zp{i}" for i in range(8)] + [f"y{i}" for i in range(8)]
    P = control.interconnect([G, *blocks], inplist=inplist, outlist=outlist, name="P")
    return P, sx


def suboptimal(P, gamma, nmeas, ncon):
    out = slycot.sb10ad(P.nstates, P.ninputs, P.noutputs, ncon, nmeas, gamma, P.A, P.B, P.C, P.D, job=4)
    return control.ss(*out[1:5]), control.ss(*out[5:9]), out[9]


def bisect(P, nmeas, ncon, rtol=1e-3):
    lo, hi = 0.0, 1.0
    while True:
        try:
            best = suboptimal(P, hi, nmeas, ncon)
            break
        except Exception:
            lo, hi = hi, hi * 10
            if hi > 1e12:
                raise
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        try:
            best = suboptimal(P, mid, nmeas, ncon)
            hi = mid
        except Exception:
            lo = mid
    return hi, best


def residualise_fast(K, cutoff):
    """Singular perturbation of the modes of K faster than ``cutoff`` [rad/s] (DC gain kept)."""
    import scipy.linalg
    T, Z, sdim = scipy.linalg.schur(K.A, output="real", sort=lambda re, im: abs(complex(re, im)) <= cutoff)
    if sdim == K.nstates:
        return K
    B, C = Z.T @ K.B, K.C @ Z
    A11, A12, A22 = T[:sdim, :sdim], T[:sdim, sdim:], T[sdim:, sdim:]
    X = np.linalg.solve(A22, B[sdim:])
    return control.ss(A11, B[:sdim] - A12 @ X, C[:, :sdim], K.D - C[:, sdim:] @ X)


class HInf(Policy):
    name = "hinf"

    def __init__(self, env, tuning: str = "thesis", weighting: str = "yaw_rate", knobs=None, margin=1.05):
        super().__init__(env)
        if tuning not in TUNINGS:
            raise ValueError(f"tuning={tuning!r}; allowed: {list(TUNINGS)}")
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting={weighting!r}; allowed: {list(WEIGHTINGS)}")
        self.knobs = dict(KNOBS, **(knobs or {}))
        driver, setup = self.config.driver, self.config.setup
        key = (driver, setup, "yaw_rate" if driver == "hands_off" else weighting)
        state, k, a = THESIS_WP[key]
        self.P, self.sx = generalised_plant(self.params, self.max_torque_nm, state, k, a, self.knobs)
        g_opt, _ = bisect(self.P, 8, 1)
        self.gamma_opt = g_opt
        self.K, self.N, self.rcond = suboptimal(self.P, g_opt * margin, 8, 1)
        self.gamma = control.system_norm(self.N, p="inf", print_warning=False)
        red = self.knobs.get("reduce")
        if red is None:
            self.Kr = self.K
        else:
            hsv = np.abs(control.hankel_singular_values(self.K))
            order = int(np.sum(hsv > red * hsv[0]))
            self.Kr = control.balred(self.K, order, method="matchdc")
        self.Kd = control.c2d(self.Kr, self.dt, self.knobs["method"])
        self.require(REDUCED_STATES + ("yaw_rate_ref",))
        self._x = None

    def reset(self):
        self._x = None

    def torque(self, v):
        y = np.stack([v[n] for n in REDUCED_STATES], axis=1)
        y[:, -1] -= v["yaw_rate_ref"]
        y = y / self.sx
        n = y.shape[0]
        if self._x is None or self._x.shape[0] != n:
            self._x = np.zeros((n, self.Kd.nstates))
        u = self._x @ self.Kd.C.T + y @ self.Kd.D.T
        self._x = self._x @ self.Kd.A.T + y @ self.Kd.B.T
        return u[:, 0] * self.max_torque_nm
