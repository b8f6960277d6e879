"""The Kalman filter's design model (baselines.kalman.DesignModel) against the reduced model it extends: the road
shaping filter's spectrum is ISO 8608's, and the body sees through it what the reduced model sees from the road's
heights and rates; the front road-wheel angle steers both front wheels."""

import numpy as np
import pytest

from aarb_env.episode import sensors as sensor_models
from aarb_env.physics.plant import REDUCED_STATES, ROAD_INPUTS, ROAD_RATE_INPUTS, reduced_model
from aarb_env.physics.vehicle import preset
from baselines.kalman import (
    FILTER_STATES,
    ROAD_CLASS_A,
    ROAD_CUTOFF_WAVENUMBER,
    ROAD_REFERENCE_WAVENUMBER,
    ROAD_STATES,
    DesignModel,
    discretise,
    production_channels,
    state_channels,
)

SPEED_MPS = 100 / 3.6
N_BODY, N_ROAD = len(REDUCED_STATES), len(ROAD_STATES)


def _response(A, B, s):
    """Transfer matrix (s I - A)^-1 B at the complex frequency s [rad/s]."""
    return np.linalg.solve(s * np.eye(len(A)) - A, B)


@pytest.mark.parametrize("wavenumber", [0.02, 0.1, 0.5, 2.0])
def test_the_road_states_have_the_iso8608_spectrum(wavenumber):
    """One-sided spatial PSD of each road state, G(n) = 2 v |H(j 2 pi n v)|^2 q, against ISO 8608's
    G_d(n0) (n0/n)^2, flattened below the cut-off n_c: G_d(n0) n0^2 / (n^2 + n_c^2) [m^3]."""
    model = DesignModel(preset(), SPEED_MPS, road_psd_m3=4 * ROAD_CLASS_A)
    road = slice(N_BODY, N_BODY + N_ROAD)
    omega = 2 * np.pi * wavenumber * SPEED_MPS
    H = _response(model.A[road, road], model.G[road, :N_ROAD], 1j * omega)
    psd = 2 * SPEED_MPS * np.real(np.diag(H @ np.diag(np.diag(model.Q)[:N_ROAD]) @ H.conj().T))
    iso = 4 * ROAD_CLASS_A * ROAD_REFERENCE_WAVENUMBER**2 / (wavenumber**2 + ROAD_CUTOFF_WAVENUMBER**2)
    np.testing.assert_allclose(psd, iso, rtol=1e-10)


@pytest.mark.parametrize("omega", [0.5, 8.0, 60.0])
def test_the_body_sees_the_shaped_road_through_its_heights_and_rates(omega):
    """From a road noise w: z = w / (s + alpha), dz/dt = s w / (s + alpha), alpha = 2 pi n_c v; the design model's
    body response equals the reduced model's to that height and rate; its known inputs are the roll torque and
    the front road-wheel angle (steer_fl = steer_fr)."""
    model, sys = DesignModel(preset(), SPEED_MPS), reduced_model(preset(), SPEED_MPS)
    col = list(sys.input_labels).index
    s, alpha = 1j * omega, 2 * np.pi * ROAD_CUTOFF_WAVENUMBER * SPEED_MPS
    body_from_noise = _response(model.A, model.G, s)[:N_BODY, :N_ROAD]
    heights = _response(sys.A, sys.B[:, [col(n) for n in ROAD_INPUTS]], s)
    rates = _response(sys.A, sys.B[:, [col(n) for n in ROAD_RATE_INPUTS]], s)
    expected = (heights + s * rates) / (s + alpha)
    np.testing.assert_allclose(body_from_noise, expected, rtol=1e-9, atol=1e-12 * np.abs(expected).max())
    known = _response(model.A, model.B, s)[:N_BODY]
    torque = _response(sys.A, sys.B[:, [col("roll_torque")]], s)[:, 0]
    steer = _response(sys.A, sys.B[:, [col("steer_fl"), col("steer_fr")]], s).sum(axis=1)
    np.testing.assert_allclose(known[:, 0], torque, rtol=1e-9, atol=1e-12 * np.abs(torque).max())
    np.testing.assert_allclose(known[:, 1], steer, rtol=1e-9, atol=1e-12 * np.abs(steer).max())


def test_each_production_channel_has_its_sensors_noise_and_quantisation():
    """Variance per channel: the datasheet's noise^2 plus a uniform quantiser's lsb^2 / 12 (Widrow), summed over
    a wheel-speed difference's two sensors; all seven direct sensors and both axles' differences are there."""
    datasheet = {s.name: s for s in sensor_models.PRODUCTION}
    channels = production_channels(DesignModel(preset(), SPEED_MPS), sensor_models.PRODUCTION, 0.01)
    assert len(channels) == 9
    for channel in channels:
        expected = sum(datasheet[e].noise_std**2 + datasheet[e].lsb**2 / 12.0 for e in channel.entries)
        assert channel.variance == pytest.approx(expected, rel=1e-12), channel.entries
        assert channel.weights == ((1.0,) if len(channel.entries) == 1 else (1.0, -1.0))
    assert {c.entries for c in channels} >= {(f"ride_height_{w}",) for w in ("fl", "fr", "rl", "rr")}


def test_full_state_channels_measure_each_observed_state_with_the_envs_noise():
    """One channel per observed design state: that state itself, no feedthrough, no latency, variance
    (sensor_noise x its nominal scale)^2; states the observation lacks get none."""
    names, scales = ("roll", "yaw_rate", "lateral_deviation", "z"), np.array([0.02, 0.1, 1.0, 0.01])
    channels = state_channels(names, scales, 0.05)
    assert [c.entries for c in channels] == [("z",), ("roll",), ("yaw_rate",)]  # in REDUCED_STATES' order
    for channel in channels:
        name = channel.entries[0]
        np.testing.assert_array_equal(channel.row, np.eye(len(FILTER_STATES))[FILTER_STATES.index(name)])
        assert channel.weights == (1.0,) and channel.latency == 0 and not np.any(channel.feedthrough)
        assert channel.variance == pytest.approx((0.05 * scales[names.index(name)]) ** 2, rel=1e-12)


def test_the_process_noise_scale_is_a_rougher_road():
    """Scaling the road's process noise by s gives the discrete noise of a road with s times its PSD."""
    dt = 0.01
    scaled = discretise(DesignModel(preset(), SPEED_MPS), dt, process_noise_scale=3.0)
    rougher = discretise(DesignModel(preset(), SPEED_MPS, road_psd_m3=3 * ROAD_CLASS_A), dt)
    for a, b in zip(scaled, rougher):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-15 * np.abs(b).max())
    plain = discretise(DesignModel(preset(), SPEED_MPS), dt)
    assert not np.allclose(plain[2], scaled[2])


def test_an_outputs_steering_feedthrough_is_both_front_wheels():
    """The lateral acceleration reads the road-wheel angle directly: its feedthrough is D_steer_fl + D_steer_fr."""
    model, sys = DesignModel(preset(), SPEED_MPS), reduced_model(preset(), SPEED_MPS)
    i, col = list(sys.output_labels).index("lateral_acceleration"), list(sys.input_labels).index
    _, feedthrough = model.output("lateral_acceleration")
    assert feedthrough[0] == sys.D[i, col("roll_torque")]
    assert feedthrough[1] == pytest.approx(sys.D[i, col("steer_fl")] + sys.D[i, col("steer_fr")], rel=1e-12)
    assert abs(feedthrough[1]) > 1.0  # m/s^2 per rad: the tyres' direct response
