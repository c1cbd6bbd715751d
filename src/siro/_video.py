"""Frames to a video file: a looping GIF (Pillow) or an H.264 MP4 (ffmpeg through a pipe).

Shared by the 2-D animation and the MuJoCo rendering, so both encode alike. A writer
takes RGBA or RGB frames as arrays of shape (height, width, 3 or 4), uint8; ``close``
finishes the file, ``abort`` drops it. Write to a temporary path and rename
(:func:`siro._files.atomic_path`): a reader never sees half a video.
"""

from __future__ import annotations

import pathlib
import subprocess
import tempfile

import numpy as np
from PIL import Image

__all__ = ["GifWriter", "Mp4Writer", "VideoUnavailable", "VideoWriter", "check_video", "ffmpeg_executable", "video_writer"]

class VideoUnavailable(RuntimeError):
    """The optional video encoder (the ``video`` extra) is not installed."""


#: Highest frame rate of each container, 1/s: a GIF stores delays in whole hundredths
#: of a second; 240 is beyond any display an MP4 plays on.
MAX_FPS = {"gif": 100.0, "mp4": 240.0}
#: Most frames of each container: a GIF is assembled in memory (about 0.5 MB a frame at
#: 960 x 540), an MP4 is streamed to ffmpeg.
MAX_FRAMES = {"gif": 3000, "mp4": 200_000}


class GifWriter:
    """Collects frames and writes them as a looping GIF with Pillow."""

    def __init__(self, path: pathlib.Path, fps: float) -> None:
        self.path = path
        self.fps = fps
        self.frames: list[Image.Image] = []

    def add(self, rgba: np.ndarray) -> None:
        # Quantise now, one adaptive palette per frame: a palette fixed from the first
        # frame would lose colours that appear only later (a red locked arm), and a
        # paletted frame keeps a quarter of the memory of an RGBA one until the save.
        # Fast octree rather than median cut: about 4 ms a frame instead of 30, and the
        # flat colours of a line drawing lose nothing by it.
        image = Image.fromarray(rgba[..., :3])
        self.frames.append(image.quantize(colors=256, method=Image.Quantize.FASTOCTREE,
                                          dither=Image.Dither.NONE))

    def close(self) -> None:
        first, *rest = self.frames
        # GIF delays are whole centiseconds; Pillow rounds the millisecond value.
        first.save(self.path, format="GIF", save_all=True, append_images=rest,
                   duration=1000.0 / self.fps, loop=0)

    def abort(self) -> None:
        self.frames.clear()


class Mp4Writer:
    """Streams frames to ffmpeg (H.264 in MP4) as raw RGBA (or RGB: ``channels=3``) through a pipe."""

    def __init__(self, path: pathlib.Path, fps: float, size: tuple[int, int], *, channels: int = 4) -> None:
        ffmpeg = ffmpeg_executable()
        pixel_format = {3: "rgb24", 4: "rgba"}[channels]
        width, height = size
        # ffmpeg's messages go to a file, not a pipe: a pipe nobody reads while we feed
        # frames could fill and stall both processes.
        self._log = tempfile.TemporaryFile()
        command = [
            ffmpeg, "-y", "-loglevel", "error", "-nostats",
            "-f", "rawvideo", "-pix_fmt", pixel_format, "-s", f"{width}x{height}", "-r", f"{fps:g}", "-i", "-",
            # 4:2:0 needs even sides; pad by a pixel rather than fail on odd ones.
            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-c:v", "libx264", "-pix_fmt", "yuv420p", "-preset", "medium", "-crf", "23",
            "-movflags", "+faststart",
            # The temporary file ends in .tmp: name the container, ffmpeg cannot guess it.
            "-f", "mp4", str(path),
        ]
        self._process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                         stderr=self._log)

    def add(self, rgba: np.ndarray) -> None:
        try:
            self._process.stdin.write(np.ascontiguousarray(rgba).tobytes())
        except BrokenPipeError:
            self._fail()

    def close(self) -> None:
        try:
            self._process.stdin.close()
        except BrokenPipeError:
            # ffmpeg has already exited; its status and log say why.
            pass
        if self._process.wait() != 0:
            self._fail()
        self._log.close()

    def abort(self) -> None:
        if self._process.poll() is None:
            self._process.kill()
        self._process.wait()
        self._log.close()

    def _fail(self) -> None:
        self._process.wait()
        self._log.seek(0)
        message = self._log.read().decode(errors="replace").strip().splitlines()
        self._log.close()
        raise RuntimeError(f"ffmpeg failed to write the MP4: {message[-1] if message else 'no message'}")


def ffmpeg_executable() -> str:
    """The ffmpeg of the ``imageio-ffmpeg`` package; :class:`VideoUnavailable` with the fix when it is missing."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise VideoUnavailable('writing .mp4 needs ffmpeg: pip install -e ".[video]" in a clone of siro '
                               '(pip install "siro[video]" otherwise), or write a .gif') from None
    return imageio_ffmpeg.get_ffmpeg_exe()


VideoWriter = GifWriter | Mp4Writer


def check_video(fps: float, *, container: str, frames: int = 0) -> None:
    """Refuse, before any frame is drawn, a frame rate or a frame count the container cannot take.

    Raises
    ------
    ValueError
        ``fps = ...: must lie in (0, 100] for a GIF`` or ``frames = ...: ...``, one line.
    """
    name = container.upper()
    if not (fps > 0 and fps <= MAX_FPS[container]):  # NaN fails both
        raise ValueError(f"fps = {fps!r}: must lie in (0, {MAX_FPS[container]:g}] for {name} output")
    if frames > MAX_FRAMES[container]:
        raise ValueError(f"frames = {frames}: at most {MAX_FRAMES[container]:,} for {name} output; lower the "
                         "frame rate, raise the playback speed or show a shorter run")


def video_writer(path: pathlib.Path, fps: float, size: tuple[int, int], *, container: str,
                 channels: int = 4) -> VideoWriter:
    """A writer of ``container`` (``"gif"`` or ``"mp4"``) frames of ``size`` (width, height) px at ``fps``."""
    if container == "gif":
        return GifWriter(path, fps)
    return Mp4Writer(path, fps, size, channels=channels)
