"""The rgb_array frame: size, what moves with what, sign conventions on screen, robustness."""

import itertools
import warnings

import numpy as np
import pytest

from aarb_env.envs.render import BODY_RGB, SERIES_KEYS, TORQUE_RGB, WHEEL_RGB, FrameRenderer

TRACK_M = 1.7004  # the sedan's track (aarb_env.physics.vehicle)
W, H = 960, 540


def make_frame(n=251, dt=0.02, **overrides):
    """A frame of n samples, every signal zero unless overridden; a number given for a history fills it."""
    frame = {key: np.zeros(n) for key in SERIES_KEYS}
    frame.update(time_s=np.arange(n) * dt, road_left_m=0.0, road_right_m=0.0, scenario="bump", driver="in_loop",
                 fidelity="design", speed_mps=100 / 3.6)
    for key, value in overrides.items():
        frame[key] = np.full(n, float(value)) if key in SERIES_KEYS and np.isscalar(value) else value
    return frame


def busy_frame(n=400, dt=0.01):
    t = np.arange(n) * dt
    return make_frame(n, dt, roll_rad=0.02 * np.sin(3 * t), yaw_rate_radps=0.03 * np.sin(2 * t),
                      yaw_rate_ref_radps=0.02 * np.sin(2 * t), roll_torque_nm=1500 * np.sin(5 * t),
                      lateral_deviation_m=0.4 * np.sin(t), heading_rad=0.01 * np.cos(t),
                      steering_wheel_angle_rad=0.1 * np.sin(t), road_left_m=0.02, road_right_m=-0.01)


@pytest.fixture(scope="module")
def renderer():
    return FrameRenderer(TRACK_M)


def mask(image, rgb, columns=slice(None)):
    """Pixels of exactly one colour (the interior of a filled patch) in a band of columns."""
    return np.all(image[:, columns] == np.array(rgb, dtype=np.uint8), axis=-1)


def lowest_row_per_half(m):
    """Lowest (largest) image row of the mask left and right of its mean column."""
    rows, cols = np.nonzero(m)
    centre = cols.mean()
    return rows[cols < centre].max(), rows[cols > centre].max()


@pytest.mark.parametrize("size", [(W, H), (641, 361)])
def test_frame_is_rgb_uint8_of_the_requested_size(size):
    image = FrameRenderer(TRACK_M, *size).draw(busy_frame())
    assert image.shape == (size[1], size[0], 3)
    assert image.dtype == np.uint8
    assert image.flags["C_CONTIGUOUS"]
    assert image.min() < 64 and image.max() == 255  # drawn, not blank


def test_roll_moves_the_body_and_a_frame_redraws_identically(renderer):
    flat = make_frame()
    rolled = make_frame(roll_rad=0.03)
    first = renderer.draw(flat)
    other = renderer.draw(rolled)
    again = renderer.draw(flat)  # a frame is a pure function of its data, whatever came before
    np.testing.assert_array_equal(first, again)
    left = slice(0, W // 3)
    assert np.any(first[:, left] != other[:, left])
    # The change in the left third is the body moving, not only a number changing.
    assert np.count_nonzero(mask(first, BODY_RGB, left) != mask(other, BODY_RGB, left)) > 500


@pytest.mark.parametrize("roll_rad", [0.03, -0.03])
def test_positive_roll_lowers_the_right_side_seen_from_behind(renderer, roll_rad):
    left_low, right_low = lowest_row_per_half(mask(renderer.draw(make_frame(roll_rad=roll_rad)), BODY_RGB,
                                                   slice(0, W // 3)))
    # Image rows grow downwards; the car's right is the viewer's right.
    assert (right_low > left_low + 10) == (roll_rad > 0)
    assert (left_low > right_low + 10) == (roll_rad < 0)


def test_road_height_raises_the_wheel_on_its_side(renderer):
    left_low, right_low = lowest_row_per_half(mask(renderer.draw(make_frame(road_left_m=0.05)), WHEEL_RGB,
                                                   slice(0, W // 3)))
    assert left_low < right_low - 10  # the left wheel stands higher, on the viewer's left


def test_positive_torque_arrow_points_counter_clockwise(renderer):
    # A positive T_arb pushes the body's left side down (aarb_env.physics.plant): the arrow head is on the left.
    below_text = slice(int(0.3 * H), H)
    heads = {}
    for sign in (1, -1):
        image = renderer.draw(make_frame(roll_torque_nm=sign * 1500.0))
        body_cols = np.nonzero(mask(image, BODY_RGB, slice(0, W // 3)))[1]
        arc_cols = np.nonzero(mask(image[below_text], TORQUE_RGB, slice(0, W // 3)))[1]
        heads[sign] = arc_cols.mean() - body_cols.mean()
    assert heads[1] < -3 and heads[-1] > 3


def test_left_deviation_is_drawn_on_the_left_in_the_top_view(renderer):
    right_of_rear_view = slice(W // 3, W)
    centres = {dev: np.nonzero(mask(renderer.draw(make_frame(lateral_deviation_m=dev)), BODY_RGB,
                                    right_of_rear_view))[1].mean() for dev in (1.0, 0.0, -1.0)}
    assert centres[1.0] < centres[0.0] - 10 < centres[-1.0] - 20


def test_samples_older_than_the_history_do_not_change_the_frame(renderer):
    quiet = make_frame(n=500)  # 10 s, history 5 s
    spiky = make_frame(n=500)
    for key in ("roll_rad", "yaw_rate_radps", "roll_torque_nm", "lateral_deviation_m"):
        spiky[key] = spiky[key].copy()
        spiky[key][:100] = 10.0
    np.testing.assert_array_equal(renderer.draw(quiet), renderer.draw(spiky))


def test_speed_history_gives_the_same_picture_as_the_constant_speed(renderer):
    frame = busy_frame()
    as_array = dict(frame, speed_mps=np.full(frame["time_s"].size, frame["speed_mps"]))
    np.testing.assert_array_equal(renderer.draw(frame), renderer.draw(as_array))


@pytest.mark.parametrize("frame", [make_frame(n=1), make_frame(n=1, time_s=np.array([3.0])), make_frame(),
                                   busy_frame(), busy_frame(n=1)],
                         ids=["one_zero_sample", "one_sample_late", "all_zero", "busy", "busy_one_sample"])
def test_drawing_emits_no_warnings(frame):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        renderer = FrameRenderer(TRACK_M)
        image = renderer.draw(frame)
        image2 = renderer.draw(frame)
    assert image.shape == (H, W, 3)
    np.testing.assert_array_equal(image, image2)


def test_nan_samples_draw_without_warnings(renderer):
    frame = busy_frame()
    for key in ("roll_rad", "roll_torque_nm", "lateral_deviation_m", "yaw_rate_radps"):
        frame[key] = frame[key].copy()
        frame[key][-5:] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert renderer.draw(frame).shape == (H, W, 3)


def visible_texts(fig):
    """Every drawn text: figure texts, axes texts and titles, labels, in-view tick labels, legends."""
    texts = list(fig.texts)
    for ax in fig.axes:
        texts += ax.texts + [ax.title, ax._left_title, ax._right_title]
        if ax.get_legend() is not None:
            texts += ax.get_legend().get_texts()
        if not ax.axison:
            continue
        texts += [ax.xaxis.label, ax.yaxis.label]
        for axis, limits in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            low, high = sorted(limits)
            texts += [label for tick in axis.get_major_ticks() if low - 1e-9 <= tick.get_loc() <= high + 1e-9
                      for label in (tick.label1, tick.label2)]
    return [t for t in texts if t.get_visible() and t.get_text().strip()]


@pytest.mark.parametrize("size", [(W, H), (640, 360), (1920, 1080)])
def test_no_text_overlaps_other_text_or_other_panels(size):
    renderer = FrameRenderer(TRACK_M, *size)
    frame = busy_frame()  # wide numbers: four-digit torque, negative signs, two-digit steering angle
    frame.update(roll_torque_nm=np.full(400, -1999.0), steering_wheel_angle_rad=np.full(400, -3.3),
                 road_left_m=-0.1234, road_right_m=-0.0456, lateral_deviation_m=np.full(400, -1.23),
                 roll_rad=np.full(400, -0.06))
    renderer.draw(frame)
    fig = renderer.figure
    drawer = fig.canvas.get_renderer()
    boxes = [(t, t.get_window_extent(drawer)) for t in visible_texts(fig)]
    assert len(boxes) > 40

    def overlap(a, b):
        return min(a.x1, b.x1) - max(a.x0, b.x0) > 0.5 and min(a.y1, b.y1) - max(a.y0, b.y0) > 0.5

    clashes = [(a.get_text(), b.get_text()) for (a, ea), (b, eb) in itertools.combinations(boxes, 2)
               if overlap(ea, eb)]
    clashes += [(t.get_text(), "axes") for t, e in boxes for ax in fig.axes
                if ax is not t.axes and overlap(e, ax.bbox)]
    clashes += [(t.get_text(), "edge") for t, e in boxes
                if e.x0 < 0 or e.y0 < 0 or e.x1 > size[0] or e.y1 > size[1]]
    assert clashes == []


@pytest.mark.parametrize("name, value", [
    ("track_m", 0.0), ("track_m", -1.7), ("track_m", 3.5), ("track_m", float("nan")), ("track_m", "wide"),
    ("width_px", 0), ("width_px", -960), ("width_px", 960.5), ("width_px", 100), ("height_px", 0),
    ("height_px", True), ("history_s", 0.0), ("history_s", -5.0), ("max_roll_torque_nm", 0.0),
    ("max_roll_torque_nm", float("inf")), ("lane_half_width_m", 0.0), ("exaggeration", 0.0),
])
def test_bad_constructor_arguments_raise_naming_the_argument_and_the_range(name, value):
    args = {"track_m": TRACK_M, name: value}
    with pytest.raises(ValueError, match=rf"FrameRenderer\.{name} = .*; allowed .*[\[(].*, .*\]"):
        FrameRenderer(**args)


def test_constructor_error_message_states_the_range():
    with pytest.raises(ValueError, match=r"^FrameRenderer\.width_px = 0 is out of range; allowed integers in "
                                         r"\[320, 7680\]$"):
        FrameRenderer(TRACK_M, width_px=0)
    with pytest.raises(ValueError, match=r"^FrameRenderer\.track_m = 0\.0 is out of range; allowed \(0\.5, 3\.0\]$"):
        FrameRenderer(0.0)


@pytest.mark.parametrize("change, needle", [
    (lambda f: f.pop("roll_rad"), "missing \\['roll_rad'\\]"),
    (lambda f: f.update(heading_rad=np.zeros(3)), "heading_rad.*length of frame\\['time_s'\\]"),
    (lambda f: f.update(time_s=np.array([])), "time_s.*non-empty 1-D"),
    (lambda f: f.update(speed_mps=np.ones(2)), "speed_mps"),
])
def test_bad_frames_raise(renderer, change, needle):
    frame = make_frame()
    change(frame)
    with pytest.raises(ValueError, match=needle):
        renderer.draw(frame)
