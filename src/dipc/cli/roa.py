"""``dipc roa``: regions of attraction on a grid of two state components, or sampled in a box."""

from __future__ import annotations

import argparse

from ..tables import STATE_NAMES
from .common import FLAGS_OF_ARGUMENTS, CLIError, flag_error
from .sweep_options import add_sweep_options, parse_pair, reach_scheduler, resolve_sweep, sweep_dir

# The arguments that dipc.sweeps.roa's errors name -> the flags (dipc.cli.common.flag_error): ranges[NAME]
# is --NAME-range, roa_sample's n is --sample (axes and shape, --axes and --grid, are in FLAGS_OF_ARGUMENTS).
ROA_FLAGS = (
    FLAGS_OF_ARGUMENTS | {"n": "--sample"} | {f"ranges[{s!r}]": f"--{s.replace('_', '-')}-range" for s in STATE_NAMES}
)


def register(sub) -> None:
    p = sub.add_parser(
        "roa",
        help="regions of attraction: a grid of two state components or a sampled box",
        description="Run every controller from a grid of initial states (two components swept, the others "
        "from the initial-state flags) or from --sample N uniform draws of a box of all six, and report "
        "where each one succeeds. Files with --out: roa.csv (one row per run), roa_success.png, "
        "roa_settling.png (grid) or roa_sample.png, roa_fraction.png (sample), summary.json, report.md.",
        epilog="Example: dipc roa --grid 101x101 --phi1-range -0.5,0.5 --phi2-range -0.5,0.5 --out roa/",
        conflict_handler="resolve",
    )
    add_sweep_options(p)
    p.add_argument("--grid", default="101x101", metavar="NxM", help="grid points along the two axes (default 101x101)")
    p.add_argument(
        "--axes", default="phi1,phi2", metavar="A,B", help="state components of the grid (default phi1,phi2)"
    )
    p.add_argument("--sample", type=_count, default=None, metavar="N", help="N uniform samples of the box instead")
    for s in STATE_NAMES:
        opt = s.replace("_", "-")
        p.add_argument(f"--{opt}-range", dest=f"range_{s}", default=None, metavar="A,B", help=f"range of {s}")
    p.set_defaults(handler=run)


def _count(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def parse_grid(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    try:
        n = tuple(int(x) for x in parts)
    except ValueError:
        raise CLIError(f"--grid expects NxM with positive integers, got {text!r}") from None
    if len(n) != 2 or min(n) < 1:
        raise CLIError(f"--grid expects NxM with positive integers, got {text!r}")
    return n  # type: ignore[return-value]


def run(args: argparse.Namespace) -> int:
    from ..sweeps.reports import ROA_OUTPUTS

    ranges = {}
    for s in STATE_NAMES:
        r = parse_pair(getattr(args, f"range_{s}"), f"--{s.replace('_', '-')}-range")
        if r is not None:
            ranges[s] = r
    axes = tuple(a.strip() for a in args.axes.split(","))
    shape = parse_grid(args.grid)
    for a in axes:
        if a not in STATE_NAMES:
            raise CLIError(f"--axes: unknown state component {a!r}; valid: {', '.join(STATE_NAMES)}")
    if len(axes) != 2 or axes[0] == axes[1]:
        raise CLIError(f"--axes needs two different state components, got {args.axes!r}")
    spec = resolve_sweep(args)
    common = {
        "params": spec["params"],
        "success": spec["success"],
        "t_final": spec["t_final"],
        "dt": spec["dt"],
        "substeps": spec["substeps"],
        "u_max": spec["u_max"],
        "track_limit": spec["track_limit"],
        "task": spec["task"],
        "realism": spec.get("realism"),
        "chunk_size": args.chunk_size,
        "scheduler": args.scheduler,
        "progress": not args.no_progress,
    }
    _check_sweep(args, spec, axes, ranges, shape)  # the sweep itself before touching --out
    client, close = reach_scheduler(args.scheduler)  # an unreachable scheduler: exit 2 before --out is made
    try:
        if client is not None:
            common["scheduler"] = client
        out = sweep_dir("roa", args)
        if out is not None:
            out.open(ROA_OUTPUTS + ("summary.json", "report.md"))
        res = _roa(args, spec, axes, ranges, shape, out, common)
    finally:
        close()
    return _finish(args, spec, res, out)


def _check_sweep(args, spec, axes, ranges, shape) -> None:
    """The library's checks of the sweep (its run set, nothing run), its errors naming the flags."""
    from ..sweeps import roa_grid_runset, roa_sample_runset

    try:
        if args.sample is None:
            roa_grid_runset(
                spec["controllers"], axes=axes, ranges=ranges, shape=shape, x0=spec["x0"], params=spec["params"]
            )
        else:
            roa_sample_runset(spec["controllers"], n=1, ranges=ranges, params=spec["params"])
    except ValueError as exc:
        raise flag_error(exc, ROA_FLAGS) from None


def _roa(args, spec, axes, ranges, shape, out, common):
    """The library's sweep; its errors name the flags (:func:`dipc.cli.common.flag_error`)."""
    from ..sweeps import roa_grid, roa_sample

    try:
        if args.sample is None:
            return roa_grid(
                spec["controllers"],
                axes=axes,
                ranges=ranges,
                shape=shape,
                x0=spec["x0"],
                seed=args.seed,
                out_dir=out,
                **common,
            )
        return roa_sample(spec["controllers"], n=args.sample, ranges=ranges, seed=args.seed, out_dir=out, **common)
    except ValueError as exc:
        raise flag_error(exc, ROA_FLAGS) from None


def _finish(args, spec, res, out) -> int:
    """The files and the printed fractions of a finished sweep."""
    from ..sweeps.reports import write_roa

    if out is not None:
        model = next((c.model for n, c in spec["controllers"].items() if n == "dbsmc"), spec["params"])
        write_roa(out, res, options=out.manifest["options"], model=model)
    if not args.quiet:
        for i, name in enumerate(res.names):
            lo, hi = res.interval(i)
            print(f"{name}: {100 * res.fraction[i]:.1f} % succeed (95 % Wilson [{100 * lo:.1f}, {100 * hi:.1f}] %)")
        if out is not None:
            print(f"-> {out.path}")
    return 0
