"""Road profiles and side-wind gusts: the disturbances of the thesis's test scenarios.

A road profile is a pure function of travelled distance. ``profile(x_m, track_m)`` returns the road
heights [m] of the left and right wheel tracks (``track_m`` apart, symmetric about the car's
centreline) and their exact slopes dz/dx [m/m] (analytic derivatives, no finite differences), for a
whole episode at once. ``wheel_road`` turns them into heights [m] and road rates [m/s] per wheel.

Axes follow ISO 8855 (x forward, y left, z up); SI units throughout.

Scenarios (thesis = A. B. Birur Satish, "Steering Effects of Active Suspensions", Master's thesis
2019:98, Chalmers University of Technology):
  * ``Bump``, ``DoubleBump``: 5 cm road bumps at 100 km/h, under the right wheels (driver out of
    the loop) or right then left (driver in the loop), thesis 5.1, figs. 5.1-5.2 and 2.9.
  * ``Bank``: 50 m of straight road, then a 4 % banked road, thesis 5.2, fig. 5.20.
  * ``Crown``: a crowned road, named as a low-frequency disturbance in thesis 1.2 and 5.2.
  * ``RoughRoad``: random unevenness of the ISO 8608 classes A..H.
  * ``Gust``: a side-wind gust, named as a disturbance in thesis 1.2 (a function of time).
  * ``Sum``: a superposition, e.g. a bank on a rough road.
Cornering (thesis 5.3) needs no road: it is a steering input on a ``Flat`` road.
"""

from __future__ import annotations

import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from aarb_env.physics.units import GRAVITY_MPS2
from aarb_env.physics.vehicle import check_range

SIDES = ("left", "right")

# --- ISO 8608 (Mechanical vibration - Road surface profiles - Reporting of measured data) ----------
ISO8608_N0_CYCLES_PER_M = 0.1
"""Reference spatial frequency n0 [cycles/m] of the displacement PSD."""
ISO8608_BAND_CYCLES_PER_M = (0.011, 2.83)
"""Spatial-frequency range [cycles/m] of the classification (wavelengths 91 m down to 0.35 m)."""
ISO8608_WAVINESS = 2.0
"""Exponent w of the fitted PSD G_d(n) = G_d(n0) (n/n0)^-w [-]."""
ISO8608_GD_N0_M3 = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
"""G_d(n0) [m^3] per class: the geometric mean of each class, 16e-6 (A), 64e-6 (B), ... x4 per class."""


def iso8608_variance_m2(road_class: str, n_low, n_high):
    """Height variance [m^2] in the band [n_low, n_high] cycles/m: the integral of G_d (w = 2).

    Scalars or arrays of band edges."""
    return ISO8608_GD_N0_M3[road_class] * ISO8608_N0_CYCLES_PER_M**2 * (1.0 / n_low - 1.0 / n_high)


# --- validation ---------------------------------------------------------------------------------------

def _check_choice(owner: str, name: str, value, allowed: tuple) -> None:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{owner}.{name} = {value!r} is not allowed; allowed one of {list(allowed)}")


def _x(x_m) -> np.ndarray:
    return np.asarray(x_m, dtype=float)


# --- shapes -------------------------------------------------------------------------------------------

def _haversine_pulse(x: np.ndarray, start: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """(1 - cos)/2 pulse of unit height on [start, start + length], zero elsewhere, and its slope [1/m].

    C1 at both ends (height and slope vanish there); the peak is at start + length/2."""
    phase = 2.0 * np.pi * (x - start) / length
    inside = (x >= start) & (x <= start + length)
    height = np.where(inside, 0.5 * (1.0 - np.cos(phase)), 0.0)
    slope = np.where(inside, (np.pi / length) * np.sin(phase), 0.0)
    return height, slope


def _cosine_ramp(x: np.ndarray, start: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Ramp from 0 (x <= start) to 1 (x >= start + length) with a half-cosine, and its slope [1/m].

    C1: the slope is zero at both ends and at most pi/(2 length) in the middle."""
    u = np.clip((x - start) / length, 0.0, 1.0)
    inside = (x > start) & (x < start + length)
    value = 0.5 * (1.0 - np.cos(np.pi * u))
    slope = np.where(inside, (np.pi / (2.0 * length)) * np.sin(np.pi * u), 0.0)
    return value, slope


# --- deterministic profiles ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Flat:
    """A flat, level road (the cornering scenario, thesis 5.3)."""

    def profile(self, x_m: np.ndarray, track_m: float):
        """(z_left_m, z_right_m, dz_left_dx, dz_right_dx) at travelled distances x_m: all zero."""
        zero = np.zeros_like(_x(x_m))
        return zero, zero.copy(), zero.copy(), zero.copy()


@dataclass(frozen=True)
class Bump:
    """A (1 - cos) road bump under one side (or both) of the car; thesis 5.1, fig. 5.2 and 2.9.

    The thesis's bump is 0.05 m high, under the right wheels, taken at 100 km/h; its length is not
    given (the bumps are "sharp"): 1 m is an assumed value (36 ms at 100 km/h)."""

    height_m: float = 0.05
    """Peak height [m]; negative for a pothole."""
    length_m: float = 1.0
    """Length of the bump along the road [m]."""
    position_m: float = 30.0
    """Travelled distance [m] at which the bump starts; its peak is at position_m + length_m/2."""
    side: str = "right"
    """Wheel track that crosses it: "left", "right" or "both"."""

    def __post_init__(self) -> None:
        check_range("Bump", "height_m", self.height_m, -0.2, 0.2, low_open=False)
        check_range("Bump", "length_m", self.length_m, 0.0, 100.0)
        check_range("Bump", "position_m", self.position_m, 0.0, 1e5, low_open=False)
        _check_choice("Bump", "side", self.side, SIDES + ("both",))

    def profile(self, x_m: np.ndarray, track_m: float):
        """(z_left_m, z_right_m, dz_left_dx, dz_right_dx) at travelled distances x_m [m]."""
        shape, slope = _haversine_pulse(_x(x_m), self.position_m, self.length_m)
        z, dz = self.height_m * shape, self.height_m * slope
        zero = np.zeros_like(z)
        left = (z, dz) if self.side in ("left", "both") else (zero, zero)
        right = (z, dz) if self.side in ("right", "both") else (zero, zero)
        return left[0].copy(), right[0].copy(), left[1].copy(), right[1].copy()


@dataclass(frozen=True)
class DoubleBump:
    """Two one-sided bumps: first under ``first_side``, then ``spacing_m`` later under the other side.

    The driver-in-the-loop road of thesis 5.1 (fig. 5.1): right wheels first, then left, 0.05 m high,
    at 100 km/h. The spacing (30 m, about 1.1 s) and the bump length (1 m) are assumed values."""

    height_m: float = 0.05
    """Peak height of each bump [m]; negative for potholes."""
    length_m: float = 1.0
    """Length of each bump along the road [m]."""
    first_position_m: float = 30.0
    """Travelled distance [m] at which the first bump starts."""
    spacing_m: float = 30.0
    """Distance [m] from the start of the first bump to the start of the second."""
    first_side: str = "right"
    """Wheel track that crosses the first bump: "left" or "right"; the other crosses the second."""

    def __post_init__(self) -> None:
        check_range("DoubleBump", "height_m", self.height_m, -0.2, 0.2, low_open=False)
        check_range("DoubleBump", "length_m", self.length_m, 0.0, 100.0)
        check_range("DoubleBump", "first_position_m", self.first_position_m, 0.0, 1e5, low_open=False)
        check_range("DoubleBump", "spacing_m", self.spacing_m, 0.0, 1e5)
        _check_choice("DoubleBump", "first_side", self.first_side, SIDES)

    def bumps(self) -> tuple[Bump, Bump]:
        """The two single bumps."""
        second_side = "left" if self.first_side == "right" else "right"
        first = Bump(self.height_m, self.length_m, self.first_position_m, self.first_side)
        second = Bump(self.height_m, self.length_m, self.first_position_m + self.spacing_m, second_side)
        return first, second

    def profile(self, x_m: np.ndarray, track_m: float):
        """(z_left_m, z_right_m, dz_left_dx, dz_right_dx) at travelled distances x_m [m]."""
        return Sum(self.bumps()).profile(x_m, track_m)


class _CrossSlope:
    """A road whose cross slope dz/dy ramps from 0 to ``slope`` after ``start_m``, then stays.

    The road plane turns about the car's centreline: the high-side track rises by slope * track/2,
    the low side falls by as much ("one side of the car is in bump whereas the other side is in
    rebound", thesis 5.2). The ramp is a half cosine over ``transition_m`` (C1: no jump in road rate).
    """

    slope: float
    start_m: float
    transition_m: float
    high_side: str

    def _validate(self) -> None:
        owner = type(self).__name__
        check_range(owner, "slope", self.slope, 0.0, 0.3, low_open=False)
        check_range(owner, "start_m", self.start_m, 0.0, 1e5, low_open=False)
        check_range(owner, "transition_m", self.transition_m, 0.0, 1e4)
        _check_choice(owner, "high_side", self.high_side, SIDES)

    def cross_slope(self, x_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed cross slope s = (z_left - z_right)/track [-] (positive: left high) and ds/dx [1/m]."""
        ramp, ramp_slope = _cosine_ramp(_x(x_m), self.start_m, self.transition_m)
        sign = 1.0 if self.high_side == "left" else -1.0
        return sign * self.slope * ramp, sign * self.slope * ramp_slope

    def profile(self, x_m: np.ndarray, track_m: float):
        """(z_left_m, z_right_m, dz_left_dx, dz_right_dx) at travelled distances x_m [m]."""
        s, ds = self.cross_slope(x_m)
        half = 0.5 * track_m
        return half * s, -half * s, half * ds, -half * ds


@dataclass(frozen=True)
class Bank(_CrossSlope):
    """A banked road: straight and level for ``start_m``, then a constant cross slope; thesis 5.2.

    The thesis's road (fig. 5.20): 50 m straight, then a 4 % slope, at 100 km/h. It gives no
    transition length; 20 m (0.7 s at 100 km/h) is an assumed value."""

    slope: float = 0.04
    """Magnitude of the final cross slope |dz/dy| [-] (0.04 = 4 %)."""
    start_m: float = 50.0
    """Travelled distance [m] of level road before the ramp starts."""
    transition_m: float = 20.0
    """Length [m] over which the cross slope ramps up (half-cosine, C1)."""
    high_side: str = "left"
    """Side of the road that is higher: "left" or "right"."""

    def __post_init__(self) -> None:
        self._validate()


@dataclass(frozen=True)
class Crown(_CrossSlope):
    """A crowned road, thesis 1.2 ("road crowns" cause lateral drift) and 5.2.

    The road is highest at its centre and falls to both edges; a car in right-hand traffic drives on
    the right half, so it sees a constant cross slope falling to the right: the left side is high.
    The same mechanics as ``Bank``; the 2 % slope is a typical road-design value (assumed; the
    thesis gives none), reached after a 20 m ramp from level road that starts 20 m after the start."""

    slope: float = 0.02
    """Magnitude of the cross slope |dz/dy| [-] (0.02 = 2 %)."""
    start_m: float = 20.0
    """Travelled distance [m] of level road before the ramp starts."""
    transition_m: float = 20.0
    """Length [m] over which the cross slope ramps up (half-cosine, C1)."""
    high_side: str = "left"
    """Side of the road that is higher: "left" (right-hand traffic) or "right"."""

    def __post_init__(self) -> None:
        self._validate()


# --- ISO 8608 random road -----------------------------------------------------------------------------

@dataclass(frozen=True)
class RoughRoad:
    """Random road unevenness of an ISO 8608 class, on both wheel tracks, correlated between them.

    Each track is a sum of cosines (the usual spectral representation of an ISO 8608 PSD), at the
    harmonics n_k = k / length_m [cycles/m] inside the ISO band 0.011..2.83 cycles/m. Harmonic k
    carries the variance of its band [n_k - dn/2, n_k + dn/2] (clipped to the ISO band) under
    G_d(n) = G_d(n0) (n/n0)^-2, so the variance over one period is exactly the ISO integral. The road
    repeats every length_m metres.

    Left/right correlation: each right-track harmonic is the left one (same amplitude, so both tracks
    have the ISO PSD) shifted in phase by +-arccos(coh(n)), with a random sign. So the co-spectrum of
    the two tracks is exactly coh(n) G_d(n) (the variance of z_left - z_right, which excites roll, is
    sum 2 G_d dn (1 - coh)), and the quadrature spectrum averages to zero over neighbouring harmonics.
    The coherence (ordinary, not squared) is the exponential model in the wavenumber-track product,

        coh(n) = exp(-a kappa B),  kappa = 2 pi n [rad/m], B = track_m,  a = 1 / (2 pi n0 L_c),

    i.e. coh = exp(-(n / n0) B / L_c): L_c = ``coherence_length_m`` is the lateral distance over which
    the 10 m (n0) waves lose coherence to 1/e, and shorter waves decorrelate proportionally faster
    (coherence a function of kappa B only, as on an isotropic surface). The exponential model is one of
    the analytical models fitted to 3492 measured road records in "Model of coherence function of road
    unevenness in parallel tracks for vehicle simulation"; that study finds the 4-parameter
    Ammon-Bormann model fits better; we keep the one-parameter model for simplicity. Liu et al.,
    "Construction of road roughness in left and right wheel paths based on PSD and coherence
    function", Mech. Syst. Signal Process. 2015 (doi:10.1016/j.ymssp.2015.01.034), build the tracks
    from a common and an independent part; the phase shift used here gives the same co-spectrum but
    keeps both tracks' amplitudes, hence their PSDs, exact. The default L_c = 5 m is an assumed value:
    over a 1.7 m track coh = 0.71 at 10 m wavelength, 0.51 at 5 m, 0.18 at 2 m, 0.03 at 1 m; more
    coherent than the isotropic model (Kamash & Robson, "The application of isotropy in road surface
    modelling", J. Sound Vib. 1978), whose coherence for w = 2 is kappa B K1(kappa B): 0.57 at 10 m.

    Random phases come from ``np.random.default_rng(seed)`` (never the global RNG): a seed gives the
    same harmonics bit for bit, hence bit-identical heights for identical inputs (on one numpy/BLAS
    build). Heights are interpolated from an exact fine grid (``profile``). The road is rough everywhere, also
    before x = 0: its heights at the start are not zero.
    """

    road_class: str = "C"
    """ISO 8608 class, "A" (very good) .. "H" (very poor)."""
    seed: int = 0
    """Seed of the random phases (np.random.default_rng)."""
    length_m: float = 2000.0
    """Period of the road [m]: harmonic spacing dn = 1/length_m; it should exceed the episode's distance."""
    coherence_length_m: float = 5.0
    """Lateral coherence length L_c [m] of the 10 m waves; see the class docstring."""

    def __post_init__(self) -> None:
        _check_choice("RoughRoad", "road_class", self.road_class, tuple(ISO8608_GD_N0_M3))
        if not isinstance(self.seed, numbers.Integral) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"RoughRoad.seed = {self.seed!r} is out of range; allowed integers [0, inf)")
        check_range("RoughRoad", "length_m", self.length_m, 100.0, 1e5, low_open=False)
        check_range("RoughRoad", "coherence_length_m", self.coherence_length_m, 0.0, 1e3)

    def coherence(self, n_cycles_per_m: np.ndarray, track_m: float) -> np.ndarray:
        """Left/right coherence [-] at spatial frequencies n [cycles/m] for tracks track_m apart."""
        n = np.asarray(n_cycles_per_m, dtype=float)
        return np.exp(-(n / ISO8608_N0_CYCLES_PER_M) * track_m / self.coherence_length_m)

    def components(self, track_m: float) -> tuple[int, float, np.ndarray, np.ndarray, np.ndarray]:
        """(k_first, dn [cycles/m], amplitude_m, phase_left_rad, phase_right_rad) of the harmonics:

        z_side(x) = sum_k amplitude_m[k] cos(2 pi (k_first + k) dn x + phase_side_rad[k])."""
        dn = 1.0 / self.length_m
        n_low, n_high = ISO8608_BAND_CYCLES_PER_M
        k = np.arange(math.floor(n_low / dn - 0.5) + 1, math.ceil(n_high / dn + 0.5))
        band_low = np.maximum((k - 0.5) * dn, n_low)
        band_high = np.minimum((k + 0.5) * dn, n_high)
        keep = band_high > band_low
        k, band_low, band_high = k[keep], band_low[keep], band_high[keep]
        amplitude = np.sqrt(2.0 * iso8608_variance_m2(self.road_class, band_low, band_high))
        rng = np.random.default_rng(self.seed)
        phase_left = rng.uniform(0.0, 2.0 * np.pi, k.size)
        shift_sign = np.where(rng.random(k.size) < 0.5, -1.0, 1.0)
        phase_right = phase_left + shift_sign * np.arccos(self.coherence(k * dn, track_m))
        return int(k[0]), dn, amplitude, phase_left, phase_right

    def profile(self, x_m: np.ndarray, track_m: float):
        """(z_left_m, z_right_m, dz_left_dx, dz_right_dx) at travelled distances x_m [m].

        Cubic Hermite interpolation of the exact heights and slopes on a fine periodic grid (see
        ``_rough_grid``): exact at the grid nodes, within about 1e-5 of the height's and 1e-3 of the
        slope's standard deviation between them, and 20-50 times faster than the sum of cosines."""
        x = _x(x_m)
        grid, dx = _rough_grid(self, float(track_m))
        u = np.mod(x.reshape(-1), self.length_m) / dx
        j = np.minimum(np.floor(u).astype(np.int64), grid.shape[0] - 1)
        t = (u - j)[:, None]
        lo, hi = grid[j], grid[(j + 1) % grid.shape[0]]  # (n, 4): z_left, z_right, s_left, s_right
        z0, z1, s0, s1 = lo[:, :2], hi[:, :2], lo[:, 2:] * dx, hi[:, 2:] * dx
        t2, t3 = t * t, t * t * t
        z = (2 * t3 - 3 * t2 + 1) * z0 + (t3 - 2 * t2 + t) * s0 + (-2 * t3 + 3 * t2) * z1 + (t3 - t2) * s1
        dz = ((6 * t2 - 6 * t) * z0 + (3 * t2 - 4 * t + 1) * s0 + (-6 * t2 + 6 * t) * z1 + (3 * t2 - 2 * t) * s1) / dx
        return tuple(a.reshape(x.shape) for a in (z[:, 0], z[:, 1], dz[:, 0], dz[:, 1]))


@functools.lru_cache(maxsize=64)
def _rough_grid(road: RoughRoad, track_m: float) -> tuple[np.ndarray, float]:
    """Exact heights and slopes of both tracks on M equispaced points over one period, by inverse FFT:
    the harmonics sit at n_k = k / length_m, so z(j L/M) = Re(M ifft(c)[j]). M is a power of two with at
    least 32 points per shortest wavelength (0.35 m). Cached per road and track."""
    k_first, dn, amplitude, phase_left, phase_right = road.components(track_m)
    k = k_first + np.arange(amplitude.size)
    size = 2 ** int(math.ceil(math.log2(32 * (k[-1] + 1))))
    omega = 2.0 * np.pi * dn * k
    grid = np.empty((size, 4))
    for column, (phase, derivative) in enumerate(((phase_left, False), (phase_right, False),
                                                  (phase_left, True), (phase_right, True))):
        spectrum = np.zeros(size, dtype=complex)
        coefficient = amplitude * np.exp(1j * phase)
        spectrum[k] = 1j * omega * coefficient if derivative else coefficient
        grid[:, column] = (size * np.fft.ifft(spectrum)).real
    return grid, road.length_m / size


# --- superposition ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Sum:
    """The superposition of road profiles (heights and slopes add), e.g. a bank on a rough road."""

    parts: tuple
    """The profiles to add; a list is accepted and stored as a tuple."""

    def __post_init__(self) -> None:
        if isinstance(self.parts, list):
            object.__setattr__(self, "parts", tuple(self.parts))
        if not isinstance(self.parts, tuple) or not self.parts or not all(
                callable(getattr(p, "profile", None)) for p in self.parts):
            raise ValueError(f"Sum.parts = {self.parts!r} is not allowed; allowed a non-empty tuple of profiles")

    def profile(self, x_m: np.ndarray, track_m: float):
        """(z_left_m, z_right_m, dz_left_dx, dz_right_dx) at travelled distances x_m [m]."""
        total = [np.zeros_like(_x(x_m)) for _ in range(4)]
        for part in self.parts:
            for acc, term in zip(total, part.profile(x_m, track_m)):
                acc += term
        return tuple(total)


PROFILES: dict[str, type] = {
    "flat": Flat, "bump": Bump, "double_bump": DoubleBump, "bank": Bank, "crown": Crown,
    "rough_road": RoughRoad,
}


def make_profile(name: str, **params):
    """The named profile of ``PROFILES`` built with the given fields."""
    if name not in PROFILES:
        raise ValueError(f"unknown road profile {name!r}; known: {list(PROFILES)}")
    return PROFILES[name](**params)


# --- what the car sees --------------------------------------------------------------------------------

def wheel_road(profile, x_front_m: np.ndarray, speed_mps, wheelbase_m: float, track_m: float):
    """Road height [m] and road rate [m/s] under each wheel, shape (n, 4), wheel order (fl, fr, rl, rr).

    x_front_m (shape (n,)) is the front axle's travelled distance [m]; the rear wheels see the road at
    x_front_m - wheelbase_m (what the front wheels saw one wheelbase earlier). The road rate is
    dz/dx * speed (exact), speed_mps [m/s] a scalar or shape (n,)."""
    x = _x(x_front_m)
    if x.ndim != 1:
        raise ValueError(f"x_front_m must have shape (n,), got {x.shape}")
    check_range("wheel_road", "wheelbase_m", wheelbase_m, 0.0, 10.0)
    check_range("wheel_road", "track_m", track_m, 0.0, 5.0)
    speed = np.asarray(speed_mps, dtype=float)
    if speed.ndim > 1 or (speed.ndim == 1 and speed.shape != x.shape) or not np.all(np.isfinite(speed)) \
            or np.any(speed < 0.0):
        raise ValueError(f"speed_mps must be finite, >= 0, a scalar or shape {x.shape}")
    n = x.size
    z_left, z_right, s_left, s_right = profile.profile(np.concatenate([x, x - wheelbase_m]), track_m)
    heights = np.stack([z_left[:n], z_right[:n], z_left[n:], z_right[n:]], axis=1)
    slopes = np.stack([s_left[:n], s_right[:n], s_left[n:], s_right[n:]], axis=1)
    rates = slopes * (speed[:, None] if speed.ndim == 1 else speed)
    return heights, rates


def lateral_gravity(heights_m: np.ndarray, track_m: float, g: float = GRAVITY_MPS2) -> np.ndarray:
    """Gravity's component along the car's +y axis [m/s^2], shape (n,), from the road's cross slope.

    s = mean over both axles of (z_left - z_right)/track [-], heights_m shape (n, 4) in the order
    (fl, fr, rl, rr); the road plane is tilted by atan(s) about x, so g_y = -g s / sqrt(1 + s^2).
    A left-high bank pushes the car to the right (negative)."""
    h = np.asarray(heights_m, dtype=float)
    s = ((h[..., 0] - h[..., 1]) + (h[..., 2] - h[..., 3])) / (2.0 * track_m)
    return -g * s / np.sqrt(1.0 + s * s)


def preview(profile, x_front_m, distances_m: np.ndarray, track_m: float) -> np.ndarray:
    """Road height [m] ahead of the front axle, per side: shape (..., 2, len(distances_m)).

    Index -2 is (left, right); the heights are at x_front_m + distances_m [m]; x_front_m a scalar
    (result (2, m)) or an array of shape (...)."""
    d = _x(distances_m)
    if d.ndim != 1:
        raise ValueError(f"distances_m must have shape (m,), got {d.shape}")
    x = _x(x_front_m)[..., None] + d
    z_left, z_right = profile.profile(x, track_m)[:2]
    return np.stack([z_left, z_right], axis=-2)


# --- side wind ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Gust:
    """A side-wind gust, thesis 1.2 ("heavy wind gusts" cause lateral drift): a function of time.

    A smooth (1 - cos) pulse of lateral force F_y [N] (positive pushes to +y, i.e. left) acting at
    a centre of pressure yaw_arm_m ahead of the CoG, so the yaw moment is M_z = F_y * yaw_arm_m [N m].
    The thesis gives no magnitude: the 1500 N peak and 0.3 m arm are assumed values for a strong gust
    on a car of this size (a centre of pressure ahead of the CoG turns the car away from the wind)."""

    peak_force_n: float = 1500.0
    """Peak lateral force magnitude [N]."""
    start_s: float = 2.0
    """Time at which the gust starts [s]."""
    duration_s: float = 1.0
    """Duration of the pulse [s]; the peak is at start_s + duration_s/2."""
    yaw_arm_m: float = 0.3
    """Distance of the centre of pressure ahead of the CoG [m]; negative: behind it."""
    direction: str = "left"
    """Direction the gust pushes the car: "left" (+y) or "right"."""

    def __post_init__(self) -> None:
        check_range("Gust", "peak_force_n", self.peak_force_n, 0.0, 1e5, low_open=False)
        check_range("Gust", "start_s", self.start_s, 0.0, 1e5, low_open=False)
        check_range("Gust", "duration_s", self.duration_s, 0.0, 1e3)
        check_range("Gust", "yaw_arm_m", self.yaw_arm_m, -3.0, 3.0, low_open=False)
        _check_choice("Gust", "direction", self.direction, SIDES)

    def forces(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lateral_force_n [N], yaw_moment_nm [N m]) at times t_s [s], same shape as t_s."""
        shape, _ = _haversine_pulse(_x(t_s), self.start_s, self.duration_s)
        sign = 1.0 if self.direction == "left" else -1.0
        force = sign * self.peak_force_n * shape
        return force, force * self.yaw_arm_m
