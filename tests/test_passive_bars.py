"""Passive anti-roll bars (aarb_env.physics.plant, eqs. 2.7, 2.9-2.10): a bar of roll stiffness k_R on an axle \
adds exactly
k_R to the body's roll stiffness, and its axle's road inputs roll the body by k_R / track per metre of height
difference; heave and pitch do not feel it. The sedan has none, so only a car given bars shows this."""

import numpy as np
import pytest

from aarb_env.physics.plant import REDUCED_INPUTS, REDUCED_STATES, reduced_model
from aarb_env.physics.vehicle import preset


@pytest.mark.parametrize("front_nm_per_rad, rear_nm_per_rad", [(20e3, 0.0), (0.0, 15e3), (20e3, 15e3)])
def test_a_passive_bar_adds_its_roll_stiffness_on_its_own_axle(front_nm_per_rad, rear_nm_per_rad):
    plain = preset()
    barred = plain.with_changes(passive_arb_front_nm_per_rad=front_nm_per_rad,
                                passive_arb_rear_nm_per_rad=rear_nm_per_rad)
    A0, B0 = reduced_model(plain).A, reduced_model(plain).B
    A1, B1 = reduced_model(barred).A, reduced_model(barred).B
    roll_acc, roll = REDUCED_STATES.index("roll_rate"), REDUCED_STATES.index("roll")
    inertia, track = plain.roll_inertia_kgm2, plain.track_m
    assert A1[roll_acc, roll] - A0[roll_acc, roll] == pytest.approx(-(front_nm_per_rad + rear_nm_per_rad) / inertia,
                                                                     rel=1e-12)
    column = {w: REDUCED_INPUTS.index(f"road_{w}") for w in ("fl", "fr", "rl", "rr")}
    per_metre = {"fl": front_nm_per_rad, "fr": -front_nm_per_rad, "rl": rear_nm_per_rad, "rr": -rear_nm_per_rad}
    for wheel, k in per_metre.items():
        assert B1[roll_acc, column[wheel]] - B0[roll_acc, column[wheel]] == pytest.approx(
            k / track / inertia, rel=1e-12, abs=1e-12)
    untouched = [i for i in range(len(REDUCED_STATES)) if i != roll_acc]
    np.testing.assert_allclose(A1[untouched], A0[untouched], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(B1[untouched], B0[untouched], rtol=1e-12, atol=1e-9)
