"""Road profiles and gusts: exact slopes, geometry of the thesis scenarios, ISO 8608 statistics."""

import numpy as np
import pytest
from scipy.integrate import quad

from aarb_env.physics.roads import (
    PROFILES,
    Bank,
    Bump,
    Crown,
    DoubleBump,
    Flat,
    Gust,
    RoughRoad,
    Sum,
    lateral_gravity,
    make_profile,
    preview,
    wheel_road,
)

TRACK_M = 1.7004       # the sedan's track (aarb_env.physics.vehicle)
WHEELBASE_M = 2.9853   # the sedan's wheelbase a + b
SPEED_MPS = 100 / 3.6  # the thesis's test speed, 100 km/h

# ISO 8608 class values G_d(n0) [m^3] at n0 = 0.1 cycles/m, typed in from the standard's table.
ISO_GD_N0 = {"A": 16e-6, "C": 256e-6, "D": 1024e-6}
ISO_BAND = (0.011, 2.83)

EVERY_PROFILE = [
    Flat(), Bump(), Bump(side="left", height_m=-0.03, length_m=2.5), Bump(side="both"), DoubleBump(), Bank(),
    Bank(high_side="right", transition_m=5.0), Crown(), RoughRoad(), RoughRoad("E", seed=7, length_m=300.0),
    Sum((Bank(), RoughRoad("B"))),
]


@pytest.mark.parametrize("road", EVERY_PROFILE, ids=lambda r: type(r).__name__)
def test_slope_is_the_derivative_of_the_height(road):
    # Central difference with h = 1e-6 m: truncation error ~h^2 z''' and, across the C1 joints of
    # the bumps and ramps, ~h |jump of z''| < 1e-6; rounding ~1e-16 z / h. Tolerance: 2e-6 m/m.
    x = np.concatenate([np.linspace(-5.0, 120.0, 2001), [30.0, 30.5, 31.0, 50.0, 70.0, 60.0, 61.0]])
    h = 1e-6
    z_left, z_right, s_left, s_right = road.profile(x, TRACK_M)
    up, down = road.profile(x + h, TRACK_M), road.profile(x - h, TRACK_M)
    np.testing.assert_allclose(s_left, (up[0] - down[0]) / (2 * h), rtol=0, atol=2e-6)
    np.testing.assert_allclose(s_right, (up[1] - down[1]) / (2 * h), rtol=0, atol=2e-6)
    assert z_left.shape == z_right.shape == s_left.shape == s_right.shape == x.shape


def test_rear_wheels_see_the_front_road_one_wheelbase_later():
    dx = WHEELBASE_M / 50  # 50 samples per wheelbase
    x = np.arange(3000) * dx
    for road in (DoubleBump(), Bank(), RoughRoad("D")):
        heights, rates = wheel_road(road, x, SPEED_MPS, WHEELBASE_M, TRACK_M)
        assert heights.shape == rates.shape == (x.size, 4)
        # rl, rr at sample i = fl, fr at sample i - 50; x differs by rounding only (~1e-13 m)
        np.testing.assert_allclose(heights[50:, 2:], heights[:-50, :2], rtol=0, atol=1e-12)
        np.testing.assert_allclose(rates[50:, 2:], rates[:-50, :2], rtol=0, atol=1e-10)


def test_road_rate_is_slope_times_speed_and_speed_may_vary():
    x = np.linspace(0, 100, 501)
    road = Bump()
    _, rates = wheel_road(road, x, SPEED_MPS, WHEELBASE_M, TRACK_M)
    slope_right = road.profile(x, TRACK_M)[3]
    np.testing.assert_allclose(rates[:, 1], slope_right * SPEED_MPS, rtol=1e-15, atol=0)
    speed = np.linspace(20, 30, x.size)
    _, rates = wheel_road(road, x, speed, WHEELBASE_M, TRACK_M)
    np.testing.assert_allclose(rates[:, 1], slope_right * speed, rtol=1e-15, atol=0)
    with pytest.raises(ValueError, match="speed_mps"):
        wheel_road(road, x, -1.0, WHEELBASE_M, TRACK_M)


@pytest.mark.parametrize("side, bumped", [("right", [1]), ("left", [0]), ("both", [0, 1])])
def test_bump_is_under_the_named_side_only(side, bumped):
    road = Bump(height_m=0.05, length_m=1.0, position_m=30.0, side=side)
    x = np.linspace(0.0, 100.0, 100001)
    z = np.stack(road.profile(x, TRACK_M)[:2])
    for track in (0, 1):
        if track in bumped:
            assert z[track].max() == pytest.approx(0.05, rel=1e-12)   # peak height
            assert x[np.argmax(z[track])] == pytest.approx(30.5, abs=1e-3)  # at position + length/2
            assert np.all(z[track][(x < 30.0) | (x > 31.0)] == 0.0)
        else:
            assert np.all(z[track] == 0.0)


@pytest.mark.parametrize("first_side, first, second", [("right", 1, 0), ("left", 0, 1)])
def test_double_bump_first_side_then_the_other(first_side, first, second):
    road = DoubleBump(first_side=first_side)  # thesis 5.1, fig. 5.1: right first, then left
    x = np.array([30.5, 60.5])
    z = road.profile(x, TRACK_M)[:2]
    np.testing.assert_allclose(z[first], [0.05, 0.0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(z[second], [0.0, 0.05], rtol=1e-12, atol=0)


@pytest.mark.parametrize("road, slope", [(Bank(), 0.04), (Crown(), 0.02)])
def test_cross_slope_reaches_its_value_and_gravity_pushes_downhill(road, slope):
    x = np.linspace(0.0, 200.0, 2001)
    z_left, z_right = road.profile(x, TRACK_M)[:2]
    s = (z_left - z_right) / TRACK_M
    before, after = x <= road.start_m, x >= road.start_m + road.transition_m
    assert np.all(s[before] == 0.0)                             # straight and level before start_m
    np.testing.assert_allclose(s[after], slope, rtol=1e-12)     # left high by slope
    assert np.all(np.diff(s) >= 0.0)                            # a monotonic ramp
    np.testing.assert_allclose(z_left + z_right, 0.0, atol=1e-18)  # turns about the centreline
    heights, _ = wheel_road(road, x, SPEED_MPS, WHEELBASE_M, TRACK_M)
    g_y = lateral_gravity(heights, TRACK_M)
    both_axles_on_it = x - WHEELBASE_M >= road.start_m + road.transition_m
    # exactly -g s / sqrt(1 + s^2); about -g s (sqrt factor 0.9992 at 4 %: rtol 1e-3)
    np.testing.assert_allclose(g_y[both_axles_on_it], -9.81 * slope / np.sqrt(1 + slope**2), rtol=1e-12)
    np.testing.assert_allclose(g_y[both_axles_on_it], -9.81 * slope, rtol=1e-3)
    assert np.all(g_y[x <= road.start_m] == 0.0)


def test_right_high_bank_pushes_left():
    heights, _ = wheel_road(Bank(high_side="right"), np.array([200.0]), SPEED_MPS, WHEELBASE_M, TRACK_M)
    np.testing.assert_allclose(lateral_gravity(heights, TRACK_M), [9.81 * 0.04 / np.sqrt(1.0016)], rtol=1e-12)


def _one_period(road, track_m=TRACK_M):
    """Both tracks sampled at N equispaced points over one full period of the road."""
    n_samples = 2 ** int(np.ceil(np.log2(2.2 * ISO_BAND[1] * road.length_m)))  # above Nyquist of 2.83 c/m
    x = np.arange(n_samples) * (road.length_m / n_samples)
    z_left, z_right = road.profile(x, track_m)[:2]
    return x, z_left, z_right


@pytest.mark.parametrize("road_class, length_m", [("A", 500.0), ("C", 2000.0), ("D", 500.0)])
def test_rough_road_variance_and_psd_match_iso8608(road_class, length_m):
    road = RoughRoad(road_class, seed=3, length_m=length_m)
    x, z_left, z_right = _one_period(road)
    g0, n0 = ISO_GD_N0[road_class], 0.1
    # Variance over one period = integral of G_d(n) = G0 (n/n0)^-2 over the ISO band, exact by
    # construction (discrete orthogonality of the harmonics): rtol 1e-9.
    expected = g0 * n0**2 * (1 / ISO_BAND[0] - 1 / ISO_BAND[1])
    np.testing.assert_allclose(np.var(z_left), expected, rtol=1e-9)
    np.testing.assert_allclose(np.var(z_right), expected, rtol=1e-9)
    # One-sided periodogram vs G_d(n), away from the band edges. Each bin holds its band's average
    # of G_d, which differs from the point value by (dn / 2n)^2 < 0.3 % for n > 0.02: rtol 1 %.
    n = np.fft.rfftfreq(x.size, d=x[1] - x[0])
    dn = n[1]
    psd = 2 * np.abs(np.fft.rfft(z_left)) ** 2 / x.size**2 / dn
    inside = (n > 0.02) & (n < 2.8)
    np.testing.assert_allclose(psd[inside], g0 * (n[inside] / n0) ** -2, rtol=1e-2)
    assert np.all(psd[(n < 0.0105) | (n > 2.835)] < 1e-20 * g0)  # nothing outside the ISO band


def test_rough_road_tracks_are_correlated_with_the_stated_coherence():
    road = RoughRoad("C", seed=5, length_m=500.0)
    x, z_left, z_right = _one_period(road)
    n = np.fft.rfftfreq(x.size, d=x[1] - x[0])
    f_left, f_right = np.fft.rfft(z_left), np.fft.rfft(z_right)
    inside = (n > 0.0115) & (n < 2.825)
    # co-spectrum / auto-spectrum = exp(-(n/n0) B / L_c) at every harmonic
    co = (f_left * np.conj(f_right)).real[inside] / np.abs(f_left[inside]) ** 2
    np.testing.assert_allclose(co, np.exp(-(n[inside] / 0.1) * TRACK_M / 5.0), rtol=1e-9, atol=1e-12)
    # Variance of the left-right difference (roll excitation) = integral of 2 G_d (1 - coh) over the
    # band; the harmonics hold band averages of G_d times coh at the band centre: rtol 1 %.
    g_d = lambda f: 256e-6 * (f / 0.1) ** -2
    expected, _ = quad(lambda f: 2 * g_d(f) * (1 - np.exp(-(f / 0.1) * TRACK_M / 5.0)), *ISO_BAND, limit=200)
    np.testing.assert_allclose(np.var(z_left - z_right), expected, rtol=1e-2)


def test_rough_road_is_reproducible_per_seed_and_differs_across_seeds():
    x = np.linspace(-3.0, 700.0, 7001)
    a = RoughRoad("C", seed=11).profile(x, TRACK_M)
    b = RoughRoad("C", seed=11).profile(x, TRACK_M)
    c = RoughRoad("C", seed=12).profile(x, TRACK_M)
    for left, right in zip(a, b):
        assert np.array_equal(left, right)  # bit for bit
    assert np.max(np.abs(a[0] - c[0])) > 1e-3  # class C: sigma = 15 mm per track


def test_rough_road_is_periodic_up_to_the_last_point_before_its_period():
    """np.mod(-1e-17, L) rounds to L itself: the interpolation must stay on its grid there."""
    road = RoughRoad(length_m=300.0)
    at = [np.stack(road.profile(np.array([x]), TRACK_M)) for x in (-1e-17, 0.0, 300.0, 600.0)]
    for other in at[1:]:
        np.testing.assert_allclose(other, at[0], rtol=1e-12, atol=1e-15)


def test_rough_road_matches_the_plain_sum_of_cosines():
    road = RoughRoad("C", seed=2, length_m=300.0)
    k_first, dn, amplitude, phase_left, phase_right = road.components(TRACK_M)
    x = np.random.default_rng(0).uniform(-10.0, 1000.0, 300)
    omega = 2 * np.pi * dn * (k_first + np.arange(amplitude.size))
    arg_left, arg_right = np.outer(x, omega) + phase_left, np.outer(x, omega) + phase_right
    expected = [(amplitude * np.cos(arg_left)).sum(1), (amplitude * np.cos(arg_right)).sum(1),
                -(amplitude * omega * np.sin(arg_left)).sum(1), -(amplitude * omega * np.sin(arg_right)).sum(1)]
    # interpolated from the exact grid: heights (sigma 15 mm) within 1e-8 m, slopes (sigma 0.017) within 1e-5
    for got, want, atol in zip(road.profile(x, TRACK_M), expected, (1e-8, 1e-8, 1e-5, 1e-5)):
        np.testing.assert_allclose(got, want, rtol=0, atol=atol)


def test_preview_shapes_and_values():
    road = Sum((DoubleBump(), Bank()))
    d = np.linspace(0.0, 20.0, 41)
    one = preview(road, 25.0, d, TRACK_M)
    assert one.shape == (2, d.size)
    z_left, z_right = road.profile(25.0 + d, TRACK_M)[:2]
    np.testing.assert_allclose(one, np.stack([z_left, z_right]), rtol=0, atol=0)
    xs = np.array([0.0, 25.0, 55.0])
    many = preview(road, xs, d, TRACK_M)
    assert many.shape == (3, 2, d.size)
    np.testing.assert_allclose(many[1], one, rtol=0, atol=0)
    assert many[1, 1, 11] == pytest.approx(0.05, rel=1e-12)  # the right bump's peak 5.5 m ahead of 25 m
    with pytest.raises(ValueError, match=r"distances_m must have shape \(m,\), got \(2, 3\)"):
        preview(road, 25.0, np.zeros((2, 3)), TRACK_M)


def test_registry_builds_every_named_profile():
    assert set(PROFILES) == {"flat", "bump", "double_bump", "bank", "crown", "rough_road"}
    x = np.linspace(0.0, 50.0, 11)
    for name in PROFILES:
        out = make_profile(name).profile(x, TRACK_M)
        assert len(out) == 4 and all(a.shape == x.shape for a in out)
    assert make_profile("bump", side="left").side == "left"
    with pytest.raises(ValueError, match="unknown road profile 'hill'"):
        make_profile("hill")


@pytest.mark.parametrize("cls, field, value", [
    (Bump, "height_m", 0.5), (Bump, "length_m", 0.0), (Bump, "position_m", float("nan")), (Bump, "side", "up"),
    (DoubleBump, "spacing_m", -1.0), (DoubleBump, "first_side", "both"), (Bank, "slope", -0.04),
    (Bank, "transition_m", 0.0), (Bank, "high_side", "middle"), (Crown, "slope", 0.5),
    (RoughRoad, "road_class", "Z"), (RoughRoad, "seed", -1), (RoughRoad, "seed", 1.5),
    (RoughRoad, "length_m", 10.0), (RoughRoad, "coherence_length_m", 0.0),
    (Gust, "duration_s", 0.0), (Gust, "peak_force_n", float("inf")), (Gust, "direction", "up"),
    (Bump, "height_m", "5 cm"),
])
def test_bad_values_raise_naming_field_value_and_range(cls, field, value):
    with pytest.raises(ValueError, match=rf"{cls.__name__}\.{field} = .*allowed"):
        cls(**{field: value})


def test_sum_rejects_what_is_not_a_profile():
    with pytest.raises(ValueError, match=r"Sum\.parts = .*allowed"):
        Sum((Bank(), 3.0))
    for parts in ((), Bank()):  # empty, or one profile not in a tuple
        with pytest.raises(ValueError, match=r"Sum\.parts = .*allowed a non-empty tuple of profiles"):
            Sum(parts)
    assert Sum([Bank(), Flat()]).parts == (Bank(), Flat())


@pytest.mark.parametrize("direction, sign", [("left", 1.0), ("right", -1.0)])
def test_gust_force_and_moment(direction, sign):
    gust = Gust(peak_force_n=1500.0, start_s=2.0, duration_s=1.0, yaw_arm_m=0.3, direction=direction)
    t = np.linspace(0.0, 5.0, 5001)
    force, moment = gust.forces(t)
    assert force.shape == moment.shape == t.shape
    np.testing.assert_allclose(force[t == 2.5], [sign * 1500.0], rtol=1e-12)   # peak mid-gust
    np.testing.assert_allclose(moment, force * 0.3, rtol=1e-15)                # M_z = F_y * arm
    assert np.all(force[(t <= 2.0) | (t >= 3.0)] == 0.0)
    assert np.all(sign * force >= 0.0)
    np.testing.assert_allclose(np.trapezoid(force, t), sign * 750.0, rtol=1e-6)  # impulse = peak * T / 2


def test_the_mixed_distribution_is_its_table():
    """Every drawn episode's parameters lie in the ranges ``aarb scenarios`` prints, and every kind occurs."""
    from aarb_env.physics.scenarios import MIXED_KINDS, Uniform, make_scenario, mixed_table

    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(200):
        scenario = make_scenario("mixed", rng)
        kind = scenario.name.split("/")[1]
        seen.add(kind)
        part = {"gust": scenario.gust, "corner": scenario.curve}.get(kind, scenario.road)
        for name, parameter in MIXED_KINDS[kind].parameters.items():
            if isinstance(parameter, Uniform) and hasattr(part, name):
                assert parameter.low <= getattr(part, name) <= parameter.high, (kind, name)
    assert seen == set(MIXED_KINDS)
    table = mixed_table()
    assert "bump" in table and "uniform [0.02, 0.08] m" in table


@pytest.mark.integration
def test_aarb_scenarios_prints_every_scenario_and_the_mixed_table(capsys):
    from aarb_env.physics.scenarios import MIXED_KINDS, SCENARIOS
    from agents import cli

    assert cli.main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in SCENARIOS:
        assert f"\n{name} " in "\n" + out, name
    for _kind, spec in MIXED_KINDS.items():
        for parameter in spec.parameters.values():
            assert str(parameter) in out
    assert "Bank(slope=0.04" in out and "Crown(slope=0.02" in out


RANGES = {  # documented ranges: (field, low, high, low included); the high end is always included
    Bump: [("height_m", -0.2, 0.2, True), ("length_m", 0.0, 100.0, False), ("position_m", 0.0, 1e5, True)],
    DoubleBump: [("height_m", -0.2, 0.2, True), ("length_m", 0.0, 100.0, False),
                 ("first_position_m", 0.0, 1e5, True), ("spacing_m", 0.0, 1e5, False)],
    Bank: [("slope", 0.0, 0.3, True), ("start_m", 0.0, 1e5, True), ("transition_m", 0.0, 1e4, False)],
    Crown: [("slope", 0.0, 0.3, True), ("start_m", 0.0, 1e5, True), ("transition_m", 0.0, 1e4, False)],
    RoughRoad: [("length_m", 100.0, 1e5, True), ("coherence_length_m", 0.0, 1e3, False)],
    Gust: [("peak_force_n", 0.0, 1e5, True), ("start_s", 0.0, 1e5, True), ("duration_s", 0.0, 1e3, False),
           ("yaw_arm_m", -3.0, 3.0, True)],
}


@pytest.mark.parametrize("cls, field, low, high, low_included",
                         [(cls, *entry) for cls, entries in RANGES.items() for entry in entries])
def test_each_range_holds_at_its_ends(cls, field, low, high, low_included):
    """The ends of a field's range: the high end and an included low end are accepted; a value just beyond
    either end, or an excluded low end, raises naming the class, the field and the range."""
    step = 1e-9 * max(abs(low), abs(high), 1.0)
    bracket = "[" if low_included else "("
    message = rf"{cls.__name__}\.{field} = .* out of range; allowed \{bracket}{low}, {high}\]"
    assert getattr(cls(**{field: high}), field) == high
    for bad in (high + step, low - step) + (() if low_included else (low,)):
        with pytest.raises(ValueError, match=message):
            cls(**{field: bad})
    if low_included:
        assert getattr(cls(**{field: low}), field) == low
