"""The picture for ``render_mode="rgb_array"``: one frame a vehicle-dynamics engineer reads at a glance.

``FrameRenderer(track_m, ...).draw(frame)`` returns an RGB uint8 array (height_px, width_px, 3). The frame
holds the episode so far (``SERIES_KEYS``, oldest first, SI units, ISO 8855) and the current scalars
(``SCALAR_KEYS``, ``TEXT_KEYS``). Angles arrive in radians and are converted to degrees for display only.

Layout, left to right, under a header with scenario / driver / fidelity, time and speed:

1. **Rear view** - the car seen from behind (its left on the viewer's left) on the road line through the
   two front contact points at +-track/2. Road heights and the roll angle are drawn exaggerated by
   ``exaggeration`` (x5 by default, stated on the frame; the drawing is clipped at 0.6 m and 30 deg, the
   numbers never are). The body rotates about a roll centre above the middle of the road: positive roll
   lowers the right side (clockwise on screen); a dashed outline marks zero roll. The curved arrow is the
   bar torque: a positive ``T_arb`` puts a body roll moment that pushes the *left* side down
   (``aarb_env.physics.plant``), counter-clockwise on screen; its length is ``|T_arb| / max_roll_torque_nm`` of
   the pale full-scale arc. Above: roll [deg], T_arb [N m] and the road heights [mm] in numbers.
2. **Top view** - the path over the last ``history_s``: distance travelled (speed x time) relative to the
   car going up, lateral deviation across, mirrored so that +y (left) is on the viewer's left as in the
   rear view; lane edges at +-``lane_half_width_m``; the car drawn at its true width (the track) and
   rotated by its heading on the same stretched scale as the path, so the angle between car and path is
   the sideslip. Above: deviation, heading and steering-wheel angle in numbers.
3. **Strip charts** against time relative to now over the last ``history_s``: roll [deg]; yaw rate and
   its reference [deg/s]; roll torque [N m] with the +-``max_roll_torque_nm`` limit lines. Each y axis is
   symmetric about zero, its half-span the first step of (1, 1.5, 2, 2.5, 3, 4, 5, 6, 8) x 10^k above
   1.15 x the peak inside the window, with a minimum (0.5 deg, 1 deg/s, 5 % of the torque limit) so a
   zero signal gets a sensible axis. The torque axis shows the limits once the data come near them.

Speed: a ``matplotlib.figure.Figure`` on a ``FigureCanvasAgg`` is built once (no pyplot). What changes
every frame is an *animated* artist whose data are updated; everything else (axes, ticks, labels, lane
and limit lines, legend) is drawn once into a cached background. A frame restores the background and
draws only the animated artists (blitting); the whole figure is redrawn only when a quantised axis limit
or the header changes. Text rasterisation is most of the remaining per-frame time. A frame is a pure
function of its data: the same frame gives the same pixels whatever was drawn before.
"""

from __future__ import annotations

import math
from numbers import Integral

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from matplotlib.transforms import Affine2D

from aarb_env.physics.vehicle import check_range

__all__ = ["FrameRenderer", "SERIES_KEYS", "SCALAR_KEYS", "TEXT_KEYS", "BODY_RGB", "WHEEL_RGB", "TORQUE_RGB"]

SERIES_KEYS = ("time_s", "roll_rad", "yaw_rate_radps", "yaw_rate_ref_radps", "roll_torque_nm",
               "lateral_deviation_m", "heading_rad", "steering_wheel_angle_rad")
"""Per-step histories in a frame (1-D, same length, oldest first)."""
SCALAR_KEYS = ("road_left_m", "road_right_m", "speed_mps")
"""Scalars in a frame (a history array is accepted too: its last value is used; for the speed, the
distance is its integral over time)."""
TEXT_KEYS = ("scenario", "driver", "fidelity")

BODY_RGB = (70, 114, 176)
"""Fill colour of the car body (rear view) and of the car in the top view, as uint8 RGB."""
WHEEL_RGB = (38, 38, 42)
"""Fill colour of the tyres (rear view), as uint8 RGB."""
TORQUE_RGB = (192, 57, 43)
"""Colour of the roll-torque arrow, values and chart, as uint8 RGB."""


def _hex(rgb: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*rgb)


INK = "#222222"
MUTED = "#6b6b6b"
GRID = "#e3e3e3"
ROAD = "#55595f"
GROUND = "#d9d6cf"
TORQUE = _hex(TORQUE_RGB)
ROLL = "#1f4e8c"
YAW = "#2e8b57"
REF = "#444444"
LANE = "#8a8a8a"

# Body silhouette seen from behind, in units of the half track (x) and metres above the road (z).
_BODY = np.array([(-0.98, 0.30), (0.98, 0.30), (1.06, 0.42), (1.06, 0.86), (0.95, 0.96), (0.72, 1.40),
                  (-0.72, 1.40), (-0.95, 0.96), (-1.06, 0.86), (-1.06, 0.42)])
_WINDOW = np.array([(-0.80, 1.00), (0.80, 1.00), (0.64, 1.33), (-0.64, 1.33)])
_LIGHT = np.array([(0.74, 0.70), (1.00, 0.70), (1.00, 0.80), (0.74, 0.80)])
_ROLL_CENTRE_M = 0.45  # roll centre above the middle of the road [m] (drawing only)
_TYRE_RADIUS_M = 0.32
_TYRE_WIDTH_M = 0.225
_ARC_RADIUS_M = 1.28  # torque arrow around the roll centre [m]
_ARC_MAX_DEG = 80.0  # arc length at |T_arb| = max_roll_torque_nm
_ROAD_SHOWN_M = 0.6  # drawn road heights are clipped to this after exaggeration (the numbers are not)
_ROLL_SHOWN_DEG = 30.0  # and so is the drawn roll angle
_LADDER = (1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)


def _nice_ceil(x: float) -> float:
    """The smallest value of the ladder (1, 1.5, 2, 2.5, 3, 4, 5, 6, 8) x 10^k that is >= x (x > 0)."""
    exponent = math.floor(math.log10(x))
    for mantissa in _LADDER:
        value = mantissa * 10.0**exponent
        if value >= x * (1.0 - 1e-12):
            return value
    return 10.0 ** (exponent + 1)  # pragma: no cover - the ladder ends at 10


def _peak(values: np.ndarray) -> float:
    """max |finite value|, 0 for none (no warnings on empty or all-NaN input)."""
    finite = values[np.isfinite(values)]
    return float(np.max(np.abs(finite))) if finite.size else 0.0


def _symmetric_limit(peak: float, minimum: float) -> float:
    """Half-span of a symmetric axis: ladder value above 1.15 x peak, at least ``minimum``."""
    return _nice_ceil(max(1.15 * peak, minimum))


def _signed(value: float, fmt: str) -> str:
    """Format with an explicit sign and a true minus sign; a value that rounds to zero shows as +0."""
    if not math.isfinite(value):
        return "n/a"
    text = format(value, "+" + fmt)
    if float(text) == 0.0:
        text = format(0.0, "+" + fmt)
    return text.replace("-", "\u2212")


def _short(value, limit: int = 28) -> str:
    text = str(value)
    return text if len(text) <= limit else text[: limit - 1] + "\u2026"


def _last(value) -> float:
    array = np.asarray(value, dtype=float)
    return float(array.reshape(-1)[-1]) if array.size else float("nan")


class FrameRenderer:
    """Draws frames (dicts of histories and scalars, SI units, ISO 8855) into RGB uint8 arrays.

    ``track_m``: track width [m] (draws the wheels at +-track/2); ``width_px``, ``height_px``: frame
    size; ``history_s``: time window of the top view and strip charts [s]; ``max_roll_torque_nm``: the
    actuator limit, drawn in the torque chart and scaling the torque arrow; ``lane_half_width_m``: lane
    edges in the top view; ``exaggeration``: visual factor on road heights and the roll angle in the
    rear view (keyword only).
    """

    def __init__(self, track_m: float, width_px: int = 960, height_px: int = 540, history_s: float = 5.0,
                 max_roll_torque_nm: float = 2000.0, lane_half_width_m: float = 1.5, *,
                 exaggeration: float = 5.0):
        for name, value, low, high in (("width_px", width_px, 320, 7680), ("height_px", height_px, 180, 4320)):
            if isinstance(value, bool) or not isinstance(value, Integral) or not low <= value <= high:
                raise ValueError(f"FrameRenderer.{name} = {value!r} is out of range; "
                                 f"allowed integers in [{low}, {high}]")
        for name, value, low, high in (("track_m", track_m, 0.5, 3.0), ("history_s", history_s, 0.0, 3600.0),
                                       ("max_roll_torque_nm", max_roll_torque_nm, 0.0, 1e6),
                                       ("lane_half_width_m", lane_half_width_m, 0.0, 20.0),
                                       ("exaggeration", exaggeration, 0.0, 100.0)):
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"FrameRenderer.{name} = {value!r} is not a number; "
                                 f"allowed ({low}, {high}]") from None
            check_range("FrameRenderer", name, number, low, high)  # the track: as VehicleParams.track_m
        self.track_m = float(track_m)
        self.width_px, self.height_px = int(width_px), int(height_px)
        self.history_s = float(history_s)
        self.max_roll_torque_nm = float(max_roll_torque_nm)
        self.lane_half_width_m = float(lane_half_width_m)
        self.exaggeration = float(exaggeration)
        self._layout_key = None
        self._background = None
        self._build()

    @property
    def figure(self) -> Figure:
        """The matplotlib figure behind the frames (for inspection; draw frames with ``draw``)."""
        return self._fig

    # --- construction (once) -----------------------------------------------------------------------

    def _build(self) -> None:
        # Fonts scale with the smaller of the two size ratios to the default 960 x 540 frame.
        dpi = 100.0 * min(self.width_px / 960.0, self.height_px / 540.0)
        fig = Figure(figsize=(self.width_px / dpi, self.height_px / dpi), dpi=dpi, facecolor="white")
        self._canvas = FigureCanvasAgg(fig)
        self._fig = fig
        self._animated: list = []
        base = 8.0
        self._fs = {"tick": base - 0.5, "label": base, "title": base + 1.0, "header": base + 2.5,
                    "small": base - 1.0}
        fs = self._fs
        self._header = fig.text(0.012, 0.955, "", ha="left", va="center", fontsize=fs["header"],
                                fontweight="bold", color=INK)
        self._clock = self._text(fig, 0.988, 0.955, ha="right", va="center", fontsize=fs["title"], color=INK)
        rear = (0.012, 0.105, 0.300, 0.645)
        top = (0.400, 0.115, 0.170, 0.635)
        strips = (0.640, 0.115, 0.345, 0.765)
        for x, title in ((rear[0], "Rear view (from behind)"), (top[0], f"Top view, last {self.history_s:g} s"),
                         (strips[0], f"Signals, last {self.history_s:g} s")):
            fig.text(x, 0.893, title, ha="left", va="bottom", fontsize=fs["title"], color=INK, fontweight="bold")
        self._build_rear(fig.add_axes(rear))
        self._build_top(fig.add_axes(top))
        gap = 0.028
        h = (strips[3] - 2 * gap) / 3
        self._build_strips([fig.add_axes((strips[0], strips[1] + (2 - i) * (h + gap), strips[2], h))
                            for i in range(3)])
        self._animated.sort(key=lambda a: a.get_zorder())  # stable: creation order within a zorder

    def _anim(self, artist):
        artist.set_animated(True)
        self._animated.append(artist)
        return artist

    def _text(self, where, x, y, **kwargs):
        """An animated text (its string is set every frame); ``where`` is the figure or an axes."""
        kwargs.setdefault("zorder", 10)
        if where is not self._fig:
            kwargs.setdefault("transform", where.transAxes)
        return self._anim(where.text(x, y, "", **kwargs))

    def _info_rows(self, x_label, x_value, rows, x_note=None):
        """Static labels and animated values (right-aligned at x_value) above a panel, in figure coords."""
        fig, fs = self._fig, self._fs
        values, notes = [], []
        for i, (label, colour) in enumerate(rows):
            y = 0.862 - i * 0.040
            fig.text(x_label, y, label, ha="left", va="center", fontsize=fs["label"], color=INK)
            values.append(self._text(fig, x_value, y, ha="right", va="center", fontsize=fs["label"],
                                     color=colour, fontweight="bold"))
            if x_note is not None:
                notes.append(self._text(fig, x_note, y, ha="left", va="center", fontsize=fs["small"], color=MUTED))
        return values, notes

    def _build_rear(self, ax) -> None:
        self._rear = ax
        fs = self._fs
        ax.set_axis_off()
        half = self.track_m / 2
        # Equal aspect by construction: the y span follows the axes' pixel aspect.
        x_half = max(1.22, 0.72 * self.track_m)
        box = ax.get_position()
        ratio = (box.height * self.height_px) / (box.width * self.width_px)
        y_low = -0.78
        ax.set_xlim(-x_half, x_half)
        ax.set_ylim(y_low, y_low + 2 * x_half * ratio)
        ax.set_autoscale_on(False)
        self._rear_x_half = x_half

        (self._roll_value, self._torque_value, self._road_value), (self._roll_note, self._torque_note, _) = \
            self._info_rows(0.012, 0.252, (("roll \u03c6", ROLL), ("bar torque T$_{arb}$", TORQUE),
                                           ("road left / right", INK)), x_note=0.259)
        self._ground = self._anim(ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, facecolor=GROUND,
                                                       edgecolor="none", zorder=1)))
        self._road_line = self._anim(ax.add_line(Line2D([], [], color=ROAD, lw=2.2, zorder=2,
                                                        solid_capstyle="butt")))
        self._tyres = [self._anim(ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, facecolor=_hex(WHEEL_RGB),
                                                       edgecolor="none", zorder=3))) for _ in range(2)]
        self._body_tf = Affine2D()
        self._ghost_tf = Affine2D()
        scale = np.array([half, 1.0])
        body_tf = self._body_tf + ax.transData
        for verts, colour, z in ((_BODY, _hex(BODY_RGB), 4), (_WINDOW, "#1f2d3d", 5),
                                 (_LIGHT, "#d9443a", 5), (_LIGHT * [-1, 1], "#d9443a", 5)):
            patch = Polygon(verts * scale, closed=True, facecolor=colour, edgecolor="none", zorder=z)
            patch.set_transform(body_tf)
            self._anim(ax.add_patch(patch))
        ghost = Polygon(_BODY * scale, closed=True, fill=False, edgecolor="#333333", lw=0.9, ls=(0, (3, 2)),
                        zorder=6)
        ghost.set_transform(self._ghost_tf + ax.transData)
        self._anim(ax.add_patch(ghost))
        self._arc_range = self._anim(ax.add_line(Line2D([], [], color="#e6c3bf", lw=2.4, zorder=6.5,
                                                        solid_capstyle="round")))
        self._arc = self._anim(ax.add_line(Line2D([], [], color=TORQUE, lw=2.4, zorder=7,
                                                  solid_capstyle="round")))
        self._arc_head = self._anim(ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, facecolor=TORQUE,
                                                         edgecolor="none", zorder=7)))
        fig = self._fig
        fig.text(0.012, 0.072, "\u2190 car's left", ha="left", va="center", fontsize=fs["small"], color=MUTED)
        fig.text(0.312, 0.072, "car's right \u2192", ha="right", va="center", fontsize=fs["small"], color=MUTED)
        fig.text(0.012, 0.035, f"road heights and roll drawn \u00d7{self.exaggeration:g} (visual only); "
                 "dashed: zero roll; arrow: bar torque", ha="left", va="center", fontsize=fs["small"], color=MUTED)

    def _build_top(self, ax) -> None:
        self._top = ax
        fs = self._fs
        box = ax.get_position()
        (self._dev_value, self._heading_value, self._steer_value), _ = self._info_rows(
            box.x0, box.x1, (("lateral dev. y", INK), ("heading \u03c8", INK), ("steering wheel", INK)))
        ax.set_xlabel("lateral deviation y [m], + left", fontsize=fs["label"], color=INK, labelpad=2)
        ax.set_ylabel("distance travelled, relative to the car [m]", fontsize=fs["label"], color=INK, labelpad=2)
        ax.tick_params(labelsize=fs["tick"], length=2.5, pad=1.5)
        ax.set_facecolor("#f4f3ef")
        ax.set_autoscale_on(False)
        for side in (-1, 1):
            ax.axvline(side * self.lane_half_width_m, color=LANE, lw=1.6, zorder=1)
        ax.axvline(0.0, color=LANE, lw=0.9, ls=(0, (6, 5)), zorder=1)
        ax.axhline(0.0, color="#cfcfcf", lw=0.8, zorder=0)
        self._path = self._anim(ax.add_line(Line2D([], [], color=INK, lw=1.4, zorder=3)))
        self._car = self._anim(ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, facecolor=_hex(BODY_RGB),
                                                    edgecolor="#1d3557", lw=0.7, zorder=4)))

    def _build_strips(self, axes) -> None:
        self._strips = axes
        fs = self._fs
        labels = ("roll \u03c6 [deg]", "yaw rate [deg/s]", "roll torque T$_{arb}$ [N m]")
        for i, (ax, label) in enumerate(zip(axes, labels)):
            ax.set_xlim(-self.history_s, 0.0)
            ax.set_autoscale_on(False)
            ax.set_ylabel(label, fontsize=fs["label"], color=INK, labelpad=2)
            ax.tick_params(labelsize=fs["tick"], length=2.5, pad=1.5)
            ax.grid(True, color=GRID, lw=0.6)
            ax.axhline(0.0, color="#9a9a9a", lw=0.7, zorder=1)
            if i < 2:
                ax.tick_params(labelbottom=False)
        axes[-1].set_xlabel("time relative to now [s]", fontsize=fs["label"], color=INK, labelpad=2)
        self._roll_line = self._anim(axes[0].add_line(Line2D([], [], color=ROLL, lw=1.4, zorder=3)))
        self._yaw_ref_line = self._anim(axes[1].add_line(Line2D([], [], color=REF, lw=1.1, ls=(0, (4, 2)),
                                                                zorder=3, label="reference")))
        self._yaw_line = self._anim(axes[1].add_line(Line2D([], [], color=YAW, lw=1.4, zorder=4,
                                                            label="yaw rate")))
        self._torque_line = self._anim(axes[2].add_line(Line2D([], [], color=TORQUE, lw=1.4, zorder=3)))
        self._dots = [self._anim(ax.add_line(Line2D([], [], ls="none", marker="o", ms=3.4, color=c, zorder=5,
                                                    clip_on=False)))
                      for ax, c in zip(axes, (ROLL, YAW, TORQUE))]
        # Legend and limit note sit in the gaps above their charts, where no data line can cover them.
        axes[1].legend(handles=[self._yaw_line, self._yaw_ref_line], loc="lower right", bbox_to_anchor=(1.0, 1.0),
                       ncol=2, frameon=False, fontsize=fs["small"], handlelength=1.8, borderaxespad=0.0,
                       borderpad=0.1, columnspacing=1.0, handletextpad=0.5)
        for side in (-1, 1):
            axes[2].axhline(side * self.max_roll_torque_nm, color=TORQUE, lw=0.9, ls=(0, (5, 3)), alpha=0.8,
                            zorder=2)
        self._limit_note = axes[2].text(1.0, 1.02, "", transform=axes[2].transAxes, ha="right", va="bottom",
                                        fontsize=fs["small"], color=TORQUE)

    # --- per frame ---------------------------------------------------------------------------------

    def _read(self, frame: dict):
        missing = [k for k in SERIES_KEYS + SCALAR_KEYS + TEXT_KEYS if k not in frame]
        if missing:
            raise ValueError(f"frame is missing {missing}; a frame needs {list(SERIES_KEYS + SCALAR_KEYS + TEXT_KEYS)}")
        series = {}
        for key in SERIES_KEYS:
            array = np.asarray(frame[key], dtype=float)
            if array.ndim != 1 or array.size == 0:
                raise ValueError(f"frame[{key!r}] must be a non-empty 1-D array, got shape {array.shape}")
            series[key] = array
        n = series["time_s"].size
        if not np.all(np.isfinite(series["time_s"])):
            raise ValueError("frame['time_s'] must be finite")
        bad = [f"frame[{k!r}]" for k, a in series.items() if a.size != n]
        if bad:
            raise ValueError(f"{', '.join(bad)} must have the length of frame['time_s'] ({n})")
        return series

    def draw(self, frame: dict) -> np.ndarray:
        """RGB uint8 array of shape (height_px, width_px, 3)."""
        s = self._read(frame)
        time = s["time_s"]
        t_now = time[-1]
        # The window, plus the sample just before it so that the lines enter from the left edge; the
        # axis limits use the samples inside the window only.
        first = int(np.searchsorted(time, t_now - self.history_s, side="left"))
        i0 = max(first - 1, 0)
        inside = slice(first - i0, None)
        w = {k: a[i0:] for k, a in s.items()}
        t_rel = w["time_s"] - t_now

        speed = np.asarray(frame["speed_mps"], dtype=float)
        if speed.size > 1:  # a speed history: distance is its time integral (trapezoidal)
            speed = speed.reshape(-1)
            if speed.size != time.size:
                raise ValueError(f"frame['speed_mps'] must be a scalar or have the length of frame['time_s'] "
                                 f"({time.size}), got {speed.size} values")
            seg = 0.5 * (speed[i0 + 1:] + speed[i0:-1]) * np.diff(w["time_s"])
            x_rel = np.concatenate(([0.0], np.cumsum(seg)))
            x_rel -= x_rel[-1]
        else:
            x_rel = _last(speed) * t_rel
        v_now = _last(speed)

        roll_deg = np.degrees(w["roll_rad"])
        yaw_deg = np.degrees(w["yaw_rate_radps"])
        ref_deg = np.degrees(w["yaw_rate_ref_radps"])
        torque = w["roll_torque_nm"]
        deviation = w["lateral_deviation_m"]

        t_max = self.max_roll_torque_nm
        torque_peak = _peak(torque[inside])
        torque_lim = _symmetric_limit(torque_peak, 0.05 * t_max)
        if torque_lim >= t_max and torque_peak <= t_max:
            torque_lim = 1.12 * t_max  # the limit lines just inside the axis
        travelled = max(abs(v_now) * self.history_s if math.isfinite(v_now) else 0.0, _peak(x_rel), 10.0)
        key = (
            " \u00b7 ".join(f"{k}: {_short(frame[k])}" for k in TEXT_KEYS),
            _symmetric_limit(_peak(roll_deg[inside]), 0.5),
            _symmetric_limit(max(_peak(yaw_deg[inside]), _peak(ref_deg[inside])), 1.0),
            torque_lim,
            # Lateral: 0.5 m steps, the car's sides (+-track/2) and the lane edges in view.
            0.5 * math.ceil(2.0 * max(1.1 * (_peak(deviation[inside]) + 0.5 * self.track_m),
                                      self.lane_half_width_m + 0.5 * self.track_m)),
            _nice_ceil(travelled),
        )
        if key != self._layout_key:
            self._relayout(key)

        self._update_rear(frame, roll_deg[-1], torque[-1])
        self._update_top(x_rel, deviation, w["heading_rad"][-1], w["steering_wheel_angle_rad"][-1])
        self._update_strips(t_rel, roll_deg, yaw_deg, ref_deg, torque)
        self._clock.set_text(f"t = {t_now:.2f} s    V = {v_now:.1f} m/s ({v_now * 3.6:.0f} km/h)")

        self._canvas.restore_region(self._background)
        renderer = self._canvas.get_renderer()
        for artist in self._animated:
            artist.draw(renderer)
        rgba = np.asarray(self._canvas.buffer_rgba())
        rgb = np.empty(rgba.shape[:2] + (3,), dtype=np.uint8)
        for channel in range(3):  # per channel: ~4x faster than copying the strided rgba[..., :3]
            rgb[..., channel] = rgba[..., channel]
        return rgb

    def _relayout(self, key) -> None:
        title, roll_lim, yaw_lim, torque_lim, lat_lim, dist_span = key
        self._header.set_text(title)
        self._strips[0].set_ylim(-roll_lim, roll_lim)
        self._strips[1].set_ylim(-yaw_lim, yaw_lim)
        self._strips[2].set_ylim(-torque_lim, torque_lim)
        off_scale = torque_lim < self.max_roll_torque_nm
        self._limit_note.set_text(f"limits \u00b1{self.max_roll_torque_nm:g} N m off scale" if off_scale else "")
        top = self._top
        top.set_xlim(lat_lim, -lat_lim)  # mirrored: +y (left) on the viewer's left
        top.set_ylim(-dist_span, 0.14 * dist_span)
        self._canvas.draw()
        self._background = self._canvas.copy_from_bbox(self._fig.bbox)
        # Pixels per metre in the top view (x negative: the axis is mirrored), for the car glyph.
        origin = top.transData.transform((0.0, 0.0))
        self._px_per_m = (top.transData.transform((1.0, 0.0))[0] - origin[0],
                          top.transData.transform((0.0, 1.0))[1] - origin[1])
        self._layout_key = key

    def _update_rear(self, frame: dict, roll_deg: float, torque_nm: float) -> None:
        k = self.exaggeration
        half = self.track_m / 2
        z_left, z_right = _last(frame["road_left_m"]), _last(frame["road_right_m"])
        zl = float(np.clip(k * z_left, -_ROAD_SHOWN_M, _ROAD_SHOWN_M)) if math.isfinite(z_left) else 0.0
        zr = float(np.clip(k * z_right, -_ROAD_SHOWN_M, _ROAD_SHOWN_M)) if math.isfinite(z_right) else 0.0
        slope = (zr - zl) / self.track_m  # viewer's left = car's left at x = -half
        xe = self._rear_x_half * 1.05
        y_floor = self._rear.get_ylim()[0] - 1.0
        z_mid = 0.5 * (zl + zr)
        self._road_line.set_data([-xe, xe], [z_mid - slope * xe, z_mid + slope * xe])
        self._ground.set_xy([(-xe, z_mid - slope * xe), (xe, z_mid + slope * xe), (xe, y_floor), (-xe, y_floor)])
        road_angle = math.atan(slope)
        c, s_ = math.cos(road_angle), math.sin(road_angle)
        tyre = np.array([(-_TYRE_WIDTH_M / 2, 0.0), (_TYRE_WIDTH_M / 2, 0.0),
                         (_TYRE_WIDTH_M / 2, 2 * _TYRE_RADIUS_M), (-_TYRE_WIDTH_M / 2, 2 * _TYRE_RADIUS_M)])
        rot = np.array([[c, -s_], [s_, c]])
        for patch, x, z in ((self._tyres[0], -half, zl), (self._tyres[1], half, zr)):
            patch.set_xy(tyre @ rot.T + (x, z))
        # Positive roll lowers the car's right side, the viewer's right: clockwise on screen.
        shown_deg = float(np.clip(k * roll_deg, -_ROLL_SHOWN_DEG, _ROLL_SHOWN_DEG)) if math.isfinite(roll_deg) \
            else 0.0
        pivot = _ROLL_CENTRE_M + z_mid
        self._body_tf.clear().translate(0.0, -_ROLL_CENTRE_M).rotate_deg(-shown_deg).translate(0.0, pivot)
        self._ghost_tf.clear().translate(0.0, z_mid)

        # Torque arrow: a positive T_arb pushes the left side down, counter-clockwise on screen.
        r = _ARC_RADIUS_M
        full = math.radians(_ARC_MAX_DEG) / 2
        angles = np.linspace(math.pi / 2 - full, math.pi / 2 + full, 41)
        self._arc_range.set_data(r * np.cos(angles), pivot + r * np.sin(angles))
        fraction = min(abs(torque_nm) / self.max_roll_torque_nm, 1.0) if math.isfinite(torque_nm) else 0.0
        span = math.radians(_ARC_MAX_DEG) * fraction
        if span > math.radians(2.0):
            direction = 1.0 if torque_nm > 0 else -1.0  # +1: counter-clockwise
            start = math.pi / 2 - direction * span / 2
            angles = start + direction * np.linspace(0.0, span, 40)
            ax_, az_ = r * np.cos(angles), pivot + r * np.sin(angles)
            self._arc.set_data(ax_, az_)
            end = angles[-1]
            tip = np.array((r * math.cos(end), pivot + r * math.sin(end)))
            tangent = direction * np.array((-math.sin(end), math.cos(end)))
            normal = np.array((math.cos(end), math.sin(end)))
            head = 0.17
            base = tip - tangent * head
            self._arc_head.set_xy([tip + tangent * 0.04, base + normal * head * 0.5, base - normal * head * 0.5])
            self._arc.set_visible(True)
            self._arc_head.set_visible(True)
        else:
            self._arc.set_visible(False)
            self._arc_head.set_visible(False)

        side = ""
        if math.isfinite(roll_deg) and abs(roll_deg) >= 0.005:
            side = "right side down" if roll_deg > 0 else "left side down"
        self._roll_value.set_text(f"{_signed(roll_deg, '.2f')} deg")
        self._roll_note.set_text(side)
        push = ""
        if math.isfinite(torque_nm) and abs(torque_nm) >= 0.5:
            push = "pushes left side down" if torque_nm > 0 else "pushes right side down"
        self._torque_value.set_text(f"{_signed(torque_nm, '.0f')} N m")
        self._torque_note.set_text(push)
        self._road_value.set_text(f"{_signed(1e3 * z_left, '.1f')} / {_signed(1e3 * z_right, '.1f')} mm")

    def _update_top(self, x_rel, deviation, heading_rad: float, steering_rad: float) -> None:
        self._path.set_data(deviation, x_rel)
        y_now = deviation[-1] if math.isfinite(deviation[-1]) else 0.0
        heading = heading_rad if math.isfinite(heading_rad) else 0.0
        sx, sy = self._px_per_m
        # The heading as the on-screen direction of a path with slope dy/dx = heading (x up, y mirrored,
        # both axes stretched differently): counter-clockwise by atan2(heading |sx|, sy) when positive.
        angle = math.atan2(heading * abs(sx), sy)
        width_px = self.track_m * abs(sx)
        length_px = min(2.2 * width_px, 0.16 * self._top.bbox.height)
        glyph = np.array([(-0.5, -1.0), (0.5, -1.0), (0.5, 0.72), (0.3, 1.0), (-0.3, 1.0), (-0.5, 0.72)])
        glyph = glyph * (width_px, length_px / 2)  # centred on the current point (the CoG), nose ahead
        c, s_ = math.cos(angle), math.sin(angle)
        px = glyph @ np.array([[c, -s_], [s_, c]]).T
        # Pixels to data: the x pixel axis runs opposite to +y (mirrored axis), hence the sign of sx.
        self._car.set_xy(np.column_stack((y_now + px[:, 0] / sx, px[:, 1] / sy)))
        self._dev_value.set_text(f"{_signed(deviation[-1], '.2f')} m")
        self._heading_value.set_text(f"{_signed(math.degrees(heading_rad), '.2f')} deg")
        self._steer_value.set_text(f"{_signed(math.degrees(steering_rad), '.1f')} deg")

    def _update_strips(self, t_rel, roll_deg, yaw_deg, ref_deg, torque) -> None:
        self._roll_line.set_data(t_rel, roll_deg)
        self._yaw_line.set_data(t_rel, yaw_deg)
        self._yaw_ref_line.set_data(t_rel, ref_deg)
        self._torque_line.set_data(t_rel, torque)
        for dot, values in zip(self._dots, (roll_deg, yaw_deg, torque)):
            dot.set_data([0.0], [values[-1]])
