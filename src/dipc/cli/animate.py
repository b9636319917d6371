"""``dipc animate``: runs drawn to scale as a GIF (pillow) or an MP4 (ffmpeg); several controllers side by side."""

from __future__ import annotations

import argparse
import copy

from .common import CLIError, check_output_path, nonnegative_int, path_arg, positive_float, positive_int
from .options import add_run_options, build_run, run_seed

#: Default frame rate of an animation [frames/s] (divides 100: exact GIF delays).
DEFAULT_FPS = 25.0


def controller_list(text: str) -> list[str]:
    """``"dbsmc,lqr"`` -> ``["dbsmc", "lqr"]``, each a controller that resolves
    (:func:`dipc.cli.options.controller_list`)."""
    from .options import controller_list as names_of

    try:
        return names_of(text)
    except CLIError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--controller: ")) from None


def add_animation_options(p, output_option: str = "--output") -> None:
    """``--fps``, ``--speed`` and ``--panel-width`` (shared with ``dipc simulate --animate``)."""
    p.add_argument(
        "--fps",
        type=positive_float,
        default=DEFAULT_FPS,
        help=f"frames per second of the video (default {DEFAULT_FPS:g})",
    )
    p.add_argument(
        "--speed",
        type=positive_float,
        default=1.0,
        help="playback speed: simulated seconds per second of video (default 1, real time)",
    )
    p.add_argument("--panel-width", type=positive_int, default=400, help="width of one panel [px] (default 400)")


def register(sub) -> None:
    p = sub.add_parser(
        "animate",
        help="draw runs to scale as a GIF or MP4",
        description="Simulate like 'dipc simulate' and draw the run to scale (cart, both links, the time, "
        "the force as an arrow, the track limits where set) into a GIF (pillow) or an MP4 (needs ffmpeg). "
        "--controller a,b,c draws several controllers from the same start side by side. Frames are taken "
        "from the run's samples (frame j shows the sample nearest to t = j * speed / fps).",
        epilog="Example: dipc animate --controller dbsmc,lqr,smc --phi1 0.2618 --phi2 0.1 --t-final 5 --output run.gif",
        conflict_handler="resolve",  # --controller below replaces the single-name option of add_run_options
    )
    add_run_options(p)
    p.add_argument(
        "--controller",
        type=controller_list,
        default=None,
        metavar="NAME[,NAME...]",
        help="control law(s), comma-separated, drawn side by side from the same start "
        "(default: none, or [controller] name in --config); --set applies to each",
    )
    p.add_argument(
        "--output",
        "--out",
        dest="output",
        metavar="FILE",
        type=path_arg("--output"),
        required=True,
        help="FILE.gif or FILE.mp4",
    )
    add_animation_options(p)
    p.add_argument(
        "--seed",
        type=nonnegative_int,
        default=None,
        help="seed of the sensor noise (--noise-std; default 0), the same for every controller",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(handler=run)


def check_animation_output(path: str, option: str, fps: float, speed: float, t_end: float | None = None) -> None:
    """Validate an animation path and its settings before any work (exit 2 with one line)."""
    from ..animation import check_animation_settings

    check_output_path(path, option, (".gif", ".mp4"))
    try:
        check_animation_settings(path, fps, speed, t_end)
    except ValueError as exc:
        msg = str(exc)
        raise CLIError(f"--{msg}" if msg.startswith(("fps", "speed")) else f"{option}: {msg}") from None
    except RuntimeError as exc:  # no ffmpeg for an MP4
        raise CLIError(f"{option}: {exc}") from None


def write_animation(results, path: str, args, option: str = "--output") -> int:
    """Animate ``results`` into ``path`` with the options of ``args``; errors become one line."""
    from ..animation import animate

    try:
        return animate(
            results,
            path,
            fps=args.fps,
            speed=args.speed,
            panel_width=args.panel_width,
            progress=not getattr(args, "quiet", False),
        )
    except ValueError as exc:
        raise CLIError(f"{option}: {exc}") from None
    except RuntimeError as exc:
        raise CLIError(f"{option}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    from ..sim import simulate

    check_animation_output(args.output, "--output", args.fps, args.speed)
    names = args.controller or [None]
    if len(set(names)) != len(names):
        raise CLIError("--controller: each controller may appear once")
    specs = []
    for name in names:
        one = copy.copy(args)
        one.controller = name
        specs.append(build_run(one))
    check_animation_output(args.output, "--output", args.fps, args.speed, max(s["t_final"] for s in specs))
    results = [simulate(s.pop("controller"), s.pop("x0"), seed=run_seed(args.seed, s), **s) for s in specs]
    n = write_animation(results, args.output, args)
    if not args.quiet:
        runs = ", ".join(f"{r.controller} {r.status}" for r in results)
        print(f"animated {runs}: {n} frames at {args.fps:g} frames/s (speed x{args.speed:g}) -> {args.output}")
    return 0
