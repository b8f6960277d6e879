"""The plant's external inputs (aarb_env.plant, eqs. 2.20-2.22): a side-wind force at the centre of gravity and a
bank's lateral gravity accelerate the car sideways with their own sign (ISO 8855: +y to the left), a wind yaw
moment turns it about z by M / I_zz; neither acts through the other's channel."""

import pytest

from aarb_env.plant import FULL_STATES, REDUCED_STATES, full_model, reduced_model
from aarb_env.vehicle import preset


@pytest.mark.parametrize("model, states", [(reduced_model, REDUCED_STATES), (full_model, FULL_STATES)])
def test_wind_and_lateral_gravity_enter_with_their_sign_and_the_car_s_mass_and_inertia(model, states):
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
