"""Writing frames (RGB uint8 arrays) as video files, atomically: GIF with pillow, MP4 (H.264) through the
``ffmpeg`` program.  Used by :mod:`dipc.animation`.

GIF: each frame quantised to 64 colours (median cut, no dither), looping; a GIF stores frame delays
in whole hundredths of a second (see :data:`GIF_MAX_FPS`).  MP4: a fragmented MP4 written by ffmpeg
to its standard output, so that it lands in the temporary file of :func:`dipc.io.atomic_write`.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterable
from pathlib import Path

import numpy as np

__all__ = ["GIF_MAX_FPS", "write_gif", "write_mp4", "ffmpeg_path"]

#: Highest frame rate of a GIF (delays are whole hundredths of a second; shorter than 2 are slowed).
GIF_MAX_FPS = 50


def write_gif(frames: Iterable[np.ndarray], path: str | Path, fps: float) -> int:
    """Write ``frames`` as an endlessly looping GIF at ``fps`` (atomically); returns the frame count."""
    from PIL import Image

    from .io import atomic_write

    images = [
        Image.fromarray(f).quantize(colors=64, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        for f in frames
    ]
    if not images:
        raise ValueError("an animation needs at least one frame")
    duration = 1000.0 / fps

    def write(fh) -> None:
        images[0].save(fh, format="GIF", save_all=True, append_images=images[1:], duration=duration, loop=0)

    atomic_write(path, write, mode="wb")
    return len(images)


def ffmpeg_path() -> str | None:
    """The ``ffmpeg`` program on ``PATH``, or None."""
    return shutil.which("ffmpeg")


def write_mp4(frames: Iterable[np.ndarray], path: str | Path, fps: float) -> int:
    """Write ``frames`` as an H.264 MP4 through ffmpeg (atomically); returns the frame count.

    Raises ``RuntimeError`` when ffmpeg is missing or fails.
    """
    from .io import atomic_write

    exe = ffmpeg_path()
    if exe is None:
        raise RuntimeError("writing MP4 needs the ffmpeg program, which is not on PATH; write a .gif instead")
    it = iter(frames)
    first = next(it, None)
    if first is None:
        raise ValueError("an animation needs at least one frame")
    h, w = first.shape[:2]
    cmd = [exe, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}"]
    cmd += ["-r", f"{fps:g}", "-i", "pipe:0", "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p"]
    cmd += ["-movflags", "frag_keyframe+empty_moov", "-f", "mp4", "pipe:1"]
    count = 0

    def write(fh) -> None:
        nonlocal count
        proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=fh, stderr=subprocess.PIPE)
        try:
            for f in _chain(first, it):
                proc.stdin.write(np.ascontiguousarray(f, dtype=np.uint8).tobytes())
                count += 1
            proc.stdin.close()
        except BrokenPipeError:
            pass
        err = proc.stderr.read().decode(errors="replace").strip()
        if proc.wait() != 0:
            raise RuntimeError(f"ffmpeg failed: {err.splitlines()[-1] if err else 'exit ' + str(proc.returncode)}")

    atomic_write(path, write, mode="wb")
    return count


def _chain(first, rest):
    yield first
    yield from rest
