"""The animation: the drawn geometry and silo, the lock colouring, the wall hits, and the files it writes."""

from __future__ import annotations

import dataclasses
import importlib.util
import sys

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from PIL import Image

from siro.description import default_robot
from siro.description.silo import default_silo, silo_from_dict
from siro.model.kinematics import robot_points
from siro.presentation.animation import WALL_FLASH, animate, frame_times, still
from siro.simulation import SimulationResult, simulate

# The known state of the brief: theta, psi, alpha1, alpha2 in rad.
KNOWN = (0.1, -0.2, 1.0, 0.5)


@pytest.fixture(scope="module")
def short() -> SimulationResult:
    """0.6 s of the default robot released at theta0 = 0.04 rad, sampled at 100 Hz."""
    return simulate(default_robot(), theta0=0.04, duration=0.6, sample_rate=100)


def _silo(diameter: float, pivot_offset: float):
    """The default silo with another diameter and pivot offset, m."""
    data = default_silo().to_dict()
    data["cylinder"]["diameter"] = diameter
    data["lifting_arm"]["pivot_offset"] = pivot_offset
    return silo_from_dict(data, source="test")


# 3.6 m across with the pivot 0.3 m right of the axis: the walls 1.5 m right of the pivot
# and 2.1 m left of it (1.8 -+ 0.3), so a drawing at +-D/2 is caught.
NARROW = _silo(3.6, 0.3)
RIGHT_WALL, LEFT_WALL = 1.5, -2.1


@pytest.fixture(scope="module")
def narrow() -> SimulationResult:
    """1.5 s of the default robot at theta0 = 2.5 deg in :data:`NARROW`: arm 1 hits the right wall."""
    return simulate(default_robot(), theta0=np.radians(2.5), duration=1.5, sample_rate=1000, silo=NARROW)


def _held(result: SimulationResult, angles: tuple[float, float, float, float]) -> SimulationResult:
    """A result that holds one configuration (rad) at rest for 1 s."""
    state = np.array([*angles, 0.0, 0.0, 0.0, 0.0])
    return dataclasses.replace(result, time=np.array([0.0, 1.0]), states=np.tile(state, (2, 1)),
                               energy=np.zeros(2), events=())


def _line(figure, gid: str):
    """The one artist of the figure with this gid."""
    found = figure.findobj(lambda artist: artist.get_gid() == gid)
    assert len(found) == 1, (gid, found)
    return found[0]


def _walls(figure) -> list[tuple[np.ndarray, np.ndarray]]:
    return [line.get_data() for line in figure.findobj(lambda artist: artist.get_gid() == "wall")]


def _end(line) -> np.ndarray:
    x, y = line.get_data()
    return np.array([x[-1], y[-1]])


def _start(line) -> np.ndarray:
    x, y = line.get_data()
    return np.array([x[0], y[0]])


def test_the_drawn_robot_follows_the_geometry_of_the_model(short):
    theta, psi, alpha1, alpha2 = KNOWN
    robot = short.robot
    figure = still(_held(short, KNOWN), None, time=0.5)
    # docs/model.md section 2, written out again here rather than taken from the module.
    length, a, b, arm = robot.cable.length, robot.platform.hinge_depth, robot.platform.hinge_offset, \
        robot.arms.length
    hook = length * np.array([np.sin(theta), -np.cos(theta)])
    down = np.array([np.sin(psi), -np.cos(psi)])
    lateral = np.array([np.cos(psi), np.sin(psi)])
    hinge1, hinge2 = hook + a * down + b * lateral, hook + a * down - b * lateral
    tip1 = hinge1 + arm * (np.cos(alpha1) * -down + np.sin(alpha1) * lateral)
    tip2 = hinge2 + arm * (np.cos(alpha2) * -down - np.sin(alpha2) * lateral)

    cable = _line(figure, "cable")
    np.testing.assert_allclose(_start(cable), [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(_end(cable), hook, rtol=0, atol=1e-12)
    np.testing.assert_allclose(_start(_line(figure, "hook")), hook, rtol=0, atol=1e-12)
    np.testing.assert_allclose(_start(_line(figure, "body")), hook, rtol=0, atol=1e-12)
    np.testing.assert_allclose(_end(_line(figure, "body")), hook + a * down, rtol=0, atol=1e-12)
    crossbar = _line(figure, "crossbar")
    np.testing.assert_allclose(np.hypot(*(_end(crossbar) - _start(crossbar))), 2 * b, rtol=1e-12)
    for name, hinge, tip in (("arm1", hinge1, tip1), ("arm2", hinge2, tip2)):
        np.testing.assert_allclose(_start(_line(figure, name)), hinge, rtol=0, atol=1e-12)
        np.testing.assert_allclose(_end(_line(figure, name)), tip, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.hypot(*(tip - hinge)), arm, rtol=1e-12)
    assert _line(figure, "clock").get_text() == "t = 0.50 s"


def test_the_points_broadcast_over_many_states(short):
    states = np.array([KNOWN, (0.0, 0.0, 0.0, 0.0)])
    many = robot_points(short.robot, states)
    for i, state in enumerate(states):
        one = robot_points(short.robot, state)
        for name, point in one.items():
            np.testing.assert_array_equal(many[name][i], point)
    # At rest, folded (alpha = 0), psi = 0: the arms point straight up from the hinges.
    folded = robot_points(short.robot, states[1])
    np.testing.assert_allclose(folded["tip1"] - folded["hinge1"], [0.0, short.robot.arms.length], atol=1e-15)


def test_an_arm_on_a_stop_is_drawn_red_and_a_free_one_is_not(short):
    arms = short.robot.arms
    red = to_rgba("tab:red")
    shoulder = still(_held(short, (0.0, 0.0, arms.stop_angle, 0.5)), None, time=0.0)
    assert to_rgba(_line(shoulder, "arm1").get_color()) == red
    assert to_rgba(_line(shoulder, "arm2").get_color()) != red
    folded = still(_held(short, (0.0, 0.0, 0.5, arms.fold_angle)), None, time=1.0)
    assert to_rgba(_line(folded, "arm1").get_color()) != red
    assert to_rgba(_line(folded, "arm2").get_color()) == red
    # A hair off the stop is free: the tolerance is 1e-9 rad, not a visual one.
    near = still(_held(short, (0.0, 0.0, arms.stop_angle - 1e-6, 0.5)), None, time=0.0)
    assert to_rgba(_line(near, "arm1").get_color()) != red


def test_a_real_lock_shows_red_between_samples(short):
    # In the default robot's first second arm 2 hits its body stop at about 0.22 s and
    # stays there about 16 ms: a frame inside that stretch shows it locked.
    result = simulate(default_robot(), theta0=0.04, duration=0.3, sample_rate=1000)
    lock = next(e for e in result.events if e.kind == "lock")
    unlock = next(e for e in result.events if e.kind == "unlock")
    figure = still(result, None, time=0.5 * (lock.time + unlock.time))
    assert to_rgba(_line(figure, f"arm{lock.arm}").get_color()) == to_rgba("tab:red")


def test_the_trace_covers_only_the_recent_past(short):
    # Between samples (100 Hz), so that no sample sits on an edge of the window.
    figure = still(short, None, time=0.405, trace_seconds=0.1)
    x, y = _line(figure, "trace_tip1").get_data()
    recent = (short.time >= 0.305) & (short.time <= 0.405)
    # The samples in the window plus the exact present point.
    assert len(x) == recent.sum() + 1
    tips = robot_points(short.robot, short.states)["tip1"]
    np.testing.assert_allclose(np.column_stack([x, y])[:-1], tips[recent])


def test_frame_times_resample_at_fps_over_speed(short):
    times = frame_times(short, fps=25, speed=1.0)
    np.testing.assert_allclose(np.diff(times), 0.04)
    assert times[0] == 0.0 and times[-1] == pytest.approx(0.6)
    slow = frame_times(short, fps=25, speed=0.5)
    np.testing.assert_allclose(np.diff(slow), 0.02)
    assert len(frame_times(short, fps=25, max_frames=5)) == 5
    with pytest.raises(ValueError, match="speed"):
        frame_times(short, speed=0.0)


def test_the_animation_is_a_gif_of_the_expected_frames(short, tmp_path):
    path = tmp_path / "swing.gif"
    assert animate(short, path, fps=25, speed=1.0) == path
    with Image.open(path) as gif:
        expected = 25 * 0.6 / 1.0
        assert abs(gif.n_frames - expected) <= 1
        assert gif.info["duration"] == 40
        assert gif.size == (960, 540)
    # Only the file itself: the temporary beside it is gone.
    assert [p.name for p in tmp_path.iterdir()] == ["swing.gif"]


def test_slow_motion_takes_more_frames(short, tmp_path):
    path = animate(short, tmp_path / "slow.gif", fps=10, speed=0.5, max_frames=8)
    with Image.open(path) as gif:
        assert gif.n_frames == 8
        assert gif.info["duration"] == 100


@pytest.mark.skipif(importlib.util.find_spec("imageio_ffmpeg") is None, reason="imageio-ffmpeg absent")
def test_the_animation_is_an_mp4(short, tmp_path):
    path = animate(short, tmp_path / "swing.mp4", fps=25)
    assert b"ftyp" in path.read_bytes()[:32]
    import imageio_ffmpeg

    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert frames == len(frame_times(short, fps=25))


def test_mp4_without_ffmpeg_says_how_to_get_it(short, tmp_path, monkeypatch):
    # A None entry in sys.modules makes the import fail as if the package were absent.
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(RuntimeError, match=r'pip install "siro\[video\]"'):
        animate(short, tmp_path / "swing.mp4")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["swing.avi", "swing", "swing.png"])
def test_a_bad_extension_writes_nothing(short, tmp_path, name):
    with pytest.raises(ValueError, match=r"\.gif, \.mp4") as error:
        animate(short, tmp_path / name)
    assert name in str(error.value)
    assert list(tmp_path.iterdir()) == []


def test_bad_numbers_are_refused(short, tmp_path):
    with pytest.raises(ValueError, match="fps"):
        animate(short, tmp_path / "a.gif", fps=0)
    with pytest.raises(ValueError, match="time"):
        still(short, None, time=5.0)
    assert list(tmp_path.iterdir()) == []


def test_the_still_is_a_png(short, tmp_path):
    path = tmp_path / "frame.png"
    figure = still(short, path, time=0.3)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as image:
        assert image.size == (1440, 810)
    assert figure.axes[0].get_aspect() == 1.0
    # The view holds every point the robot reaches: nothing drawn is clipped.
    silo = figure.axes[0]
    points = np.concatenate([p.reshape(-1, 2) for p in robot_points(short.robot, short.states).values()])
    (left, right), (bottom, top) = silo.get_xlim(), silo.get_ylim()
    assert left < points[:, 0].min() and points[:, 0].max() < right
    assert bottom < points[:, 1].min() and top > 0.0


def test_the_walls_are_where_the_results_silo_puts_them(narrow):
    figure = still(narrow, None, time=0.5)
    (x_left, y_left), (x_right, y_right) = sorted(_walls(figure), key=lambda data: data[0][0])
    np.testing.assert_allclose(x_left, [LEFT_WALL, LEFT_WALL], rtol=0, atol=1e-12)
    np.testing.assert_allclose(x_right, [RIGHT_WALL, RIGHT_WALL], rtol=0, atol=1e-12)
    # from the roof down past the robot's lowest point
    lowest = min(points[..., 1].min() for points in robot_points(narrow.robot, narrow.states).values())
    assert max(y_left) == max(y_right) == 0.0 and min(y_left) == min(y_right) < lowest
    label = figure.axes[0].get_xlabel()
    assert "diameter 3.6 m" in label and "pivot 0.3 m right of the axis" in label
    # the silo's axis, 0.3 m left of the pivot
    np.testing.assert_allclose(_line(figure, "silo_axis").get_xdata(), [-0.3, -0.3], atol=1e-12)


def test_the_arm_touches_the_drawn_wall_and_stays_inside(narrow):
    # Rigid contact: the tip that hits comes exactly to the wall drawn, never past it.
    tips = robot_points(narrow.robot, narrow.states)
    assert max(tips[name][:, 0].max() for name in tips) == pytest.approx(RIGHT_WALL, abs=1e-6)
    assert min(tips[name][:, 0].min() for name in tips) > LEFT_WALL


def test_a_free_space_result_is_drawn_in_the_silo_given_or_the_default(short):
    free = dataclasses.replace(short, silo=None)
    default = sorted(x[0] for x, _ in _walls(still(free, None, time=0.3)))
    np.testing.assert_allclose(default, [-2.0, 2.0], atol=1e-12)  # the built-in 4 m silo
    given = still(free, None, time=0.3, silo=NARROW)
    np.testing.assert_allclose(sorted(x[0] for x, _ in _walls(given)), [LEFT_WALL, RIGHT_WALL], atol=1e-12)
    assert "the result has no silo: walls only drawn" in given.axes[0].get_xlabel()


def test_a_result_in_a_silo_refuses_another_and_takes_its_own(narrow, tmp_path):
    with pytest.raises(ValueError, match=r"^silo: cylinder\.diameter = 4\.0, not 3\.6: the result ran in another"):
        still(narrow, None, time=0.5, silo=default_silo())
    with pytest.raises(ValueError, match=r"lifting_arm\.pivot_offset = 0\.0, not 0\.3"):
        animate(narrow, tmp_path / "a.gif", silo=_silo(3.6, 0.0))
    assert list(tmp_path.iterdir()) == []
    # the same silo, built again, is the result's own
    walls = _walls(still(narrow, None, time=0.5, silo=_silo(3.6, 0.3)))
    assert sorted(x[0] for x, _ in walls) == pytest.approx([LEFT_WALL, RIGHT_WALL])


def test_a_wall_hit_is_marked_where_and_when_the_point_touched(narrow):
    hit = next(e for e in narrow.events if e.kind == "wall_hit")
    assert (hit.point, hit.stop) == ("tip1", "right_wall")

    before = still(narrow, None, time=hit.time - 0.01)
    assert len(_line(before, "wall_hit").get_xdata()) == 0
    assert len(_line(before, "wall_flash").get_xdata()) == 0

    at = still(narrow, None, time=hit.time)
    x, y = _line(at, "wall_hit").get_data()
    # on the right wall, at the tip of arm 1 as drawn at that instant (interpolated
    # between 1 ms samples: within a millimetre)
    assert len(x) == 1 and x[0] == pytest.approx(RIGHT_WALL, abs=1e-6)
    np.testing.assert_allclose([x[0], y[0]], _end(_line(at, "arm1")), rtol=0, atol=1e-3)
    np.testing.assert_array_equal(_line(at, "wall_flash").get_data(), (x, y))

    # the ring flashes round each hit for WALL_FLASH s; the marks stay
    hits = [e for e in narrow.events if e.kind == "wall_hit"]
    later = still(narrow, None, time=hit.time + 1.5 * WALL_FLASH)
    marks = np.column_stack(_line(later, "wall_hit").get_data())
    rings = np.column_stack(_line(later, "wall_flash").get_data())
    assert len(marks) == sum(e.time <= hit.time + 1.5 * WALL_FLASH for e in hits) > 1
    assert len(rings) == sum(hit.time + 0.5 * WALL_FLASH <= e.time <= hit.time + 1.5 * WALL_FLASH for e in hits)
    np.testing.assert_array_equal(marks[0], [x[0], y[0]])
    assert not np.any(np.all(rings == marks[0], axis=1))

    # the time history marks every wall hit at its time
    times = [line.get_xdata()[0] for line in at.findobj(lambda artist: artist.get_gid() == "wall_hit_time")]
    assert times == pytest.approx([e.time for e in narrow.events if e.kind == "wall_hit"])
    assert "wall (dotted)" in at.axes[1].get_title()


def test_a_trolley_carries_the_drawn_robot_with_the_hanging_point():
    """A controlled run whose hanging point moves: every point drawn shifts by x_p, the cable hangs from it."""
    import math

    from siro.control.strategies import design
    from siro.description import default_robot
    from siro.simulation import simulate

    robot = default_robot()
    theta0 = math.radians(2.5)
    run = simulate(robot, theta0=theta0, duration=3.0, sample_rate=100, controller=design(robot, "combined"))
    time = 1.0
    shift = float(run.actuation.hanging_point(np.array([time]))[0])
    assert abs(shift) > 0.05  # the trolley has moved by then
    state = np.array([np.interp(time, run.time, column) for column in run.states.T])
    points = robot_points(robot, state[:4])
    figure = still(run, None, time=time)
    cable = _line(figure, "cable")
    np.testing.assert_allclose(_start(cable), [shift, 0.0], atol=1e-12)
    np.testing.assert_allclose(_end(cable), points["hook"] + [shift, 0.0], atol=1e-12)
    np.testing.assert_allclose(_end(_line(figure, "arm1")), points["tip1"] + [shift, 0.0], atol=1e-12)
    np.testing.assert_allclose(_start(_line(figure, "hanging_point")), [shift, 0.0], atol=1e-12)
