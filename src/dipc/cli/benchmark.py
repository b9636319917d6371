"""``dipc benchmark``: the scored robustness benchmark (dfki-style, for the cart with two poles)."""

from __future__ import annotations

import argparse

from .common import FLAGS_OF_ARGUMENTS, CLIError
from .sweep_options import add_sweep_options, print_out_path, resolve_sweep, run_sweep

# The arguments that dipc.sweeps.benchmark's errors name -> the flags (dipc.cli.common.flag_error).
BENCHMARK_FLAGS = FLAGS_OF_ARGUMENTS | {"criteria": "--criteria"}


def register(sub) -> None:
    p = sub.add_parser(
        "benchmark",
        help="scored robustness benchmark: criteria over 21 severities, dfki-style scores",
        description="Sweep every criterion (model mismatch of each parameter, force noise, saturation, "
        "force pulses, initial angles, unmodelled viscous and Coulomb friction, actuator lag, sensor noise, "
        "measurement delay) over 21 severities for every controller and score them as the dfki "
        "benchmark does (docs/robustness.md). Files with --out: benchmark.csv (one row per run with its seed "
        "and parameters), scores.csv, scores.md, benchmark_severity.png, summary.json, report.md.",
        epilog="Example: dipc benchmark --controller all --out bench/",
        conflict_handler="resolve",
    )
    add_sweep_options(p)
    p.add_argument("--quick", action="store_true", help="6 levels, 3 repetitions: a smoke test for CI")
    p.add_argument("--criteria", default=None, metavar="A,B", help="only these criteria (default all)")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from ..sweeps.benchmark import CRITERIA, benchmark
    from ..sweeps.reports import BENCH_OUTPUTS, write_benchmark

    names = None
    if args.criteria is not None:
        names = [c.strip() for c in args.criteria.split(",")]
        for c in names:
            if c not in CRITERIA:
                raise CLIError(f"--criteria: unknown criterion {c!r}; choose from {', '.join(CRITERIA)}")
    if "perturbation" in (names or CRITERIA):
        t = args.t_final
        if t is not None and t / 2.0 - 1.0 <= 0.3:
            raise CLIError("--t-final: the perturbation criterion needs t_final > 2.6 s (pulses in [1 s, t_final / 2])")
    spec = resolve_sweep(args)
    res, out = run_sweep(
        "benchmark",
        args,
        spec,
        BENCH_OUTPUTS,
        benchmark,
        write_benchmark,
        BENCHMARK_FLAGS,
        quick=args.quick,
        criteria=names,
        base_realism=spec.get("realism"),
    )
    if not args.quiet:
        for name, s in res.summary().items():
            print(
                f"{name}: overall {s['overall']:.3f}  "
                + " ".join(f"{c}={v['score']:.2f}" for c, v in s["criteria"].items())
            )
        print_out_path(out)
    return 0
