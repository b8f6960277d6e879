"""The robust H-infinity baseline: synthesis on the thesis's weights, the NS/NP/RS/RP checks, closed-loop
stability (continuous and sampled), the discrete controller in the env, and its errors."""

import sys
from pathlib import Path

import control
import gymnasium as gym
import numpy as np
import pytest
import slycot
from mutation import SYNTHESIS_FUNCTIONS, mutating

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.episode.config import OBSERVATION_SCALES
from aarb_env.physics import roads
from aarb_env.physics.plant import ROAD_INPUTS, ROAD_RATE_INPUTS, reduced_model
from baselines import hinf
from baselines.base import design_model
from baselines.hinf import HInf
from baselines.passive import Passive

REPO_ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("aarb_env", "agents", "baselines")

TUNINGS = [("in_loop", "setup1", "yaw_rate"), ("in_loop", "setup1", "roll"), ("in_loop", "setup2", "yaw_rate"),
           ("in_loop", "setup2", "roll"), ("hands_off", "setup1", "yaw_rate"), ("hands_off", "setup2", "yaw_rate")]

_CACHE = {}


def _policy(driver, setup, weighting="yaw_rate", env_id="AARB/Bank-v2"):
    key = (driver, setup, weighting, env_id)
    if key not in _CACHE:
        env = gym.make(env_id, driver=driver, setup=setup)
        _CACHE[key] = (env, HInf(env, weighting=weighting))
    return _CACHE[key]


def _nominal_plant(policy):
    """The design model from torque (per unit of max torque) to the states (nominal units)."""
    A, B = design_model(policy)
    s = policy.scales
    return control.ss(np.diag(1 / s) @ A @ np.diag(s), np.diag(1 / s) @ B * policy.max_torque_nm, np.eye(8), 0)


def _closed_loop(P: control.StateSpace, K: control.StateSpace, n_meas: int = 8, n_con: int = 1):
    """N = F_l(P, K) by the lower LFT's state-space formulas (u = K y; P's D22, y from u, is zero)."""
    B1, B2 = P.B[:, :-n_con], P.B[:, -n_con:]
    C1, C2 = P.C[:-n_meas], P.C[-n_meas:]
    D11, D12, D21 = P.D[:-n_meas, :-n_con], P.D[:-n_meas, -n_con:], P.D[-n_meas:, :-n_con]
    assert np.all(P.D[-n_meas:, -n_con:] == 0.0)
    A = np.block([[P.A + B2 @ K.D @ C2, B2 @ K.C], [K.B @ C2, K.A]])
    B = np.vstack([B1 + B2 @ K.D @ D21, K.B @ D21])
    C = np.hstack([C1 + D12 @ K.D @ C2, D12 @ K.C])
    return A, B, C, D11 + D12 @ K.D @ D21


def _peak_gains(A, B, C, D, blocks) -> list[float]:
    """Largest singular value over frequency of each (rows, columns) block of C (jw - A)^-1 B + D: a
    sweep over 0 and 1e-5 ... 1e7 rad/s, refined around each block's peak (a lower bound of its norm)."""
    eye = np.eye(A.shape[0])

    def sigma(w):
        H = C @ np.linalg.solve(1j * w * eye - A, B) + D
        return [np.linalg.svd(H[np.ix_(r, c)], compute_uv=False)[0] for r, c in blocks]

    grid = np.concatenate([[0.0], np.logspace(-5, 7, 1200)])
    values = np.array([sigma(w) for w in grid])
    peaks = []
    for j in range(len(blocks)):
        i = int(np.argmax(values[:, j]))
        fine = np.linspace(grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)], 101)
        peaks.append(max(values[i, j], max(sigma(w)[j] for w in fine)))
    return peaks


def _episode(env, policy, observations: list | None = None):
    obs, _ = env.reset(seed=0)
    policy.reset()
    total, actions = 0.0, []
    while True:
        action, _ = policy.predict(obs)
        actions.append(action)
        if observations is not None:
            observations.append(obs)
        obs, reward, terminated, truncated, _ = env.step(action)
        total += reward
        if terminated or truncated:
            return total, np.array(actions)


@pytest.mark.parametrize("driver,setup,weighting", TUNINGS)
def test_synthesis_succeeds_with_the_thesis_weights(driver, setup, weighting):
    env, policy = _policy(driver, setup, weighting)
    state, k, a = hinf.THESIS_WP[(driver, setup, weighting)]
    assert (policy.weighted_state, policy.performance_weight) == (state, (k, a))
    # its P is eq. 3.11's on these weights (test_generalised_plant_is_eq_3_11_built_from_the_reduced_model)
    P = hinf.generalised_plant(Passive(env), state, k, a)
    assert all(np.array_equal(getattr(policy.P, m), getattr(P, m)) for m in "ABCD")
    assert np.isfinite(policy.gamma) and policy.gamma > 0
    # the controller is the central one at GAMMA_MARGIN * gamma_min, and it keeps that bound
    assert policy.gamma_min <= policy.gamma <= hinf.GAMMA_MARGIN * policy.gamma_min * (1 + 1e-3)
    # eq. 3.11's direct term W_u(inf) W_im from u_delta to z_u bounds gamma from below for every controller
    assert policy.gamma >= hinf.W_IM * hinf.WU_HF * (1 - 1e-6)


@pytest.mark.parametrize("driver,setup,weighting", TUNINGS)
def test_gamma_and_the_robustness_verdicts_follow_from_the_closed_loop(driver, setup, weighting):
    """N = F_l(P, K) rebuilt from P and K by the LFT formulas, its norms by a frequency sweep (input and
    output 0 are u_delta and y_delta): gamma = ||N||, N11 and N22 as reported, and the thesis's verdicts
    (3.2, l. 957-963) on these numbers: NS all poles in the left half plane, NP = NS and ||N22|| < 1,
    RS = NS and ||N11|| < 1, RP = RS and ||N|| < 1."""
    _, policy = _policy(driver, setup, weighting)
    A, B, C, D = _closed_loop(policy.P, policy.K)
    everything, rest = list(range(C.shape[0])), list(range(1, C.shape[0]))
    n, n11, n22 = _peak_gains(A, B, C, D, [(everything, list(range(B.shape[1]))), ([0], [0]),
                                            (rest, list(range(1, B.shape[1])))])
    for reported, swept in ((policy.gamma, n), (policy.checks["N11"], n11), (policy.checks["N22"], n22)):
        assert swept <= reported * (1 + 1e-6) and swept >= reported * (1 - 1e-3)
    c = policy.checks
    ns = bool(np.max(np.linalg.eigvals(A).real) < 0)
    assert ns and c["NS"]
    assert min(abs(n - 1), abs(n11 - 1), abs(n22 - 1)) > 1e-2  # clear verdicts
    assert c["NP"] == (ns and n22 < 1) and c["RS"] == (ns and n11 < 1) and c["RP"] == (ns and n11 < 1 and n < 1)


@pytest.mark.parametrize("driver,setup,weighting", TUNINGS)
def test_closed_loop_with_the_design_model_is_stable(driver, setup, weighting):
    """Continuous K on the design model (u = K y, positive feedback as in P), and the sampled loop: the
    design model held over the control period with the Tustin-discretised K."""
    env, policy = _policy(driver, setup, weighting)
    G = _nominal_plant(policy)
    continuous = control.feedback(G, policy.K, sign=1)
    assert np.all(continuous.poles().real < 0)
    sampled = control.feedback(control.c2d(G, policy.dt, "zoh"), policy.K_discrete, sign=1)
    assert np.all(np.abs(sampled.poles()) < 1)


def test_gamma_min_agrees_with_a_bisection_on_sb10ad():
    """hinfsyn's gamma iteration and an independent bisection on SB10AD's suboptimal mode agree."""
    env, policy = _policy("hands_off", "setup1", "yaw_rate")
    assert policy.gamma_min == control.hinfsyn(policy.P, 8, 1)[2]  # hinfsyn's own, its closed loop agreeing
    assert hinf.minimal_gamma(policy.P, rtol=1e-4) == pytest.approx(policy.gamma_min, rel=2e-3)
    assert hinf.minimal_gamma(policy.P) == pytest.approx(policy.gamma_min, rel=2e-3)  # its default: 1e-3
    with pytest.raises(slycot.exceptions.SlycotError):  # below gamma_min there is no controller
        hinf.sb10ad_controller(policy.P, 0.99 * policy.gamma_min)


def test_n11_is_the_weighted_input_complementary_sensitivity():
    """N11 = -W_im T_i, recomputed from K and the design model on a frequency grid."""
    env, policy = _policy("in_loop", "setup1", "roll")
    G = _nominal_plant(policy)
    w = np.logspace(-3, 4, 400)
    L = np.array([-(policy.K(1j * x) @ G(1j * x)).item() for x in w])  # loop gain at the plant input
    t_i = L / (1 + L)
    peak = hinf.W_IM * np.max(np.abs(t_i))
    assert peak <= policy.checks["N11"] * (1 + 1e-3)
    assert peak >= 0.98 * policy.checks["N11"]


@pytest.mark.skipif(mutating(), reason="mutmut's trampolines are calls of the project's functions too")
def test_the_synthesis_runs_no_other_project_function():
    """What makes a design from P's matrices (the key of ``hinf._DESIGNS``) calls no function of the project but
    ``SYNTHESIS_FUNCTIONS``: a mutant of any other leaves a design of the same P unchanged, so a mutant's run may
    share the designs synthesised before it (``tests/mutation.py``)."""
    _, policy = _policy("hands_off", "setup2", "yaw_rate")
    called = set()

    def profile(frame, event, arg):
        path = Path(frame.f_code.co_filename)
        if event == "call" and path.is_relative_to(REPO_ROOT) and path.relative_to(REPO_ROOT).parts[0] in PACKAGES:
            called.add(f"{frame.f_globals['__name__']}.{frame.f_code.co_qualname.split('.')[0]}")  # with its locals

    saved = dict(hinf._DESIGNS)
    hinf._DESIGNS.clear()
    sys.setprofile(profile)
    try:
        design = hinf._designed(policy.P)
    finally:
        sys.setprofile(None)
        hinf._DESIGNS.update(saved)
    assert design[1] == policy.gamma_min and design[3] == policy.checks
    assert "baselines.hinf.synthesise" in called
    assert called <= {f"baselines.hinf.{name}" for name in SYNTHESIS_FUNCTIONS}


def test_makeweight_meets_its_three_gains():
    W = hinf.makeweight(0.1, 10.0, 3.0)
    assert abs(W(0)) == pytest.approx(0.1)
    assert abs(W(10j)) == pytest.approx(1.0)
    assert abs(W(1e9j)) == pytest.approx(3.0, rel=1e-6)
    for dc, hf in ((0.0, 2.0), (1.0, 2.0), (0.5, 1.0)):  # the gains must bracket 1 strictly
        with pytest.raises(ValueError, match=rf"makeweight needs 0 < dc < 1 < hf, got dc={dc}, hf={hf}"):
            hinf.makeweight(dc, 10.0, hf)


@pytest.mark.parametrize("driver", ["hands_off", "in_loop"])
def test_discrete_controller_drives_a_full_bank_episode(driver):
    """The H-infinity car runs the 10 s episode; hands off the passive car leaves the lane on the 4 % bank,
    the H-infinity car holds it (thesis 5.2.2, setup 1)."""
    env, policy = _policy(driver, "setup1")
    _, passive = _episode(env, Passive(env))
    observations = []
    _, actions = _episode(env, policy, observations)
    assert len(actions) == 1000 and (driver == "in_loop" or len(passive) < 1000)
    # the actions are the Tustin controller's response to its measurements, simulated by python-control: the
    # design model's states in nominal units with the yaw rate as its error to the reference (module doc)
    u = _controller_response(env, policy, np.array(observations))
    np.testing.assert_allclose(actions[:, 0], np.clip(u, -1.0, 1.0), rtol=0, atol=1e-6)
    assert np.max(np.abs(u)) > 0.05


def _controller_response(env, policy, observations: np.ndarray) -> np.ndarray:
    """K_discrete's output [per unit of the maximum torque] over an episode's observations, from rest."""
    from aarb_env.episode.config import OBSERVATION_SCALES
    from aarb_env.physics.plant import REDUCED_STATES
    names = list(env.unwrapped.observation_names)
    physical = observations * np.asarray(env.unwrapped.observation_scales)
    y = np.stack([physical[:, names.index(n)] for n in REDUCED_STATES], axis=1)
    y[:, REDUCED_STATES.index("yaw_rate")] -= physical[:, names.index("yaw_rate_ref")]
    y /= np.array([OBSERVATION_SCALES[n] for n in REDUCED_STATES])
    K = policy.K_discrete
    return np.atleast_2d(control.forced_response(K, np.arange(len(y)) * K.dt, y.T).outputs)[0]


def test_in_loop_bank_levels_the_body_and_setup1_gains_most():
    """With the roll weighting (the thesis's in-loop choice) on the 4 % bank: with setup 1 the episode costs
    less than half the passive car's. The thesis has setup 2 lose (5.2.1, l. 1428: "steering torque increases with
    setup-2"); ours gains with setup 2 too, less: levelling the body on the slope leans the wheels uphill
    (camber to the road), which helps in either setup and outweighs setup 2's downhill roll steer. (With the
    yaw-rate weighting the in-loop controller fights the driver's lane keeping for the yaw rate; see the
    module docstring.)"""
    cost = {}
    for setup in ("setup1", "setup2"):
        env, policy = _policy("in_loop", setup, "roll")
        passive, _ = _episode(env, Passive(env))
        active, _ = _episode(env, policy)
        cost[setup] = (passive, active)
    assert cost["setup1"][1] > 0.5 * cost["setup1"][0]  # returns (negative): higher is better
    assert cost["setup1"][1] > cost["setup2"][1] > cost["setup2"][0]


def test_hands_off_bump_beats_the_passive_car():
    env, policy = _policy("hands_off", "setup1", "yaw_rate", env_id="AARB/Bump-v2")
    passive, _ = _episode(env, Passive(env))
    active, _ = _episode(env, policy)
    assert active > 1.2 * passive  # rewards are negative: at least 20 % less cost


def test_batch_keeps_one_controller_state_per_car():
    env, policy = _policy("in_loop", "setup1", "roll")
    obs, _ = env.reset(seed=0)
    observations = [obs]
    for _ in range(300):
        action, _ = policy.predict(obs)
        obs, *_ = env.step(action)
        observations.append(obs)
    observations = np.array(observations)
    policy.reset()
    single = np.array([policy.predict(o)[0] for o in observations])
    # three cars: the recorded run, the same run scaled by 0.5 (a linear controller: half the torque,
    # where unsaturated) and a car at rest
    policy.reset()
    batch = np.array([policy.predict(np.stack([o, 0.5 * o, 0 * o]))[0] for o in observations])
    np.testing.assert_allclose(batch[:, 0], single, atol=1e-6)
    unsaturated = np.abs(single[:, 0]) < 0.99
    np.testing.assert_allclose(batch[unsaturated, 1, 0], 0.5 * single[unsaturated, 0], atol=1e-6)
    np.testing.assert_array_equal(batch[:, 2], 0.0)
    # a change of the number of cars starts fresh controller states
    first, _ = policy.predict(observations[0])
    np.testing.assert_allclose(first, single[0], atol=1e-6)


def test_reset_zeroes_the_controller_state():
    env, policy = _policy("in_loop", "setup1", "roll")
    first, _ = _episode(env, policy)
    second, _ = _episode(env, policy)
    assert first == pytest.approx(second, rel=1e-9)


def test_bad_options_raise_and_name_the_allowed_values():
    env = gym.make("AARB/Bank-v2")
    with pytest.raises(ValueError, match=r"tuning='reward'.*allowed.*thesis"):
        HInf(env, tuning="reward")
    with pytest.raises(ValueError, match=r"weighting='heave'.*allowed.*roll.*yaw_rate"):
        HInf(env, weighting="heave")


def test_missing_observation_entries_raise():
    env = gym.make("AARB/Bank-v2", observation=("roll", "roll_rate", "yaw_rate"))
    with pytest.raises(ValueError, match=r"hinf needs the observation entries .*yaw_rate_ref"):
        HInf(env)


@pytest.mark.slow
def test_vector_env_cars_keep_their_own_controller_across_autoresets():
    """Two cars in the native vector env (random scenarios of different lengths, so that they autoreset at
    different steps) act as two scalar envs with a controller each: ``episode_start`` zeroes only the
    restarting car's controller state. Next-step autoreset: the step after an episode's end returns the
    new episode's first observation (and ignores the action)."""
    from aarb_env.envs.vector import AARBVectorEnv

    n, steps = 2, 1300
    vec = AARBVectorEnv(num_envs=n, **gym.spec("AARB/Mixed-v2").kwargs)
    scalars = [gym.make("AARB/Mixed-v2") for _ in range(n)]
    policy, singles = HInf(vec), [HInf(env) for env in scalars]
    obs_v, _ = vec.reset(seed=100)
    obs_s = [env.reset(seed=100 + i)[0] for i, env in enumerate(scalars)]
    first, restart = np.ones(n, dtype=bool), np.zeros(n, dtype=bool)
    resets = []
    for t in range(steps):
        action_v, _ = policy.predict(obs_v, episode_start=first)
        for i, env in enumerate(scalars):
            if restart[i]:
                obs_s[i] = env.reset()[0]
                resets.append((i, t))
                continue
            if first[i]:
                singles[i].reset()
            action, _ = singles[i].predict(obs_s[i])
            np.testing.assert_allclose(action_v[i], action, rtol=0, atol=1e-6)
            obs_s[i] = env.step(action_v[i])[0]
        obs_v, _, terminated, truncated, _ = vec.step(action_v)
        np.testing.assert_allclose(obs_v, np.stack(obs_s), rtol=0, atol=1e-5)
        first, restart = restart, terminated | truncated
    assert {i for i, _ in resets} == set(range(n))
    assert len({t for _, t in resets}) == len(resets)  # the cars restart at different steps


def _response(sys: control.StateSpace, w_radps: float) -> np.ndarray:
    """C (jw - A)^-1 B + D."""
    return sys.C @ np.linalg.solve(1j * w_radps * np.eye(sys.nstates) - sys.A, sys.B) + sys.D


@pytest.mark.parametrize("driver,setup,weighting", [("in_loop", "setup1", "roll"), ("hands_off", "setup2", "yaw_rate")])
def test_generalised_plant_is_eq_3_11_built_from_the_reduced_model(driver, setup, weighting):
    """Every block of P at three frequencies against eq. 3.11 assembled here from the reduced model's inputs
    (SI, then divided by the observation scales): torque u (per unit of T_max) and its uncertainty W_im u_delta;
    each wheel's road height with its rate s h and the cross slope's gravity (the Jacobian of
    roads.lateral_gravity by central differences), low-passed; the front steer; the yaw-rate reference; the
    noise; W_u on the perturbed input and W_p on the states' errors."""
    env = gym.make("AARB/Bank-v2", driver=driver, setup=setup)
    designer = Passive(env)  # P needs the env's design spec only: no synthesis
    state, k, a = hinf.THESIS_WP[(driver, setup, weighting)]
    P, p, t_max = hinf.generalised_plant(designer, state, k, a), designer.params, designer.max_torque_nm
    model = reduced_model(p, p.speed_mps)
    col = list(model.input_labels).index
    scales = np.array([OBSERVATION_SCALES[n] for n in hinf.REDUCED_STATES])
    eps = 1e-6
    gravity = [(roads.lateral_gravity(eps * np.eye(4)[i][None], p.track_m)[0]
                - roads.lateral_gravity(-eps * np.eye(4)[i][None], p.track_m)[0]) / (2 * eps) for i in range(4)]
    j = hinf.REDUCED_STATES.index(state)
    n_w = 2 + 4 + 1 + 8
    for w in (0.3, 3.0, 30.0):
        s = 1j * w
        to_x = lambda b, s=s: np.linalg.solve(s * np.eye(8) - model.A, b)  # state per SI input
        lowpass = lambda hz, s=s: 1.0 / (s / (2 * np.pi * hz) + 1.0)
        y = np.zeros((8, n_w + 1), dtype=complex)  # measurements per input [w, u]
        y[:, -1] = to_x(model.B[:, col("roll_torque")]) * t_max / scales
        y[:, 0] = hinf.W_IM * y[:, -1]
        y[-1, 1] = -hinf.REF_RADPS / scales[-1] * lowpass(hinf.REF_HZ)
        for i, (height, rate) in enumerate(zip(ROAD_INPUTS, ROAD_RATE_INPUTS)):
            b = model.B[:, col(height)] + model.B[:, col("lateral_gravity")] * gravity[i] + s * model.B[:, col(rate)]
            y[:, 2 + i] = to_x(b) / scales * hinf.ROAD_M * lowpass(hinf.ROAD_HZ)
        steer = (model.B[:, col("steer_fl")] + model.B[:, col("steer_fr")]) * OBSERVATION_SCALES[
            "steering_wheel_angle"] / p.steering.ratio
        y[:, 6] = to_x(steer) / scales * lowpass(hinf.STEER_HZ)
        y[:, 7:7 + 8] = hinf.NOISE * np.eye(8)
        errors = y.copy()
        errors[:, 7:7 + 8] = 0.0  # W_p weighs the states' errors, not the noise
        weights = np.array([(k * scales[i] / (s + a)) if i == j else scales[i] for i in range(8)]) / t_max
        W_u = hinf.makeweight(hinf.WU_DC, p.actuator.max_roll_torque_rate_nm_per_s / t_max, hinf.WU_HF)(s)
        expected = np.zeros((2 + 8 + 8, n_w + 1), dtype=complex)
        expected[0, -1] = 1.0  # y_delta = u
        expected[1, -1], expected[1, 0] = W_u, W_u * hinf.W_IM
        expected[2:10] = weights[:, None] * errors
        expected[10:] = y
        got = _response(P, w)
        np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-9 * np.abs(expected).max())



@pytest.mark.parametrize("pole, d11, d22, expected", [
    (-1.0, 0.5, 0.5, dict(NS=True, NP=True, RS=True, RP=True)),
    (-1.0, 0.5, 1.5, dict(NS=True, NP=False, RS=True, RP=False)),
    (-1.0, 1.5, 0.5, dict(NS=True, NP=True, RS=False, RP=False)),
    (-1.0, 1.0, 1.0, dict(NS=True, NP=False, RS=False, RP=False)),  # the bounds are strict
    (-1.0, 0.5, 1.0, dict(NS=True, NP=False, RS=True, RP=False)),
    (0.0, 0.5, 0.5, dict(NS=False, NP=False, RS=False, RP=False)),
    (0.5, 0.5, 0.5, dict(NS=False, NP=False, RS=False, RP=False)),
])
def test_robustness_checks_follow_their_definitions(pole, d11, d22, expected):
    """NS: N's poles in the open left half-plane; NP: NS and ||N22|| < 1; RS: NS and ||N11|| < 1; RP: RS and
    ||N|| < 1 (thesis 3.2, the conditions before 3.3), on an N of static blocks d11 (u_delta -> y_delta), d22."""
    N = control.ss([[pole]], [[0.0, 0.0]], [[0.0], [0.0]], [[d11, 0.0], [0.0, d22]])
    checks = hinf.robustness_checks(N)
    if expected["NS"]:
        assert checks["N11"] == pytest.approx(d11) and checks["N22"] == pytest.approx(d22)
        assert checks["N"] == pytest.approx(max(d11, d22))
    assert {k: checks[k] for k in expected} == expected


def test_the_controllers_input_is_the_states_in_nominal_units_with_the_yaw_rate_error():
    """y = x / n with the yaw rate less its reference (the performance channel of eq. 3.11 acts on the error)."""
    env, policy = _policy("in_loop", "setup1", "yaw_rate")
    rng = np.random.default_rng(0)
    v = {name: rng.standard_normal(3) * OBSERVATION_SCALES[name] for name in policy.observation_names}
    y = policy.measurement(v)
    for i, name in enumerate(("z", "z_dot", "pitch", "pitch_rate", "roll", "roll_rate", "v_y", "yaw_rate")):
        error = v[name] - (v["yaw_rate_ref"] if name == "yaw_rate" else 0.0)
        np.testing.assert_allclose(y[:, i], error / OBSERVATION_SCALES[name], rtol=1e-12)
