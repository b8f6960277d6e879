"""H-infinity's paths that the benchmark's designs do not take, on one-state plants of the generalised plant's shape
(8 measurements, 1 control): the bisection on SB10AD when hinfsyn fails or disagrees with its closed loop, the
margin raised when SB10AD refuses the central controller, a plant no controller stabilises; and the per-car
restarts of a batch."""

import copy

import control
import gymnasium as gym
import numpy as np
import pytest
import slycot

import aarb_env  # noqa: F401  (registers the env IDs)
from baselines import hinf
from baselines.hinf import HInf


def _plant(a: float, b: float, q: float, stabilisable: bool = True) -> control.StateSpace:
    """x' = a x + b w + u; z = [q x, u]; y_i = x + n_i (i = 1..8): inputs [w, n (8), u], outputs [z (2), y (8)]."""
    B = np.zeros((1, 10))
    B[0, 0], B[0, 9] = b, 1.0 if stabilisable else 0.0
    C = np.zeros((10, 1))
    C[0, 0], C[2:, 0] = q, 1.0
    D = np.zeros((10, 10))
    D[1, 9], D[2:, 1:9] = 1.0, np.eye(8)
    return control.ss([[a]], B, C, D)


def _closed_loop_norm(P, K) -> float:
    return float(control.system_norm(P.lft(K, nu=1, ny=8), p="inf", print_warning=False))


def test_minimal_gamma_brackets_above_1_and_bisects_to_its_tolerance():
    P = _plant(-1.0, 10.0, 10.0)  # gamma_min 10.26: the bracket grows 1, 10, 100
    exact = control.hinfsyn(P, 8, 1)[2]
    assert 10.0 < exact < 100.0
    for rtol in (1e-3, 1e-6):
        found = hinf.minimal_gamma(P, rtol=rtol)
        assert exact * (1 - 1e-6) <= found <= exact * (1 + rtol)  # the upper end of the last bracket
    small = _plant(-1.0, 1.0, 1.0)  # gamma_min 0.707: inside the first bracket [0, 1]
    assert hinf.minimal_gamma(small, rtol=1e-6) == pytest.approx(control.hinfsyn(small, 8, 1)[2], rel=2e-6)


def test_minimal_gamma_names_a_plant_no_controller_stabilises():
    with pytest.raises(ValueError, match=r"^hinf: no stabilising H-infinity controller found \(gamma > 1e12\)$"):
        hinf.minimal_gamma(_plant(1.0, 1.0, 1.0, stabilisable=False))


@pytest.mark.parametrize("reported", ["fails", "1 % off", "inf"])
def test_a_failed_or_disagreeing_hinfsyn_falls_back_to_the_bisection(monkeypatch, reported):
    """hinfsyn's gamma is kept only within 1 % of its closed loop's norm; otherwise gamma_min is the bisection's."""
    P = _plant(-1.0, 1.0, 1.0)  # gamma_min 0.707 (below 1: 1 % of gamma is less than 1 % / gamma)
    real = control.hinfsyn
    exact = real(P, 8, 1)[2]

    def hinfsyn(P, nmeas, ncon):
        if reported == "fails":
            raise slycot.exceptions.SlycotError("SB10AD failed", 1)
        K, closed_loop, gamma, rcond = real(P, nmeas, ncon)
        return K, closed_loop, (gamma - 0.01 if reported == "1 % off" else np.inf), rcond

    monkeypatch.setattr(hinf.control, "hinfsyn", hinfsyn)
    K, gamma_min = hinf.synthesise(P)
    assert gamma_min == hinf.minimal_gamma(P)
    assert gamma_min == pytest.approx(exact, rel=1e-3)
    assert _closed_loop_norm(P, K) <= hinf.GAMMA_MARGIN * gamma_min * (1 + 1e-6)


def test_hinfsyns_gamma_is_kept_when_it_agrees_with_its_closed_loop(monkeypatch):
    P = _plant(-1.0, 1.0, 1.0)
    real = control.hinfsyn

    def hinfsyn(P, nmeas, ncon):
        K, closed_loop, gamma, rcond = real(P, nmeas, ncon)
        return K, closed_loop, 0.995 * gamma, rcond  # half a per cent off: within the 1 %

    monkeypatch.setattr(hinf.control, "hinfsyn", hinfsyn)
    assert hinf.synthesise(P)[1] == 0.995 * real(P, 8, 1)[2]


def test_the_margin_grows_until_sb10ad_finds_the_central_controller(monkeypatch):
    P = _plant(-1.0, 3.0, 3.0)
    gamma_min = control.hinfsyn(P, 8, 1)[2]
    real, tried = hinf.sb10ad_controller, []

    def sb10ad_controller(P, gamma, refusals=2):
        tried.append(gamma)
        if len(tried) <= refusals:
            raise slycot.exceptions.SlycotError("refused", 1)
        return real(P, gamma)

    monkeypatch.setattr(hinf, "sb10ad_controller", sb10ad_controller)
    K, found = hinf.synthesise(P)
    assert found == gamma_min
    np.testing.assert_allclose(tried, gamma_min * hinf.GAMMA_MARGIN ** np.arange(1, 4), rtol=1e-12)
    assert _closed_loop_norm(P, K) <= tried[-1] * (1 + 1e-6)
    tried.clear()
    monkeypatch.setattr(hinf, "sb10ad_controller", lambda P, gamma: sb10ad_controller(P, gamma, refusals=10**6))
    with pytest.raises(ValueError, match=rf"^hinf: SB10AD found no controller above gamma_min = {gamma_min:.4g}$"):
        hinf.synthesise(P)
    # margins 1.05, 1.05**2, ... up to 10 (1.05**47 = 9.9)
    np.testing.assert_allclose(tried, gamma_min * hinf.GAMMA_MARGIN ** np.arange(1, 48), rtol=1e-12)


def test_a_batch_restarts_only_the_cars_whose_episode_starts():
    """Three cars on the bank: episode_start [False, True, False] at step 300 zeroes car 1's controller state only
    (a vector env's autoreset), as three single-car controllers would act; the state handed in is handed back."""
    env = gym.make("AARB/Bank-v2", driver="hands_off", setup="setup1")
    batch = HInf(env, weighting="yaw_rate")
    singles = [copy.deepcopy(batch) for _ in range(3)]
    plain = copy.deepcopy(batch)  # car 1 without the restart
    obs, _ = env.reset(seed=0)
    observations = []
    for _ in range(305):
        observations.append(obs)
        obs, *_ = env.step(singles[0].predict(obs)[0])
    for s in singles:
        s.reset()
    marker = object()
    for k, o in enumerate(observations):
        cars = np.stack([o, 0.5 * o, -o])
        starts = np.array([False, k == 300, False])
        actions, state = batch.predict(cars, state=marker, episode_start=starts)
        assert state is marker
        if k == 300:
            singles[1].reset()
        expected = [s.predict(c)[0] for s, c in zip(singles, cars)]
        np.testing.assert_array_equal(actions, np.array(expected))
        unrestarted = plain.predict(cars[1])[0]
        if k == 300:  # the restart matters: without it car 1 acts otherwise
            assert not np.array_equal(unrestarted, expected[1])
