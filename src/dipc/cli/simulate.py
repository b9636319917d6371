"""``dipc simulate``: one closed-loop run, written as JSON or CSV, optionally plotted."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from .animate import add_animation_options, check_animation_output, write_animation
from .common import check_output_path, nonnegative_int, path_arg
from .options import add_run_options, build_run, run_seed


def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="simulate one closed-loop run",
        description="Simulate the DIPC under a controller from an initial state and write the run "
        "(JSON or CSV by the --output extension). Angles in rad, positions in m, force in N.",
        epilog="Example: dipc simulate --controller dbsmc --phi1 0.2618 --phi2 0.1 --set c2=6.5 --output run.json",
    )
    add_run_options(p)
    p.add_argument(
        "--output",
        "--out",
        dest="output",
        metavar="FILE",
        type=path_arg("--output"),
        default=None,
        help="write the run to FILE (.json or .csv)",
    )
    p.add_argument(
        "--plot", metavar="FILE.png", type=path_arg("--plot"), default=None, help="also save a plot of the run"
    )
    p.add_argument(
        "--animate",
        metavar="FILE",
        type=path_arg("--animate"),
        default=None,
        help="also draw the run as FILE.gif or FILE.mp4 (see dipc animate)",
    )
    add_animation_options(p)
    p.add_argument(
        "--seed",
        type=nonnegative_int,
        default=None,
        help="seed of the sensor noise (--noise-std; default 0), recorded in the run's metadata",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from ..io import write_run
    from ..sim import simulate

    if args.output:
        check_output_path(args.output, "--output", (".json", ".csv"))
    if args.plot:
        check_output_path(args.plot, "--plot", (".png", ".pdf", ".svg"))
    spec = build_run(args)
    if args.animate:
        check_animation_output(args.animate, "--animate", args.fps, args.speed, spec["t_final"])
    controller = spec.pop("controller")
    x0 = spec.pop("x0")
    result = simulate(controller, x0, seed=run_seed(args.seed, spec), **spec)
    if args.output:
        write_run(result, args.output)
    if args.plot:
        from ..plotting import plot_run, save_figure

        save_figure(plot_run([result]), args.plot)
    if args.animate:
        write_animation([result], args.animate, args, "--animate")
    if not args.quiet:
        x = result.x[-1]
        print(
            f"{result.controller}: status={result.status} t_end={result.t[-1]:.3f} s "
            f"peak|u|={np.max(np.abs(result.u)):.3f} N final x0={x[0]:.4g} m phi1={x[2]:.4g} rad phi2={x[4]:.4g} rad"
            + (f" -> {args.output}" if args.output else ""),
            file=sys.stdout,
        )
    return 0
