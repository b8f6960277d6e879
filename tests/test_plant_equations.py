"""Single equations of the plant (aarb_env.physics.plant) checked entry by entry: the external inputs \
(eqs. 2.20-2.22), the
wheels' vertical equation of the full model (eqs. 2.9-2.12), the speeds a model is built for, and the models' names."""

import numpy as np
import pytest

from aarb_env.physics.plant import FULL_STATES, REDUCED_STATES, full_model, reduced_model
from aarb_env.physics.vehicle import preset


@pytest.mark.parametrize("model, states", [(reduced_model, REDUCED_STATES), (full_model, FULL_STATES)])
def test_wind_and_lateral_gravity_enter_with_their_sign_and_the_car_s_mass_and_inertia(model, states):
    """A side-wind force at the centre of gravity and a bank's lateral gravity accelerate the car sideways with
    their own sign (ISO 8855: +y to the left), a wind yaw moment turns it about z by M / I_zz; neither acts
    through the other's channel."""
    params = preset()
    plant = model(params)
    v_y, yaw = states.index("v_y"), states.index("yaw_rate")
    force, moment, gravity = (plant.input_index[n] for n in ("wind_force", "wind_yaw_moment", "lateral_gravity"))
    lateral = plant.output_index["lateral_acceleration"]
    m, inertia = params.mass_kg, params.yaw_inertia_kgm2
    assert plant.B[v_y, force] == pytest.approx(1.0 / m, rel=1e-12)
    assert plant.D[lateral, force] == pytest.approx(1.0 / m, rel=1e-12)
    assert plant.B[v_y, gravity] == plant.D[lateral, gravity] == pytest.approx(1.0, rel=1e-12)
    assert plant.B[yaw, moment] == pytest.approx(1.0 / inertia, rel=1e-12)
    assert plant.B[yaw, force] == plant.B[yaw, gravity] == plant.B[v_y, moment] == 0.0


def test_each_wheel_is_pushed_by_its_tyre_over_its_own_unsprung_mass():
    """Eqs. 2.9-2.12: m_u zu'' = k_t (Z_r - zu) - (suspension and bar force on the body): a road height under one
    wheel accelerates that wheel alone, by k_t / m_u (front and rear masses differ)."""
    params = preset()
    plant = full_model(params)
    k_t = params.tyre_vertical_stiffness_n_per_m
    masses = {"fl": params.unsprung_mass_front_kg, "fr": params.unsprung_mass_front_kg,
              "rl": params.unsprung_mass_rear_kg, "rr": params.unsprung_mass_rear_kg}
    for wheel, mass in masses.items():
        row = plant.B[FULL_STATES.index(f"zu_{wheel}_dot")]
        expected = np.zeros(plant.ninputs)
        expected[plant.input_index[f"road_{wheel}"]] = k_t / mass
        np.testing.assert_allclose(row[[plant.input_index[f"road_{w}"] for w in masses]],
                                   expected[[plant.input_index[f"road_{w}"] for w in masses]], rtol=1e-12)


@pytest.mark.parametrize("speed", [0.5, 100.0])
def test_the_speed_range_includes_its_ends(speed):
    assert reduced_model(preset(), speed).A.shape == (8, 8)


@pytest.mark.parametrize("speed", [0.4999, 100.001])
def test_a_speed_just_outside_the_range_is_named(speed):
    with pytest.raises(ValueError, match=rf"speed_mps = {speed!r} is out of range; allowed \[0\.5, 100\] m/s"):
        reduced_model(preset(), speed)


def test_the_models_carry_their_names():
    assert reduced_model(preset()).name == "reduced_roll_yaw"
    assert full_model(preset()).name == "full_roll_yaw"
