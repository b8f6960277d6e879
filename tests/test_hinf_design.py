"""The H-infinity design's bookkeeping: the generalised plant's order, the Tustin discretisation of K, the designs
kept per process (``DESIGNS_KEPT``, the latest ones), and the tuning knobs' names in their errors."""

import gymnasium as gym
import numpy as np
import pytest
from test_hinf_paths import _plant

import aarb_env  # noqa: F401  (registers the env IDs)
import baselines
from aarb_env.envs.env import AARBEnv
from baselines import hinf
from baselines.hinf import HInf
from baselines.passive import Passive


@pytest.mark.parametrize("driver,setup,weighting", [("in_loop", "setup1", "roll"), ("hands_off", "setup2", "yaw_rate")])
def test_the_generalised_plant_has_no_state_beyond_its_blocks(driver, setup, weighting):
    """20 states: the design model's 8, W_p's integral (one state weighted by k/(s+a)), W_u's 1, each road input's
    height and rate low-passes (4 x 2), the steer's and the reference's low-pass; a larger P synthesises a larger K."""
    state, k, a = hinf.THESIS_WP[(driver, setup, weighting)]
    P = hinf.generalised_plant(Passive(gym.make("AARB/Bank-v2", driver=driver, setup=setup)), state, k, a)
    assert (P.nstates, P.ninputs, P.noutputs) == (8 + 1 + 1 + 8 + 1 + 1, 2 + 4 + 1 + 8 + 1, 2 + 8 + 8)


def test_the_discrete_controller_is_the_tustin_map_of_k():
    """K_d(e^{jwT}) = K(j (2/T) tan(wT/2)) (the bilinear map, with its frequency warping) up to Nyquist."""
    policy = HInf(gym.make("AARB/Bank-v2", driver="in_loop", setup="setup1"), weighting="roll")
    T = policy.dt
    for w in np.pi / T * np.array([1e-3, 0.1, 0.5, 0.9]):
        warped = 2.0 / T * np.tan(w * T / 2.0)
        np.testing.assert_allclose(policy.K_discrete(np.exp(1j * w * T)), policy.K(1j * warped), rtol=1e-6)


def test_a_process_keeps_the_latest_designs_and_reuses_them(monkeypatch):
    monkeypatch.setattr(hinf, "_DESIGNS", {})
    plants = [_plant(-1.0, 1.0 + 0.01 * i, 1.0) for i in range(hinf.DESIGNS_KEPT + 2)]
    designs = [hinf._designed(P) for P in plants]
    assert len(hinf._DESIGNS) == hinf.DESIGNS_KEPT
    assert hinf._designed(plants[-1]) is designs[-1] and hinf._designed(plants[2]) is designs[2]  # kept: reused
    assert hinf._designed(plants[0]) is not designs[0]  # the oldest two were dropped: designed again
    assert len(hinf._DESIGNS) == hinf.DESIGNS_KEPT and hinf._designed(plants[2]) is not designs[2]


@pytest.mark.parametrize("name, knob", [("lqr", "torque_weight_scale"), ("lqi", "torque_weight_scale"),
                                        ("preview_lqr", "torque_weight_scale"), ("hinf", "performance_weight_scale")])
def test_a_bad_scale_names_its_knob(name, knob):
    env = AARBEnv(scenario="bump", driver="in_loop", setup="setup1", preview_s=1.0)
    with pytest.raises(ValueError) as error:
        baselines.make(name, env, **{knob: -2.0})
    assert str(error.value) == f"{knob}=-2.0; allowed: a finite number > 0 (1 is the default design)"
