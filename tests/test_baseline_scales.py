"""The classical baselines' one tuning knob each: ``torque_weight_scale`` (LQR, LQI, preview LQR: R times the
scale) and ``performance_weight_scale`` (H-infinity: W_p's gain k times the scale). Scale 1 is the default
design; bad scales are refused by name; ``baselines.make`` passes the knobs through."""

import control
import numpy as np
import pytest
import scipy.linalg

import baselines
from aarb_env.envs.env import AARBEnv
from aarb_env.envs.metrics import run_episode
from baselines.base import design_model, with_lane
from baselines.hinf import HInf, thesis_performance_weight
from baselines.lqi import LQI
from baselines.lqr import LQR
from baselines.preview_lqr import PreviewLQR

TORQUE_WEIGHTED = {"lqr": LQR, "lqi": LQI, "preview_lqr": PreviewLQR}
BAD_SCALES = [0, 0.0, -1, -1.0, float("nan"), float("inf"), -float("inf"), "x", None, True]

_CACHE = {}


def _env():
    if "env" not in _CACHE:
        _CACHE["env"] = AARBEnv(scenario="bump", driver="in_loop", setup="setup1", preview_s=1.0)
    return _CACHE["env"]


def _policy(name, **options):
    key = (name, tuple(sorted(options.items())))
    if key not in _CACHE:
        _CACHE[key] = baselines.make(name, _env(), **options)
    return _CACHE[key]


@pytest.mark.parametrize("name", list(TORQUE_WEIGHTED))
def test_unit_torque_weight_scale_is_the_default_design(name):
    default, unit = _policy(name), _policy(name, torque_weight_scale=1.0)
    assert default.torque_weight_scale == unit.torque_weight_scale == 1.0
    assert np.array_equal(unit.gain, default.gain)
    assert np.array_equal(unit.R, default.R) and np.array_equal(unit.Q, default.Q)
    if name == "preview_lqr":
        assert np.array_equal(unit.preview_gains, default.preview_gains)
        assert np.array_equal(unit.tail_gain, default.tail_gain)


@pytest.mark.parametrize("tuning", ["reward", "thesis"])
def test_lqr_with_twice_the_torque_weight_solves_the_riccati_equation_with_2R(tuning):
    env = _env()
    default, doubled = LQR(env, tuning=tuning), LQR(env, tuning=tuning, torque_weight_scale=2.0)
    assert doubled.torque_weight_scale == 2.0
    assert np.array_equal(doubled.R, 2.0 * default.R) and np.array_equal(doubled.Q, default.Q)
    A, B = design_model(default)
    if len(default.state_names) > A.shape[0]:  # the lane states were appended
        A, B = with_lane(A, B, default.params.speed_mps)
    R = 2.0 * default.R
    K = np.linalg.solve(R, B.T @ scipy.linalg.solve_continuous_are(A, B, default.Q, R))
    np.testing.assert_allclose(doubled.gain, K, rtol=1e-9, atol=1e-12 * np.abs(K).max())


@pytest.mark.parametrize("name", list(TORQUE_WEIGHTED))
def test_the_r_scale_reaches_every_gain(name):
    """LQI and preview LQR: R is scaled (Q is not), and the preview law is designed with the same R."""
    default, doubled = _policy(name), _policy(name, torque_weight_scale=2.0)
    assert np.array_equal(doubled.R, 2.0 * default.R) and np.array_equal(doubled.Q, default.Q)
    if name == "preview_lqr":
        assert np.array_equal(doubled.lqr.R, doubled.R) and doubled.lqr.torque_weight_scale == 2.0
        K, P, _ = control.dlqr(doubled.A, doubled.B, doubled.Q, 2.0 * default.R)
        np.testing.assert_allclose(doubled.gain, K, rtol=1e-9)
        solve = np.linalg.solve(2.0 * default.R + doubled.B.T @ P @ doubled.B, doubled.B.T)
        np.testing.assert_allclose(doubled.preview_gains[0], solve @ P @ doubled.E, rtol=1e-9)


@pytest.mark.parametrize("name", list(TORQUE_WEIGHTED))
def test_a_costlier_torque_gives_a_softer_controller(name):
    env = _env()
    default, soft = _policy(name), _policy(name, torque_weight_scale=4.0)
    assert np.linalg.norm(soft.gain) < np.linalg.norm(default.gain)
    if name == "preview_lqr":
        assert np.linalg.norm(soft.preview_gains) < np.linalg.norm(default.preview_gains)
    energy = [run_episode(env, policy, seed=0)["roll_torque_energy_kn2m2s"] for policy in (default, soft)]
    assert 0.0 < energy[1] < energy[0]


def test_hinf_unit_scale_is_the_default_design_and_a_half_synthesises():
    env = _env()
    default = _policy("hinf")
    unit = _policy("hinf", performance_weight_scale=1.0)
    assert unit.performance_weight_scale == 1.0
    assert unit.gamma == default.gamma and unit.gamma_min == default.gamma_min
    assert np.array_equal(unit.K.A, default.K.A) and np.array_equal(unit.K.C, default.K.C)

    half = HInf(env, performance_weight_scale=0.5)
    _, k, a = thesis_performance_weight("in_loop", "setup1", "roll")
    assert half.performance_weight == (0.5 * k, a) and half.performance_weight_scale == 0.5
    assert np.isfinite(half.gamma) and half.gamma > 0.0 and half.checks["NS"]
    print(f"hinf in_loop setup1 roll: gamma(scale 1) = {default.gamma:.4g}, gamma(scale 0.5) = {half.gamma:.4g}")
    action, _ = half.predict(env.reset(seed=0)[0])
    assert np.all(np.isfinite(action))


@pytest.mark.parametrize("value", BAD_SCALES, ids=repr)
@pytest.mark.parametrize("name, knob", [(n, "torque_weight_scale") for n in TORQUE_WEIGHTED]
                         + [("hinf", "performance_weight_scale")])
def test_bad_scales_are_refused_by_value(name, knob, value):
    with pytest.raises(ValueError, match=knob) as error:
        baselines.make(name, _env(), **{knob: value})
    assert repr(value) in str(error.value) and "> 0" in str(error.value)


def test_hinf_names_the_scale_when_the_synthesis_fails(monkeypatch):
    def fail(P):
        raise ValueError("hinf: no stabilising H-infinity controller found (gamma > 1e12)")

    monkeypatch.setattr("baselines.hinf.synthesise", fail)
    with pytest.raises(ValueError, match=r"performance_weight_scale=3\.0.*gamma > 1e12"):
        HInf(_env(), performance_weight_scale=3.0)


def test_make_passes_the_knobs_through():
    policy = baselines.make("lqr", _env(), torque_weight_scale=2.0)
    assert isinstance(policy, LQR) and policy.torque_weight_scale == 2.0
    assert np.array_equal(policy.gain, _policy("lqr", torque_weight_scale=2.0).gain)
    assert baselines.make("preview_lqr", _env(), torque_weight_scale=2.0).torque_weight_scale == 2.0
    with pytest.raises(ValueError, match="unknown option"):
        baselines.make("lqr", _env(), performance_weight_scale=2.0)
