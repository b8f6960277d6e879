"""Preview LQR: discrete-time LQ optimal control with road preview (Tomizuka 1975, "Optimal continuous
finite preview problem", IEEE TAC 20(3); its discrete form: Tomizuka & Whitney 1975, "Optimal discrete
finite preview problems", ASME J. Dyn. Sys. Meas. Control 97(4); for vehicle suspensions Louam, Wilson
& Sharp 1988, "Optimal control of a vehicle suspension incorporating the time delay between front and
rear wheel inputs", Vehicle System Dynamics 17(6)). It needs the env's road preview (``preview_s`` > 0).

Design model. The reduced roll-yaw model (``baselines.base.design_model``, with the lane states of
``with_lane`` when the reward prices them, exactly as ``LQR``) with its road inputs: the heights
``road_fl..rr`` [m] (and the cross slope's lateral gravity, linearised, g_y = -g/(2 w) sum of the
axles' (z_left - z_right)) and the rates ``road_rate_fl..rr`` [m/s]. Discretised at the control period
dt: the torque held over the period (ZOH); the road taken as linear in time over each period (it moves
between its values at the period's ends, its rate is that chord's slope). Both exactly (Van Loan's block
exponential), so that

    x[k+1] = A x[k] + B u[k] + E w[k],   w[k] = [z_fl, z_fr, z_rl, z_rr at step k;
                                                 (z[k+1] - z[k]) / dt per wheel]   (8 entries)

``road_hold="zoh"`` holds the heights over the period instead (E from the plain ZOH of the road inputs).

Cost. The env's reward terms that the design model sees, with ``LQR``'s weights (``tuning="reward"``:
roll, yaw-rate error, lane states on Q, torque on R, from ``aarb_env.episode.rewards.quadratic_weights``; the
same Q and R are read from an ``LQR`` built on the env, so the two share one source;
``torque_weight_scale`` (the tuning knob) is passed to it: it multiplies R, in K and in the preview gains
alike; 1 is the default design, > 1: a costlier torque, a softer controller). The env's step cost
is dt (x[k+1]' Q x[k+1] + u[k]' R u[k]); over an infinite horizon that is the standard discrete cost
sum x[k]' Q x[k] + u[k]' R u[k] up to the constant x[0]' Q x[0] (the factor dt changes no gain). As in
``LQR`` the torque-rate and steering-wheel-torque terms are left out.

Law (the derivation). With the value function V_k(x) = x' P x + 2 x' g_k + c_k, Bellman's equation

    V_k(x) = min_u  x' Q x + u' R u + V_{k+1}(A x + B u + E w[k])

gives u[k] = -(R + B'PB)^-1 B' (P A x[k] + P E w[k] + g_{k+1}); P solves the DARE, K = (R + B'PB)^-1
B'PA, and with A_c = A - B K the linear term obeys g_k = A_c' (P E w[k] + g_{k+1}), so
g_{k+1} = sum_{i>=0} A_c'^(i+1) P E w[k+1+i]. Hence

    u[k] = -K x[k] - sum_{j>=0} K_w,j w[k+j],      K_w,j = (R + B'PB)^-1 B' A_c'^j P E,

j = 0 the disturbance of the coming period (it acts on x[k+1]), j the one of the period that starts j
steps from now. K_w,j decays like A_c^j (``preview_gains``, shape (H, 1, 8)). The road is known for
j < H; beyond, it is held at its last known value (heights constant, rates zero), which the closed-form
tail K_tail = (R + B'PB)^-1 B' A_c'^H (I - A_c')^-1 P E_heights prices (``tail_gain``). Holding, rather
than the textbook zero beyond the preview, is the best predictor of an ISO 8608 road (waviness 2: the
height is a random walk in distance) and keeps a bank's or a crown's steady cross slope; on bumps the
two agree.

Road from the preview. The observation holds, per side, PREVIEW_POINTS heights at distances
d_j = V preview_s (j+1)/10 ahead of the front axle. Distances are counted in control steps (V dt per
step): a sample seen i steps ago at d_j lies at s_j - i steps from the front axle now, s_j = d_j/(V dt).
The policy keeps the previews of the last W steps (W covers the preview and the wheelbase) and
interpolates all of them, linearly in distance (the newest sample wins where two coincide), onto the
front wheels' future steps m = 0..H and the rear wheels', which see the front's road n_L = L/(V dt)
steps later (at m - n_L). With memory, the road under the wheels now and behind the front axle (what the
rear wheels meet next) was previewed earlier: when preview_s * control_hz / PREVIEW_POINTS is an integer
(e.g. 1 s or 0.5 s at 100 Hz), every front-wheel point on the step grid was once a sample, and the
interpolation is exact there. At the episode's start the road under and behind the car is taken as 0:
the env starts the car at rest in its zero state, which is the equilibrium on a level road (every
scenario starts level, the random road fades in). Beyond the farthest sample the road is held.

All of this is linear in the stored previews: u = -K x - F[k'] . previews, with F one filter per age k'
of the episode's memory (k' < W - 1 while it fills; then a fixed FIR filter).

Limits. The law is optimal for its design model, which knows no steering system. In the roll cost (driver
in the loop) the model is right and the preview pays; hands off, part of the yaw and lateral response to a
bump comes from the steering system (kingpin moments against the rack friction), which the model lacks, so
the preview of the design model's yaw disturbance helps less. K from the DARE
at 100 Hz is up to ~17 % below LQR's continuous gain (the sampled-data optimum; they meet as dt -> 0).

The policy is stateful: call ``reset()`` at an episode's start (``predict(..., episode_start=...)``
resets the starting cars only), and ``predict`` once per env step. It is designed for the env's
nominal speed (as ``LQR``): with a randomised speed the previewed distances no longer match its steps.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg

from aarb_env.episode.config import PREVIEW_POINTS
from aarb_env.physics.plant import GRAVITY_MPS2, ROAD_INPUTS, ROAD_RATE_INPUTS, reduced_model
from aarb_env.physics.roads import SIDES
from baselines.base import Policy, design_model, with_lane
from baselines.lqr import LQR, check_scale

ROAD_HOLDS = ("ramp", "zoh")
_CACHE_LIMIT = 5_000_000
"""Most filter entries kept for the memory's filling phase (beyond: computed each step)."""


def discretise(A: np.ndarray, B: np.ndarray, B_height: np.ndarray, B_rate: np.ndarray, dt: float,
               road_hold: str = "ramp") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A_d, B_d, E): the exact discretisation over dt of dx/dt = A x + B u + B_height z + B_rate dz/dt
    (B_height, B_rate: (n, p) each) with u held and the road z linear in time over the period
    (``road_hold="ramp"``: z(t_k + s) = z_k + s r_k, r_k its rate) or held (``"zoh"``: z = z_k, the rate
    input r_k held). E (n, 2p) maps w = [z_k; r_k]."""
    if road_hold not in ROAD_HOLDS:
        raise ValueError(f"road_hold={road_hold!r}; allowed: {list(ROAD_HOLDS)}")
    n, m, p = A.shape[0], B.shape[1], B_height.shape[1]
    size = n + m + 2 * p
    M = np.zeros((size, size))
    M[:n, :n], M[:n, n:n + m] = A, B
    M[:n, n + m:n + m + p], M[:n, n + m + p:] = B_height, B_rate
    if road_hold == "ramp":
        M[n + m:n + m + p, n + m + p:] = np.eye(p)  # dz/dt = r
    Md = scipy.linalg.expm(M * dt)
    return Md[:n, :n], Md[:n, n:n + m], Md[:n, n + m:]


class PreviewLQR(Policy):
    name = "preview_lqr"

    def __init__(self, env, tuning: str = "reward", weighting: str = "roll", road_hold: str = "ramp",
                 torque_weight_scale: float = 1.0):
        super().__init__(env)
        self.torque_weight_scale = check_scale("torque_weight_scale", torque_weight_scale)
        if road_hold not in ROAD_HOLDS:
            raise ValueError(f"road_hold={road_hold!r}; allowed: {list(ROAD_HOLDS)}")
        if self.config.preview_s <= 0:
            raise ValueError(f"{self.name} needs the road preview: make the env with preview_s > 0 "
                             f"(e.g. preview_s=1.0); this env has preview_s={self.config.preview_s}")
        left = tuple(f"preview_{SIDES[0]}_{j}" for j in range(PREVIEW_POINTS))
        right = tuple(f"preview_{SIDES[1]}_{j}" for j in range(PREVIEW_POINTS))
        missing = [name for name in left + right if name not in self.observation_names]
        if missing:
            raise ValueError(f"{self.name} needs the preview entries {missing} in the observation; make the env "
                             f"with preview_s > 0 (it has preview_s={self.config.preview_s})")
        # the weights (R scaled), states and yaw-rate error
        self.lqr = LQR(env, tuning=tuning, weighting=weighting, torque_weight_scale=self.torque_weight_scale)
        self.state_names, self.Q, self.R = self.lqr.state_names, self.lqr.Q, self.lqr.R
        self._preview_columns = (left, right)
        self.road_hold = road_hold

        # --- the design model with its road inputs ---
        p = self.params
        sys = reduced_model(p, p.speed_mps)
        col = sys.input_labels.index
        n_plant, n = sys.nstates, len(self.state_names)
        A, B = design_model(self)
        if n > n_plant:  # LQR appended the lane states
            A, B = with_lane(A, B, p.speed_mps)
        B_height, B_rate = np.zeros((n, 4)), np.zeros((n, 4))
        B_height[:n_plant] = sys.B[:, [col(name) for name in ROAD_INPUTS]]
        B_rate[:n_plant] = sys.B[:, [col(name) for name in ROAD_RATE_INPUTS]]
        # the road's cross slope tilts gravity (aarb_env.physics.roads.lateral_gravity, linearised)
        gravity_per_height = -GRAVITY_MPS2 / (2.0 * p.track_m) * np.array([1.0, -1.0, 1.0, -1.0])
        B_height[:n_plant] += np.outer(sys.B[:, col("lateral_gravity")], gravity_per_height)
        self.A, self.B, self.E = discretise(A, B, B_height, B_rate, self.dt, road_hold)

        # --- the LQ law: K from the DARE, the preview gains K_w,j ---
        self.gain, P, self.closed_loop_poles = control.dlqr(self.A, self.B, self.Q, self.R)
        self.gain, self.P = np.asarray(self.gain), np.asarray(P)
        # s_j = d_j / (V dt): the preview points ahead of the front axle [control steps]; n_L = L / (V dt)
        self.sample_steps = self.config.preview_s * np.arange(1, PREVIEW_POINTS + 1) / (PREVIEW_POINTS * self.dt)
        self.rear_delay_steps = p.wheelbase_m / (p.speed_mps * self.dt)
        self.horizon = int(np.ceil(self.sample_steps[-1] + self.rear_delay_steps)) + 1  # H
        Ac_T = (self.A - self.B @ self.gain).T
        solve = np.linalg.inv(self.R + self.B.T @ self.P @ self.B) @ self.B.T  # (R + B'PB)^-1 B'
        gains, power = np.empty((self.horizon, 1, self.E.shape[1])), np.eye(n)
        for j in range(self.horizon):
            gains[j] = solve @ power @ self.P @ self.E
            power = Ac_T @ power
        self.preview_gains = gains
        self.tail_gain = solve @ power @ np.linalg.solve(np.eye(n) - Ac_T, self.P @ self.E[:, :4])
        self.memory_steps = self.horizon + 1  # W: the oldest sample still needed lies left of the rear wheel
        self._coefficients = self.road_coefficients()
        self._filters: dict[int, np.ndarray] = {}
        self._cache_transients = self.memory_steps ** 2 * 2 * PREVIEW_POINTS <= _CACHE_LIMIT
        self.reset()

    # --- the law as a filter of the stored previews -----------------------------------------------------

    def road_coefficients(self) -> np.ndarray:
        """c (4, H+1): u_ff = sum_wheel c[wheel] . z_wheel[0..H], from the preview gains, the chord rates
        and the held tail; wheel order (fl, fr, rl, rr), z_wheel[m] the wheel's road m steps from now."""
        H, c = self.horizon, np.zeros((4, self.horizon + 1))
        for j in range(H):
            g = self.preview_gains[j, 0]
            c[:, j] += g[:4] - g[4:] / self.dt  # height, and the rate's -z[j]/dt
            c[:, j + 1] += g[4:] / self.dt  # the rate's +z[j+1]/dt
        c[:, H] += self.tail_gain[0]
        return c

    def interpolation(self, age: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per axle (front, rear): (i0, i1, t), the road at the axle's wheels m = 0..H steps from now is
        (1 - t[m]) memory[i0[m]] + t[m] memory[i1[m]] per side, flat indices into memory[:, side, :]
        (W*P entries); index -1 is the level road at the start (height 0). ``age`` + 1 previews stored."""
        age = min(int(age), self.memory_steps - 1)
        P = PREVIEW_POINTS
        ago = np.arange(age + 1)
        position = (self.sample_steps[None, :] - ago[:, None]).ravel()  # steps ahead of the front axle now
        index = (ago[:, None] * P + np.arange(P)[None, :]).ravel()
        position, first = np.unique(np.round(position, 9), return_index=True)  # sorted; the newest wins
        index = index[first]
        position, index = np.concatenate([[-float(age)], position]), np.concatenate([[-1], index])
        m = np.arange(self.horizon + 1, dtype=float)
        out = []
        for query in (m, m - self.rear_delay_steps):
            q = np.clip(query, position[0], position[-1])  # hold beyond the ends
            right = np.clip(np.searchsorted(position, q, side="right"), 1, len(position) - 1)
            t = (q - position[right - 1]) / (position[right] - position[right - 1])
            out.append((index[right - 1], index[right], t))
        return out

    def road_ahead(self, car: int = 0) -> np.ndarray:
        """The road [m] the law assumes under each wheel (fl, fr, rl, rr) 0..H steps from now, (4, H+1)."""
        memory = np.concatenate([self._memory[car].transpose(1, 0, 2).reshape(2, -1), np.zeros((2, 1))], axis=1)
        road = np.empty((4, self.horizon + 1))
        for axle, (i0, i1, t) in enumerate(self.interpolation(max(int(self._age[car]), 0))):
            road[2 * axle:2 * axle + 2] = (1.0 - t) * memory[:, i0] + t * memory[:, i1]  # index -1: the 0 column
        return road

    def filter(self, age: int) -> np.ndarray:
        """F (W, 2, P) with u_ff = sum(F * memory): memory[i, side, j] the preview seen i steps ago at
        point j, for a memory that holds ``age`` + 1 previews (age >= W - 1: the steady filter)."""
        age = min(int(age), self.memory_steps - 1)
        if age in self._filters:
            return self._filters[age]
        F = np.zeros((2, self.memory_steps * PREVIEW_POINTS + 1))  # the last entry: the start's level road
        for axle, (i0, i1, t) in enumerate(self.interpolation(age)):
            for side in range(2):
                coef = self._coefficients[2 * axle + side]
                np.add.at(F[side], i0, coef * (1.0 - t))
                np.add.at(F[side], i1, coef * t)
        F = F[:, :-1].reshape(2, self.memory_steps, PREVIEW_POINTS).transpose(1, 0, 2).copy()
        if age == self.memory_steps - 1 or self._cache_transients:
            self._filters[age] = F
        return F

    # --- the policy -------------------------------------------------------------------------------------

    def reset(self) -> None:
        """No previews stored: the first torque call sizes the memory for its batch of cars."""
        self._memory = np.zeros((0, self.memory_steps, 2, PREVIEW_POINTS))
        self._age = np.zeros(0, dtype=np.int64)  # per car: previews stored - 1 (-1: none yet)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        if episode_start is not None:
            starts = np.atleast_1d(np.asarray(episode_start, dtype=bool))
            if len(self._age) == len(starts):
                self._memory[starts] = 0.0
                self._age[starts] = -1
            elif starts.any():
                self.reset()
        return super().predict(obs, state, None, deterministic)

    def torque(self, v):
        x = self.lqr.feedback_state(v)
        n = x.shape[0]
        seen = np.stack([np.stack([v[name] for name in side], axis=1) for side in self._preview_columns], axis=1)
        if len(self._age) != n:  # a new batch size: new episodes
            self._memory = np.zeros((n, self.memory_steps, 2, PREVIEW_POINTS))
            self._age = np.full(n, -1, dtype=np.int64)
        # the previews of earlier steps move one step back; the oldest leaves
        self._memory = np.concatenate([seen[:, None], self._memory[:, :-1]], axis=1)
        self._age = self._age + 1
        feedforward = np.empty(n)
        ages = np.minimum(self._age, self.memory_steps - 1)
        for age in np.unique(ages):
            cars = ages == age
            feedforward[cars] = np.einsum("isp,nisp->n", self.filter(age), self._memory[cars])
        return -(x @ self.gain.T)[:, 0] - feedforward
