"""The robot in its silo, moving: a 2-D animation (GIF or MP4) and single stills.

Every frame shows, on the left, the silo to scale (the cable pivot O0 at the origin,
the walls at ``x = right`` and ``x = -left`` of :meth:`siro.description.silo.Silo.wall_distances`,
the roof) with the cable, the hook, the body and both arms in the state of that
instant (the cable hung from where a controller's trolley has moved the hanging point,
marked by a red triangle, when it moves), and a mark where each point that has met the wall so far touched it (a ring
flashes round it for :data:`WALL_FLASH` s); on the right, theta and psi against time
with a cursor at that instant and the stop and wall impacts marked as in
:mod:`siro.presentation.timeplot`.

The silo drawn is the one the result ran in (``result.silo``): its walls are what the
robot hit, so another one is refused (:func:`drawn_silo`). A free-space result
(``result.silo is None``) is drawn in the silo given, or the built-in one.

One class, :class:`_Scene`, builds the figure and moves its artists to a state;
:func:`animate` and :func:`still` both draw through it, so a still is exactly one
frame of the animation. The animation blits: the static parts (silo, time histories,
labels) are rendered once and only the moving artists are redrawn per frame, which
is what keeps a 250-frame GIF to seconds rather than minutes.

The points drawn come from :func:`siro.model.kinematics.robot_points` (``docs/model.md``
section 2): ``x`` right, ``y`` up, the cable pivot O0 at the origin.
"""

from __future__ import annotations

import math
import os
import pathlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from siro._files import atomic_path
from siro._video import check_video, ffmpeg_executable, video_writer
from siro.description import Robot
from siro.description.errors import format_value
from siro.description.silo import Silo, default_silo
from siro.model.kinematics import robot_points
from siro.presentation.timeplot import WALL_HIT_COLOUR, mark_impacts, mark_wall_hits
from siro.simulation.result import STATE_NAMES, SimulationResult

__all__ = ["EXTENSIONS", "WALL_FLASH", "animate", "drawn_silo", "frame_times", "still"]

#: Output formats :func:`animate` writes, chosen by the path's extension.
EXTENSIONS: tuple[str, ...] = (".gif", ".mp4")

#: An arm within this many radians of a stop (or pressed beyond it) is drawn as resting on it.
STOP_TOLERANCE = 1e-9

#: How long a ring flashes round a point that has just hit the wall, simulated s.
WALL_FLASH = 0.3

# Figure size (in) and resolution (dots/in) of the animation: 960 x 540 px, a 16:9
# frame whose sides are even, as the H.264 encoder's 4:2:0 chroma subsampling needs.
_FIGURE_SIZE = (9.6, 5.4)
_ANIMATION_DPI = 100
# A still is for a report, where it is printed or zoomed: render it finer.
_STILL_DPI = 150

_ARM_COLOURS = {1: "tab:blue", 2: "tab:green"}
_LOCKED_COLOUR = "tab:red"
_BODY_COLOUR = "0.25"
_WALL_COLOUR = "0.45"


def _on_stop(robot: Robot, alpha: float) -> bool:
    """Whether an arm at opening angle ``alpha`` (rad) rests on its fold or shoulder stop.

    A compliant contact lets the arm press slightly past the stop, so "on" includes
    beyond it, not only within :data:`STOP_TOLERANCE` of it.
    """
    return bool(alpha >= robot.arms.stop_angle - STOP_TOLERANCE
                or alpha <= robot.arms.fold_angle + STOP_TOLERANCE)


def drawn_silo(result: SimulationResult, silo: Silo | None = None) -> Silo:
    """The silo an animation of ``result`` draws.

    Parameters
    ----------
    result : SimulationResult
    silo : Silo, optional
        For a free-space result (``result.silo is None``): where to draw it. For a
        result that ran in a silo: that silo again, or None.

    Returns
    -------
    Silo
        ``result.silo``; for a free-space result ``silo``, else the built-in default.

    Raises
    ------
    ValueError
        If the result ran in a silo and ``silo`` describes another: its walls are what
        the robot hit, and walls drawn elsewhere would show it hitting nothing.
    """
    if result.silo is None:
        return default_silo() if silo is None else silo
    difference = None if silo is None else _difference(silo, result.silo)
    if difference is not None:
        raise ValueError(f"silo: {difference}: the result ran in another silo, whose walls the robot hit; "
                         "give that silo or none")
    return result.silo


def _difference(given: Silo, ran: Silo) -> str | None:
    """The first key, in the file's order, that two silos' files differ in: ``key = given, not ran``; None if none."""
    mine, theirs = ({f"{table}.{name}": format_value(value) for table, keys in silo.to_dict().items()
                     for name, value in keys.items()} for silo in (given, ran))
    name = next((name for name in {**mine, **theirs} if mine.get(name) != theirs.get(name)), None)
    return None if name is None else f"{name} = {mine.get(name, 'absent')}, not {theirs.get(name, 'absent')}"


def frame_times(result: SimulationResult, fps: float = 25.0, speed: float = 1.0,
                max_frames: int | None = None) -> np.ndarray:
    """The simulated instants the frames of an animation show.

    Parameters
    ----------
    result : SimulationResult
    fps : float
        Playback frames per second of wall-clock time, 1/s.
    speed : float
        Simulated seconds shown per second of playback (0.5: slow motion at half speed).
    max_frames : int, optional
        At most this many frames; the animation then ends early, before the result does.

    Returns
    -------
    ndarray, shape (n,)
        Times in s, from the result's first sample, every ``speed / fps`` s, up to its
        last sample.
    """
    _check_rates(fps, speed, max_frames)
    start, end = float(result.time[0]), float(result.time[-1])
    step = speed / fps
    # The small allowance keeps the last frame when (end - start) / step is an integer
    # that floating point rounds a hair below.
    count = int(math.floor((end - start) / step + 1e-9)) + 1
    if max_frames is not None:
        count = min(count, max_frames)
    return start + step * np.arange(count)


def _check_rates(fps: float, speed: float, max_frames: int | None) -> None:
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps = {fps!r}: must be a positive number of frames per second")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed = {speed!r}: must be positive (1 = real time, 0.5 = half speed)")
    if max_frames is not None and (int(max_frames) != max_frames or max_frames < 1):
        raise ValueError(f"max_frames = {max_frames!r}: must be a whole number >= 1")


def _interpolate(result: SimulationResult, times: np.ndarray) -> np.ndarray:
    """The states (rad, rad/s) at ``times`` (s), linearly between samples, shape (m, 8).

    Linear interpolation keeps an arm locked on a stop exactly on it (both neighbouring
    samples hold the stop angle), so the lock colouring survives the resampling.
    """
    return np.column_stack([np.interp(times, result.time, column) for column in result.states.T])


# ----------------------------------------------------------------------------
# The frame
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class _SiloView:
    """The window of the silo panel, m, fixed for a whole animation so it never jumps."""

    silo: Silo
    reach: float
    roof: float
    xlim: tuple[float, float]
    ylim: tuple[float, float]

    @staticmethod
    def fit(robot: Robot, sampled: dict[str, np.ndarray], silo: Silo) -> _SiloView:
        """The whole silo width, from above the roof to a little below the robot's lowest reach.

        Parameters
        ----------
        robot : Robot
        sampled : dict of str to ndarray
            :func:`robot_points` of every sample, m.
        silo : Silo
        """
        # The lowest any point can reach: the cable, then the hinge (depth a, offset b),
        # then a whole arm.
        reach = (robot.cable.length + math.hypot(robot.platform.hinge_depth, robot.platform.hinge_offset)
                 + robot.arms.length)
        right, left = silo.wall_distances()
        # A free-space run may swing past the walls drawn (and a compliant contact
        # presses a little into them): widen the view to every point ever drawn rather
        # than clip it.
        xs = [points[..., 0] for points in sampled.values()]
        low = min(-left, min(float(np.min(x)) for x in xs))
        high = max(right, max(float(np.max(x)) for x in xs))
        margin = 0.06 * max(high - low, reach)
        roof = 0.04 * reach
        return _SiloView(silo, reach, roof, (low - margin, high + margin), (-reach - margin, roof + margin))

    def panel_widths(self) -> tuple[float, float]:
        """Relative widths of the silo and time-history panels, so the equal-aspect silo fills its height.

        Returns
        -------
        tuple of float
            Inches, roughly: the silo panel's width at the height it gets, and what is left.
        """
        # About an inch of the figure's height goes to the titles and the x label, and
        # about 1.6 in of its width to the two y labels and tick labels.
        height = _FIGURE_SIZE[1] - 1.0
        aspect = (self.xlim[1] - self.xlim[0]) / (self.ylim[1] - self.ylim[0])
        # A wide, shallow silo would crowd out the time history: give it half at most;
        # a slender one still gets room for its labels.
        silo = min(max(height * aspect, 1.8), 0.5 * (_FIGURE_SIZE[0] - 1.6))
        return silo, _FIGURE_SIZE[0] - 1.6 - silo


@dataclass
class _Trace:
    """Recent paths of the hook and the arm tips, from the result's samples."""

    seconds: float
    hook: np.ndarray
    tip1: np.ndarray
    tip2: np.ndarray


def _hanging_point(result: SimulationResult, times: np.ndarray) -> np.ndarray:
    """Where the cable hangs from at ``times`` (s), m along x: O0, unless a controller's trolley moved it."""
    times = np.asarray(times, dtype=float)
    return np.zeros(times.shape) if result.actuation is None else result.actuation.hanging_point(times)


def _points(result: SimulationResult, states: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    """:func:`robot_points` of ``states`` at ``times``, carried along x with the hanging point."""
    shift = _hanging_point(result, times)[..., None] * np.array([1.0, 0.0])
    return {name: points + shift for name, points in robot_points(result.robot, states).items()}


def _wall_hits(result: SimulationResult) -> tuple[np.ndarray, np.ndarray]:
    """When (k,), s, and where (k, 2), m, the result's ``wall_hit`` events put the point touching."""
    hits = [event for event in result.events if event.kind == "wall_hit"]
    points = [_points(result, np.array([event.state_before[name] for name in STATE_NAMES[:4]]),
                      np.array(event.time))[event.point] for event in hits]
    return np.array([event.time for event in hits]), np.array(points).reshape(-1, 2)


class _Scene:
    """The figure of one frame and the artists that move with the state.

    Parameters
    ----------
    result : SimulationResult
    silo : Silo
        The silo drawn (:func:`drawn_silo`).
    trace_seconds : float or None
        Length of the trailing paths of the hook and the arm tips, s; None: no trail.
    animated : bool
        Mark the moving artists as animated, so that a full draw leaves them out and
        they can be blitted over a cached background.
    title_note : str
        Appended to the title (the playback speed of an animation).
    """

    def __init__(self, result: SimulationResult, silo: Silo, trace_seconds: float | None,
                 animated: bool, title_note: str = "") -> None:
        if trace_seconds is not None and not (math.isfinite(trace_seconds) and trace_seconds >= 0):
            raise ValueError(f"trace_seconds = {trace_seconds!r}: must be a duration >= 0 s or None")
        self.result = result
        robot = result.robot
        self.robot = robot
        # Every sample's points, once: they set the view (nothing drawn is ever clipped)
        # and supply the trails.
        self._sampled = _points(result, result.states, result.time)
        # a trolley's hanging point is drawn where it is; O0 stays the trolley's centre
        self._trolley = result.actuation is not None and bool(np.any(result.actuation.trolley[:, 0]))
        self._view = _SiloView.fit(robot, self._sampled, silo)
        self._hit_times, self._hit_points = _wall_hits(result)
        self.figure = Figure(figsize=_FIGURE_SIZE, dpi=_ANIMATION_DPI, layout="constrained")
        FigureCanvasAgg(self.figure)
        grid = self.figure.add_gridspec(1, 2, width_ratios=self._view.panel_widths())
        self.silo = self.figure.add_subplot(grid[0, 0])
        self.history = self.figure.add_subplot(grid[0, 1])
        self._draw_silo()
        self._draw_history()
        self._trace = None
        if trace_seconds is not None:
            self._trace = _Trace(trace_seconds, self._sampled["hook"], self._sampled["tip1"],
                                 self._sampled["tip2"])
        self.moving = self._make_moving_artists()
        for artist in self.moving:
            artist.set_animated(animated)
        initial = result.initial
        self.figure.suptitle(
            f"SIRO unfolding: {result.arms} arms, {result.model} model, {robot.contact.model} stops, "
            f"$\\theta_0$ = {np.rad2deg(initial.theta):.2f} deg, "
            f"$\\psi_0$ = {np.rad2deg(initial.psi):.2f} deg{title_note}",
            fontsize=10,
        )
        self._decimals = 2

    # -- static parts ---------------------------------------------------------

    def _draw_silo(self) -> None:
        axis = self.silo
        view = self._view
        silo = view.silo
        right, left = silo.wall_distances()
        axis.add_patch(Rectangle((-left, 0.0), left + right, view.roof, facecolor="0.85",
                                 edgecolor=_WALL_COLOUR, linewidth=1.0, hatch="///", zorder=1))
        for x in (-left, right):
            axis.plot([x, x], [0.0, view.ylim[0]], color=_WALL_COLOUR, linewidth=2.5, zorder=1, gid="wall")
        offset = silo.lifting_arm.pivot_offset
        # one short line each, so that a slender silo's narrow panel does not cut them off
        label = ["x (m)", f"silo diameter {silo.cylinder.diameter:g} m"]
        if offset != 0.0:
            # the axis, where the pivot would hang without the offset
            axis.plot([-offset, -offset], [view.roof, view.ylim[0]], color=_WALL_COLOUR, linewidth=0.6,
                      linestyle="-.", zorder=1, gid="silo_axis")
            label.append(f"pivot {abs(offset):g} m {'right' if offset > 0 else 'left'} of the axis (-.)")
        if self.result.silo is None:
            label.append("the result has no silo: walls only drawn")
        axis.plot([0.0], [0.0], marker="v", color="black", markersize=6, zorder=6, gid="pivot")
        axis.annotate("O$_0$", (0.0, 0.0), xytext=(6, -10), textcoords="offset points", fontsize=8)
        axis.set_xlim(*view.xlim)
        axis.set_ylim(*view.ylim)
        axis.set_aspect("equal", adjustable="box")
        axis.set_xlabel("\n".join(label), fontsize=8)
        axis.set_ylabel("y (m)")
        axis.tick_params(labelsize=8)

    def _draw_history(self) -> None:
        axis = self.history
        result = self.result
        axis.plot(result.time, np.rad2deg(result["theta"]), color="C0", label=r"$\theta$ (cable)")
        axis.plot(result.time, np.rad2deg(result["psi"]), color="C1", label=r"$\psi$ (body)")
        mark_impacts(axis, result)
        walls = mark_wall_hits(axis, result)
        if result.time[-1] > result.time[0]:
            # A one-sample result has no span; matplotlib then picks a window around it.
            axis.set_xlim(float(result.time[0]), float(result.time[-1]))
        axis.set_xlabel("time (s)")
        axis.set_ylabel("angle (deg)")
        axis.set_title(f"impacts: shoulder (solid), body (dashed){', wall (dotted)' if walls else ''}",
                       fontsize=9)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8)
        axis.tick_params(labelsize=8)

    # -- moving parts ---------------------------------------------------------

    def _make_moving_artists(self) -> list[Artist]:
        silo, history = self.silo, self.history
        empty: list[float] = []
        self.cable = silo.plot(empty, empty, color="black", linewidth=1.0, zorder=2, gid="cable")[0]
        self.body = silo.plot(empty, empty, color=_BODY_COLOUR, linewidth=4.0, solid_capstyle="butt",
                              zorder=3, gid="body")[0]
        self.crossbar = silo.plot(empty, empty, color=_BODY_COLOUR, linewidth=4.0, solid_capstyle="round",
                                  zorder=3, gid="crossbar")[0]
        self.arms = {
            arm: silo.plot(empty, empty, color=_ARM_COLOURS[arm], linewidth=3.0, solid_capstyle="round",
                           zorder=4, gid=f"arm{arm}")[0]
            for arm in (1, 2)
        }
        self.hook = silo.plot(empty, empty, marker="o", color="black", markersize=4, linestyle="none",
                              zorder=5, gid="hook")[0]
        self.hanging = silo.plot(empty, empty, marker="v", color=_LOCKED_COLOUR, markersize=6, linestyle="none",
                                 zorder=6, gid="hanging_point")[0]
        # over the wall's line and the arms, so that a tip resting on the wall shows its mark
        self.wall_marks = silo.plot(empty, empty, marker="D", markersize=4, color=WALL_HIT_COLOUR,
                                    markeredgecolor="black", markeredgewidth=0.5, linestyle="none", zorder=6,
                                    gid="wall_hit")[0]
        self.wall_flash = silo.plot(empty, empty, marker="o", markersize=14, markerfacecolor="none",
                                    markeredgecolor=WALL_HIT_COLOUR, markeredgewidth=2.0, linestyle="none",
                                    zorder=6, gid="wall_flash")[0]
        self.trails: dict[str, Line2D] = {}
        if self._trace is not None:
            colours = {"hook": "0.3", "tip1": _ARM_COLOURS[1], "tip2": _ARM_COLOURS[2]}
            self.trails = {
                name: silo.plot(empty, empty, color=colour, linewidth=0.8, alpha=0.6, zorder=2,
                                gid=f"trace_{name}")[0]
                for name, colour in colours.items()
            }
        # The clock is the silo panel's title: inside the panel it would cross the walls,
        # the roof or, with a wide swing, the cable. A placeholder text lets the first
        # full draw reserve its height.
        self.clock = silo.set_title("t = 0.00 s", fontsize=10)
        self.clock.set_gid("clock")
        self.cursor = history.axvline(float(self.result.time[0]), color="black", linewidth=0.8, gid="cursor")
        self.dots = history.plot(empty, empty, marker="o", markersize=4, linestyle="none", color="black",
                                 zorder=5, gid="now")[0]
        return [*self.trails.values(), self.cable, self.body, self.crossbar, *self.arms.values(), self.hook,
                self.hanging, self.wall_marks, self.wall_flash, self.clock, self.cursor, self.dots]

    def set_time_resolution(self, step: float) -> None:
        """Print the clock to enough decimals that successive frames ``step`` s apart differ."""
        self._decimals = max(2, int(math.ceil(-math.log10(step) - 1e-12)))

    def update(self, time: float, state: np.ndarray) -> list[Artist]:
        """Move every moving artist to ``state`` at ``time``.

        Parameters
        ----------
        time : float
            s.
        state : ndarray, shape (8,) or (4,)
            ``theta, psi, alpha1, alpha2`` (rad), rates optional.

        Returns
        -------
        list of Artist
            The artists that changed, to be redrawn.
        """
        points = _points(self.result, state[:4], np.array(time))
        hook = points["hook"]
        top = float(_hanging_point(self.result, np.array(time)))
        self.cable.set_data([top, hook[0]], [0.0, hook[1]])
        self.hook.set_data([hook[0]], [hook[1]])
        self.hanging.set_data(*(([top], [0.0]) if self._trolley else ([], [])))
        self.body.set_data([hook[0], points["hinge_depth"][0]], [hook[1], points["hinge_depth"][1]])
        self.crossbar.set_data([points["hinge2"][0], points["hinge1"][0]],
                               [points["hinge2"][1], points["hinge1"][1]])
        for arm in (1, 2):
            hinge, tip = points[f"hinge{arm}"], points[f"tip{arm}"]
            self.arms[arm].set_data([hinge[0], tip[0]], [hinge[1], tip[1]])
            locked = _on_stop(self.robot, float(state[1 + arm]))
            self.arms[arm].set_color(_LOCKED_COLOUR if locked else _ARM_COLOURS[arm])
        if self._trace is not None:
            # The samples inside the trailing window, then the exact present point, so
            # the trail ends where the robot is even between samples.
            first = np.searchsorted(self.result.time, time - self._trace.seconds, side="left")
            last = np.searchsorted(self.result.time, time, side="right")
            for name, line in self.trails.items():
                path = np.vstack([getattr(self._trace, name)[first:last], points[name]])
                line.set_data(path[:, 0], path[:, 1])
        done = self._hit_times <= time
        recent = done & (self._hit_times >= time - WALL_FLASH)
        self.wall_marks.set_data(*self._hit_points[done].T)
        self.wall_flash.set_data(*self._hit_points[recent].T)
        self.clock.set_text(f"t = {time:.{self._decimals}f} s")
        self.cursor.set_xdata([time, time])
        self.dots.set_data([time, time], np.rad2deg([state[0], state[1]]))
        return self.moving


# ----------------------------------------------------------------------------
# The public functions
# ----------------------------------------------------------------------------


def animate(result: SimulationResult, path: str | os.PathLike, *, silo: Silo | None = None,
            fps: float = 25.0, speed: float = 1.0, max_frames: int | None = None,
            trace_seconds: float | None = None,
            progress: Callable[[int, int], None] | None = None) -> pathlib.Path:
    """Write an animation of the robot swinging in its silo, beside its time histories.

    Parameters
    ----------
    result : SimulationResult
        From :func:`siro.simulation.simulate` or :func:`siro.simulation.read_result`.
    path : path-like
        ``.gif`` (Pillow, always available) or ``.mp4`` (H.264 through the ffmpeg of
        the ``imageio-ffmpeg`` package, ``pip install "siro[video]"``). Written
        atomically: a reader never sees a half-written file.
    silo : Silo, optional
        Where to draw a free-space result (default: the built-in silo); a result that
        ran in a silo is drawn in it, and another silo is refused (:func:`drawn_silo`).
    fps : float
        Playback frames per second, 1/s. A GIF stores delays in whole hundredths of a
        second and many viewers slow down delays under 0.02 s, so keep a GIF's fps at
        50 or below, ideally a divisor of 100.
    speed : float
        Simulated seconds per second of playback: frames are taken every
        ``speed / fps`` simulated seconds, interpolating the states (1: real time,
        0.5: slow motion at half speed).
    max_frames : int, optional
        At most this many frames (a quick preview); the animation then ends early.
    trace_seconds : float, optional
        Draw the paths of the hook and the arm tips over this many past simulated
        seconds, s.
    progress : callable, optional
        ``progress(frames_done, frames)``, called after each frame.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ValueError
        If the extension is not one of :data:`EXTENSIONS`, a number is out of range or
        ``silo`` is not the result's; nothing is written.
    RuntimeError
        If an MP4 is asked for and ``imageio-ffmpeg`` is not installed, or ffmpeg fails.
    """
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    # Refuse before any work, so that a mistyped name costs nothing and writes nothing.
    if suffix not in EXTENSIONS:
        raise ValueError(f"path = {str(path)!r}: the extension must be one of {', '.join(EXTENSIONS)}")
    container = suffix[1:]
    check_video(fps, container=container)
    if suffix == ".mp4":
        ffmpeg_executable()
    times = frame_times(result, fps, speed, max_frames)
    check_video(fps, container=container, frames=len(times))
    drawn = drawn_silo(result, silo)
    states = _interpolate(result, times)
    note = "" if speed == 1 else f", played at {speed:g}x"
    scene = _Scene(result, drawn, trace_seconds, animated=True, title_note=note)
    scene.set_time_resolution(speed / fps)
    canvas = scene.figure.canvas
    # One full draw lays the figure out and renders everything static; the animated
    # artists are left out of it, and each frame pastes this background back and draws
    # only them on top.
    canvas.draw()
    background = canvas.copy_from_bbox(scene.figure.bbox)
    with atomic_path(path) as temporary:
        sink = video_writer(temporary, fps, canvas.get_width_height(), container=container)
        try:
            for done, (time, state) in enumerate(zip(times, states), start=1):
                canvas.restore_region(background)
                for artist in scene.update(float(time), state):
                    scene.figure.draw_artist(artist)
                sink.add(np.asarray(canvas.buffer_rgba()))
                if progress is not None:
                    progress(done, len(times))
            sink.close()
        except BaseException:
            sink.abort()
            raise
    return path


def still(result: SimulationResult, path: str | os.PathLike | None, *, time: float,
          silo: Silo | None = None, trace_seconds: float | None = None) -> Figure:
    """One frame of :func:`animate`, at a chosen instant, for a report.

    Parameters
    ----------
    result : SimulationResult
    path : path-like or None
        If given, the frame is written there as PNG (atomically).
    time : float
        The instant shown, s, within the result's time span; the state is interpolated
        between samples.
    silo : Silo, optional
        Where to draw a free-space result, as in :func:`animate`.
    trace_seconds : float, optional
        Paths of the hook and the arm tips over this many past seconds, s.

    Returns
    -------
    matplotlib.figure.Figure
        The frame (not registered with pyplot, so it needs no closing).

    Raises
    ------
    ValueError
        If ``time`` lies outside the result, a length is out of range or ``silo`` is
        not the result's.
    """
    start, end = float(result.time[0]), float(result.time[-1])
    if not (start <= time <= end):
        raise ValueError(f"time = {time!r} s: outside the result, which spans {start:g} to {end:g} s")
    scene = _Scene(result, drawn_silo(result, silo), trace_seconds, animated=False)
    state = _interpolate(result, np.array([float(time)]))[0]
    scene.update(float(time), state)
    if path is not None:
        with atomic_path(path) as temporary:
            scene.figure.savefig(temporary, dpi=_STILL_DPI, format="png")
    return scene.figure
