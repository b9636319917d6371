"""The animation of the reproduction: the nominal run of the three controllers side by side
(``nominal.gif``, embedded in the report), drawn by :mod:`dipc.animation` from the runs' samples."""

from __future__ import annotations

from pathlib import Path

from .studies import Config, Run, find

__all__ = ["ANIMATION", "ANIMATION_CAPTION", "ANIMATION_SECONDS", "make_animation"]

#: File name of the animation in the output folder.
ANIMATION = "nominal.gif"
#: Simulated seconds shown (the transient; every controller is still afterwards), at 10 frames/s in real time.
ANIMATION_SECONDS = 10.0
ANIMATION_FPS = 10.0
_LABELS = {"dbsmc": "DB-SMC", "lqr": "LQR", "smc": "SMC"}
ANIMATION_CAPTION = (
    "Nominal run (x0 = 0, phi1 = pi/12, phi2 = 0.1 rad), DB-SMC, LQR and SMC side by side: the first "
    f"{ANIMATION_SECONDS:g} s in real time, {ANIMATION_FPS:g} frames/s from the runs' samples; cart and "
    "links to scale, force arrow and value."
)


def make_animation(runs: list[Run], cfg: Config, out_dir: Path) -> list[str]:
    """Write :data:`ANIMATION` into ``out_dir``; returns the file names written."""
    from ..animation import animate

    results = [find(runs, "nominal", c, "nominal").result for c in _LABELS]
    animate(
        results,
        Path(out_dir) / ANIMATION,
        fps=ANIMATION_FPS,
        speed=1.0,
        labels=list(_LABELS.values()),
        panel_width=300,
        t_end=min(ANIMATION_SECONDS, cfg.t_sim),
    )
    return [ANIMATION]
