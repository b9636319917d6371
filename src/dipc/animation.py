"""Animations of runs: the cart and both links to scale, the time, the force; GIF (pillow) or MP4 (ffmpeg).

Frames come from the run's own samples, never from a new simulation: frame ``j`` shows the
simulated time ``tau_j = j * speed / fps`` with the sample nearest to it (``t_k = k dt``), so a run
of horizon ``T`` gives ``floor(T * fps / speed) + 1`` frames.  Several runs (for example several
controllers from the same start) are drawn side by side, one panel each, on a common scale; a run
that ended early (a fall) stays on its last sample with its status in the panel title.

What is drawn, in metres: the track at the height of the cart's bottom; the track limits (vertical
red lines) where a run had one; the cart (a ``CART_WIDTH`` x ``CART_HEIGHT`` box: the model has no
cart dimensions, so this size is a symbol); the links from the pivot on the cart's top, link 1 of
length ``L1`` at ``phi1`` and link 2 of length ``L2`` at ``phi2`` (absolute angles from upright,
positive towards +x); the applied force as an arrow from the cart's side whose length is
``u / u_scale * (L1 + L2) / 2`` (``u_scale``: the largest ``u_max`` of the runs, or else the largest
``|u|`` among them, common to all panels) and its value in N.

GIF: each frame quantised to 64 colours (median cut, no dither) and written by pillow; a GIF stores
frame delays in whole hundredths of a second, so ``fps`` is limited to :data:`GIF_MAX_FPS` (browsers
slow shorter delays down) and plays exactly when it divides 100.  MP4: H.264 through the ``ffmpeg``
program (:func:`ffmpeg_path`), a fragmented MP4 written atomically.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .params import DIPCParams
from .video import GIF_MAX_FPS, ffmpeg_path, write_gif, write_mp4

__all__ = [
    "CART_WIDTH",
    "CART_HEIGHT",
    "GIF_MAX_FPS",
    "MAX_FRAMES",
    "Track",
    "track_of",
    "frame_times",
    "sample_indices",
    "link_points",
    "Scene",
    "scene_for",
    "render_frames",
    "write_gif",
    "write_mp4",
    "ffmpeg_path",
    "animate",
    "check_animation_settings",
]

#: Drawn cart size [m] (a symbol: the model has no cart dimensions).
CART_WIDTH = 0.16
CART_HEIGHT = 0.08
#: Upper bound on the frames of one animation (a bounded job).
MAX_FRAMES = 20_000
_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


@dataclass(frozen=True)
class Track:
    """What one panel shows: the samples of a run and how it ended."""

    label: str
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    params: DIPCParams
    status: str = "ok"
    t_fail: float | None = None
    track_limit: float | None = None
    u_max: float | None = None


def track_of(result, label: str | None = None) -> Track:
    """A :class:`Track` from a :class:`dipc.SimResult`."""
    s = result.settings
    return Track(
        label=label or result.controller,
        t=np.asarray(result.t, dtype=np.float64),
        x=np.asarray(result.x, dtype=np.float64),
        u=np.asarray(result.u, dtype=np.float64),
        params=result.params,
        status=result.status,
        t_fail=result.t_fail,
        track_limit=s.get("track_limit"),
        u_max=s.get("u_max"),
    )


def frame_times(t_end: float, fps: float, speed: float = 1.0) -> np.ndarray:
    """Simulated times of the frames: ``j * speed / fps`` for ``j = 0 .. floor(t_end * fps / speed)``."""
    n = int(math.floor(t_end * fps / speed + 1e-9)) + 1
    return np.arange(n) * (speed / fps)


def sample_indices(t: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Index of the sample of ``t`` nearest to each of ``times`` (the last one past the end)."""
    if t.size < 2:
        return np.zeros(times.shape, dtype=np.intp)
    dt = float(t[1] - t[0])
    return np.clip(np.rint((times - t[0]) / dt).astype(np.intp), 0, t.size - 1)


def link_points(x, params: DIPCParams) -> tuple[np.ndarray, np.ndarray]:
    """``(xs, ys)`` of the pivot, the middle joint and the tip [m] for state ``x`` (pivot at height 0)."""
    x0, phi1, phi2 = float(x[0]), float(x[2]), float(x[4])
    jx, jy = x0 + params.L1 * math.sin(phi1), params.L1 * math.cos(phi1)
    tx, ty = jx + params.L2 * math.sin(phi2), jy + params.L2 * math.cos(phi2)
    return np.array([x0, jx, tx]), np.array([0.0, jy, ty])


class Scene:
    """An off-screen figure with one panel per track; :meth:`frame` draws one instant as RGB pixels.

    Parameters
    ----------
    params : sequence of DIPCParams
        The plant of each panel (link lengths).
    labels : sequence of str
        Panel titles.
    x_range : (float, float)
        Horizontal extent [m], common to all panels.
    track_limits : sequence of float or None
        Track half-length of each panel (drawn when set).
    u_scale : float
        Force at which the arrow is ``(L1 + L2) / 2`` long [N].
    panel_width : int
        Width of one panel [px] (the height follows from the scale).
    """

    def __init__(
        self,
        params: Sequence[DIPCParams],
        labels: Sequence[str],
        *,
        x_range: tuple[float, float],
        track_limits: Sequence[float | None] | None = None,
        u_scale: float = 1.0,
        panel_width: int = 400,
        dpi: int = 100,
    ) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        n = len(params)
        reach = max(p.L1 + p.L2 for p in params)
        y_range = (-CART_HEIGHT - 0.1 * reach, reach * 1.08)
        xw, yw = x_range[1] - x_range[0], y_range[1] - y_range[0]
        self.u_scale = float(u_scale) if u_scale > 0 else 1.0
        head = 0.45  # inches above the axes for the titles
        w_in = panel_width / dpi
        h_in = w_in * yw / xw + head + 0.15
        # even pixel sizes (H.264 with yuv420p needs them)
        width = 2 * round(n * w_in * dpi / 2)
        height = 2 * round(h_in * dpi / 2)
        self.fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.fig.subplots_adjust(left=0.01, right=0.99, bottom=0.15 / h_in, top=1 - head / h_in, wspace=0.04)
        self.time_text = self.fig.text(0.01, 0.99, "", ha="left", va="top", fontsize=9, animated=True)
        self._background = None  # the static pixels (blitting), redrawn when a title changes
        self.params = list(params)
        self.labels = list(labels)
        self.axes, self.cart, self.links, self.arrows, self.u_texts = [], [], [], [], []
        limits = list(track_limits) if track_limits is not None else [None] * n
        for i in range(n):
            self._panel(i, n, x_range, y_range, limits[i])

    def _panel(self, i, n, x_range, y_range, track_limit) -> None:
        from matplotlib.patches import FancyArrowPatch, Rectangle

        ax = self.fig.add_subplot(1, n, i + 1)
        ax.set_xlim(*x_range)
        ax.set_ylim(*y_range)
        ax.set_aspect("equal")
        ax.set_yticks([])
        ax.tick_params(axis="x", labelsize=7, pad=1)
        ax.set_title(self.labels[i], fontsize=9, pad=3)
        ax.axhline(-CART_HEIGHT, color="0.4", lw=1.0)
        if track_limit is not None:
            for s in (-1.0, 1.0):
                ax.axvline(s * track_limit, color="#d62728", lw=1.2, ls="--")
        colour = _COLOURS[i % len(_COLOURS)]
        cart = Rectangle((0.0, -CART_HEIGHT), CART_WIDTH, CART_HEIGHT, fc="0.75", ec="0.2", lw=1.0, animated=True)
        ax.add_patch(cart)
        (links,) = ax.plot([], [], "-o", color=colour, lw=3.0, ms=4.0, mfc="k", mec="k", solid_capstyle="round")
        links.set_animated(True)
        arrow = FancyArrowPatch((0, 0), (0, 0), arrowstyle="-|>", mutation_scale=10, color="#ff7f0e", lw=2.0)
        arrow.set_animated(True)
        ax.add_patch(arrow)
        u_text = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=8, ha="left", va="top", animated=True)
        self.axes.append(ax)
        self.cart.append(cart)
        self.links.append(links)
        self.arrows.append(arrow)
        self.u_texts.append(u_text)

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` of a frame [px]."""
        w, h = self.canvas.get_width_height()
        return int(w), int(h)

    def frame(self, states, forces, t: float, titles: Sequence[str] | None = None, note: str = "") -> np.ndarray:
        """The pixels ``(height, width, 3)`` uint8 of one instant: one state (6,) and force [N] per panel."""
        for i, (x, u) in enumerate(zip(states, forces)):
            p = self.params[i]
            xs, ys = link_points(x, p)
            self.cart[i].set_x(xs[0] - CART_WIDTH / 2)
            self.links[i].set_data(xs, ys)
            length = float(np.clip(u / self.u_scale, -1.5, 1.5)) * (p.L1 + p.L2) / 2
            side = math.copysign(CART_WIDTH / 2, length) if length else 0.0
            y = -CART_HEIGHT / 2
            self.arrows[i].set_positions((xs[0] + side, y), (xs[0] + side + length, y))
            self.u_texts[i].set_text(f"u = {u:+.1f} N")
        if titles is not None and list(titles) != self.labels:
            self.labels = list(titles)
            for ax, title in zip(self.axes, titles):
                ax.set_title(title, fontsize=9, pad=3)
            self._background = None
        self.time_text.set_text(f"t = {t:6.2f} s{note}")
        if self._background is None:
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
        else:
            self.canvas.restore_region(self._background)
        for i, ax in enumerate(self.axes):
            for artist in (self.cart[i], self.links[i], self.arrows[i], self.u_texts[i]):
                ax.draw_artist(artist)
        self.fig.draw_artist(self.time_text)
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()

    def close(self) -> None:
        self.fig.clear()


def scene_for(tracks: Sequence[Track], panel_width: int) -> Scene:
    """The :class:`Scene` of ``tracks``: a common x range over every cart position (plus the reach of
    the links and the track limits) and a common force scale."""
    reach = max(tr.params.L1 + tr.params.L2 for tr in tracks) + CART_WIDTH / 2
    lo = min(float(np.min(tr.x[:, 0])) for tr in tracks) - reach
    hi = max(float(np.max(tr.x[:, 0])) for tr in tracks) + reach
    limits = [tr.track_limit for tr in tracks]
    for lim in limits:
        if lim is not None:
            lo, hi = min(lo, -1.03 * lim), max(hi, 1.03 * lim)
    u_maxes = [tr.u_max for tr in tracks if tr.u_max is not None]
    u_scale = max(u_maxes) if u_maxes else max(float(np.max(np.abs(tr.u))) for tr in tracks)
    return Scene(
        [tr.params for tr in tracks],
        [tr.label for tr in tracks],
        x_range=(lo, hi),
        track_limits=limits,
        u_scale=u_scale,
        panel_width=panel_width,
    )


def _title(tr: Track, t: float) -> str:
    if tr.t_fail is not None and t >= tr.t_fail - 1e-12:
        return f"{tr.label}: {tr.status} at {tr.t_fail:.2f} s"
    return tr.label


def render_frames(
    tracks: Sequence[Track],
    *,
    fps: float = 25.0,
    speed: float = 1.0,
    panel_width: int = 400,
    progress: bool = False,
    t_end: float | None = None,
) -> Iterator[np.ndarray]:
    """The frames (RGB uint8 arrays) of ``tracks`` side by side, taken from their samples (up to
    ``t_end`` [s] when given, else to the end of the longest run)."""
    from .progress import progress as bar

    times = frame_times(_end(tracks, t_end), fps, speed)
    idx = [sample_indices(tr.t, times) for tr in tracks]
    scene = scene_for(tracks, panel_width)
    note = "" if speed == 1.0 else f"  (playback x{speed:g})"
    try:
        for j in bar(range(times.size), total=times.size, desc="frames", enabled=progress):
            states = [tr.x[k[j]] for tr, k in zip(tracks, idx)]
            forces = [float(tr.u[k[j]]) for tr, k in zip(tracks, idx)]
            titles = [_title(tr, float(tr.t[k[j]])) for tr, k in zip(tracks, idx)]
            yield scene.frame(states, forces, float(times[j]), titles, note)
    finally:
        scene.close()


def _end(tracks: Sequence[Track], t_end: float | None) -> float:
    end = max(float(tr.t[-1]) for tr in tracks)
    if t_end is None:
        return end
    if not (math.isfinite(t_end) and t_end >= 0):
        raise ValueError(f"t_end must be a non-negative number, got {t_end!r}")
    return min(end, float(t_end))


def check_animation_settings(path: str | Path, fps: float, speed: float, t_end: float | None = None) -> str:
    """Validate the output format, ``fps``, ``speed`` (and the frame count for ``t_end``); returns ``"gif"``
    or ``"mp4"``.  ``ValueError`` names the setting."""
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in ("gif", "mp4"):
        raise ValueError(f"animation output must end in .gif or .mp4, got {str(path)!r}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: must be a positive number, got {fps!r}")
    if fmt == "gif" and fps > GIF_MAX_FPS:
        raise ValueError(f"fps: a GIF plays at most {GIF_MAX_FPS} frames/s (delays in 1/100 s), got {fps:g}")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: must be a positive number, got {speed!r}")
    if fmt == "mp4" and ffmpeg_path() is None:
        raise RuntimeError("writing MP4 needs the ffmpeg program, which is not on PATH; write a .gif instead")
    if t_end is not None and frame_times(t_end, fps, speed).size > MAX_FRAMES:
        raise ValueError(
            f"fps: {t_end:g} s at {fps:g} frames/s and speed {speed:g} exceeds {MAX_FRAMES} frames; lower fps or raise speed"
        )
    return fmt


def animate(
    results: Sequence,
    path: str | Path,
    *,
    fps: float = 25.0,
    speed: float = 1.0,
    labels: Sequence[str] | None = None,
    panel_width: int = 400,
    progress: bool = False,
    t_end: float | None = None,
) -> int:
    """Animate one or several runs (:class:`dipc.SimResult`) side by side into ``path`` (.gif or .mp4).

    Returns the number of frames, ``floor(T * fps / speed) + 1`` for the longest horizon ``T``
    (or ``t_end``, when it is shorter).
    """
    if not results:
        raise ValueError("animate needs at least one run")
    if labels is not None and len(labels) != len(results):
        raise ValueError(f"labels: {len(labels)} labels for {len(results)} runs")
    tracks = [track_of(r, None if labels is None else labels[i]) for i, r in enumerate(results)]
    end = _end(tracks, t_end)
    fmt = check_animation_settings(path, fps, speed, end)
    frames = render_frames(tracks, fps=fps, speed=speed, panel_width=panel_width, progress=progress, t_end=end)
    return write_gif(frames, path, fps) if fmt == "gif" else write_mp4(frames, path, fps)
