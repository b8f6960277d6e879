"""The plant's optional roll moment of the lateral force (aarb_env.physics.plant, after the roll-plane model of Rajamani
2005, Vehicle Dynamics and Control): the tyres' lateral force, acting at the roll axis a height h under the centre of
gravity, rolls the body by h * sum(F_y), and gravity adds m g h * roll; on both models."""

import numpy as np
import pytest

from aarb_env.physics.plant import FULL_STATES, REDUCED_STATES, full_model, reduced_model
from aarb_env.physics.units import GRAVITY_MPS2
from aarb_env.physics.vehicle import preset


@pytest.mark.parametrize("model, states", [(reduced_model, REDUCED_STATES), (full_model, FULL_STATES)])
@pytest.mark.parametrize("setup", ["setup1", "setup2"])
def test_the_option_adds_the_lateral_forces_and_gravitys_roll_moments(model, states, setup):
    params = preset("sedan", setup)
    plain = model(params, 25.0)
    coupled = model(params, 25.0, roll_moment_of_lateral_force=True)
    forces = [plain.output_index[f"lateral_force_{w}"] for w in ("fl", "fr", "rl", "rr")]
    h, m, inertia = params.roll_arm_m, params.mass_kg, params.roll_inertia_kgm2
    roll_acc, roll = states.index("roll_rate"), states.index("roll")
    expected_A = plain.A[roll_acc] + h / inertia * plain.C[forces].sum(axis=0)
    expected_A[roll] += m * GRAVITY_MPS2 * h / inertia
    np.testing.assert_allclose(coupled.A[roll_acc], expected_A, rtol=1e-12, atol=1e-12 * np.abs(expected_A).max())
    expected_B = plain.B[roll_acc] + h / inertia * plain.D[forces].sum(axis=0)
    np.testing.assert_allclose(coupled.B[roll_acc], expected_B, rtol=1e-12, atol=1e-12 * np.abs(expected_B).max())
    others = [i for i in range(len(states)) if i != roll_acc]
    np.testing.assert_array_equal(coupled.A[others], plain.A[others])
    assert h > 0 and not np.array_equal(coupled.A[roll_acc], plain.A[roll_acc])
