"""Offscreen pictures of a MuJoCo run: an MP4 of the motion or a PNG still.

MuJoCo's renderer needs an OpenGL context without a display: ``MUJOCO_GL=egl``
(Mesa's EGL with its software rasteriser works without a GPU; Debian packages
``libegl1 libegl-mesa0 libgl1-mesa-dri``) or ``MUJOCO_GL=osmesa`` (``libosmesa6``).
The variable is read when mujoco is imported, so the command sets it first
(:mod:`siro.cli.render`). The half of the silo wall nearer the camera is in a
geom group that is not drawn: the wall is cut away.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import Callable

import mujoco
import numpy as np

from siro._files import atomic_path
from siro._video import check_video, ffmpeg_executable, video_writer
from siro.engines.mujoco.files import read_state3d, rebuild_description
from siro.engines.mujoco.model import HIDDEN_GROUP, build_spec

#: Camera: looking along +y at the top platform, slightly from above.
CAMERA_AZIMUTH, CAMERA_ELEVATION = 90.0, -12.0


def _camera(model: mujoco.MjModel, data: mujoco.MjData) -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    top = data.xpos[model.body("top").id]
    bodies = {model.body(i).name for i in range(model.nbody)}
    lowest = data.xpos[model.body("bottom").id] if "bottom" in bodies else top
    camera.lookat[:] = (0.0, 0.0, 0.5 * (top[2] + lowest[2]) - 0.6)
    camera.distance = 7.5 + 0.5 * abs(top[2] - lowest[2])
    camera.azimuth, camera.elevation = CAMERA_AZIMUTH, CAMERA_ELEVATION
    return camera


def render(result3d: str | os.PathLike, out: str | os.PathLike, *, fps: float = 30.0, width: int = 640,
           height: int = 480, time: float | None = None,
           progress: Callable[[int, int], None] | None = None) -> int:
    """Render a 3-D state file (``FILE.3d.nc``) to ``out``.

    Parameters
    ----------
    result3d : str or os.PathLike
        Written by :func:`siro.engines.mujoco.files.write_run`.
    out : str or os.PathLike
        ``.mp4`` (the whole run at ``fps``, real time) or ``.png`` (one frame).
    fps : float
        Frames per second of the video, Hz.
    width, height : int
        Pixels.
    time : float, optional
        The instant of a PNG still, s (default: the end of the run).
    progress : callable, optional
        ``progress(frames_done, frames)``, called after each rendered frame.

    Returns
    -------
    int
        Frames written.

    Raises
    ------
    ValueError
        For a bad file, extension, size or time, naming it.
    """
    out = pathlib.Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".mp4", ".png"):
        raise ValueError(f"out = {str(out)!r}: the extension must be .mp4 or .png")
    if not (16 <= width <= 1280 and 16 <= height <= 960):
        raise ValueError(f"size = {width}x{height}: width must lie in [16, 1280] and height in [16, 960] pixels")
    if suffix == ".mp4":
        check_video(fps, container="mp4")
        ffmpeg_executable()  # before the frames are rendered, not after
    state = read_state3d(result3d)
    robot, body, silo = rebuild_description(state)
    spec, _ = build_spec(robot, body, state.settings, silo)
    model = spec.compile()
    data = mujoco.MjData(model)
    if suffix == ".png":
        at = state.time[-1] if time is None else time
        if not (state.time[0] <= at <= state.time[-1]):
            raise ValueError(f"time = {at!r}: must lie in the run, [{state.time[0]}, {state.time[-1]}] s")
        indices = [int(np.argmin(np.abs(state.time - at)))]
    else:
        check_video(fps, container="mp4", frames=int((state.time[-1] - state.time[0]) * fps) + 1)
        frame_times = np.arange(state.time[0], state.time[-1] + 1e-9, 1.0 / fps)
        indices = [int(i) for i in np.searchsorted(state.time, frame_times).clip(0, len(state.time) - 1)]
    options = mujoco.MjvOption()
    options.geomgroup[HIDDEN_GROUP] = 0
    with mujoco.Renderer(model, height, width) as renderer:
        frames = []
        for index in indices:
            data.qpos[:] = state.qpos[index]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=_camera(model, data), scene_option=options)
            frames.append(renderer.render().copy())
            if progress is not None:
                progress(len(frames), len(indices))
    if suffix == ".png":
        from PIL import Image

        with atomic_path(out) as temporary:
            Image.fromarray(frames[0]).save(temporary, format="PNG")
    else:
        with atomic_path(out) as temporary:
            writer = video_writer(temporary, fps, (width, height), container="mp4", channels=3)
            try:
                for frame in frames:
                    writer.add(frame)
                writer.close()
            except BaseException:
                writer.abort()
                raise
    return len(frames)
