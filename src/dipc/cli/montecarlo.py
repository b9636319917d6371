"""``dipc montecarlo``: success fraction over plants drawn around the nominal one."""

from __future__ import annotations

import argparse

from .common import FLAGS_OF_ARGUMENTS, CLIError, finite_float, flag_error, positive_int
from .sweep_options import add_sweep_options, parse_pair, print_out_path, resolve_sweep, run_sweep

# The arguments that dipc.sweeps.montecarlo's errors name -> the flags they come from (dipc.cli.common.flag_error):
# the fields of Uncertainty, and montecarlo's own.
UNCERTAINTY_FLAGS = {
    "mass": "--mass-uncertainty",
    "length": "--length-uncertainty",
    "inertia": "--inertia-uncertainty",
    "x0_spread": "--x0-spread",
    "friction": "--friction-range",
    "lag": "--lag-range",
    "delay": "--delay-range",
    "sensor_noise": "--sensor-noise-range",
}
MONTECARLO_FLAGS = FLAGS_OF_ARGUMENTS | {"n": "--n"}


def register(sub) -> None:
    p = sub.add_parser(
        "montecarlo",
        help="success fraction over uncertain plants and initial states",
        description="Run every controller on N plants drawn around the nominal one (uniform factors, "
        "docs/robustness.md) and initial states drawn around the base one (default the paper's); "
        "every controller keeps its nominal design model. Files with --out: montecarlo.csv (one row "
        "per run with the drawn values), montecarlo_success.png, montecarlo_metrics.png, summary.json, report.md.",
        epilog="Example: dipc montecarlo --n 10000 --mass-uncertainty 0.3 --x0-spread 0.05 --out mc/",
        conflict_handler="resolve",
    )
    add_sweep_options(p)
    p.add_argument("--n", type=positive_int, default=1000, help="number of drawn cases (default 1000)")
    for name, what in (("mass", "m_c, m_p1, m_p2"), ("length", "L1, L2"), ("inertia", "J1, J2")):
        p.add_argument(
            f"--{name}-uncertainty",
            dest=f"{name}_uncertainty",
            type=finite_float,
            default=0.0,
            metavar="R",
            help=f"{what} each times U(1-R, 1+R) (default 0)",
        )
    p.add_argument("--friction-range", default=None, metavar="A,B", help="viscous b0, b1, b2 each U(A, B)")
    p.add_argument("--x0-spread", type=finite_float, default=0.0, metavar="S", help="phi1, phi2 each + U(-S, S) rad")
    p.add_argument("--lag-range", default=None, metavar="A,B", help="actuator lag tau_u ~ U(A, B) s")
    p.add_argument("--delay-range", default=None, metavar="A,B", help="measurement delay ~ U(A, B) s (whole periods)")
    p.add_argument(
        "--sensor-noise-range",
        default=None,
        metavar="A,B",
        help="sensor noise std s ~ U(A, B) on x0, phi1, phi2 and 10 s on the rates",
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from ..sweeps.montecarlo import Uncertainty, montecarlo
    from ..sweeps.reports import MC_OUTPUTS, write_montecarlo

    try:
        unc = Uncertainty(
            mass=args.mass_uncertainty,
            length=args.length_uncertainty,
            inertia=args.inertia_uncertainty,
            friction=parse_pair(args.friction_range, "--friction-range"),
            x0_spread=args.x0_spread,
            lag=parse_pair(args.lag_range, "--lag-range"),
            delay=parse_pair(args.delay_range, "--delay-range"),
            sensor_noise=parse_pair(args.sensor_noise_range, "--sensor-noise-range"),
        )
    except ValueError as exc:
        raise flag_error(exc, UNCERTAINTY_FLAGS) from None
    spec = resolve_sweep(args)
    if unc.has_realism and spec.get("realism") is not None:
        raise CLIError("--lag-range/--delay-range/--sensor-noise-range: not together with the realism options")
    res, out = run_sweep(
        "montecarlo",
        args,
        spec,
        MC_OUTPUTS,
        montecarlo,
        write_montecarlo,
        MONTECARLO_FLAGS,
        n=args.n,
        uncertainty=unc,
        realism=spec.get("realism"),
    )
    if not args.quiet:
        for name, c in res.summary()["controllers"].items():
            lo, hi = c["wilson95"]
            print(f"{name}: {100 * c['fraction']:.1f} % succeed (95 % Wilson [{100 * lo:.1f}, {100 * hi:.1f}] %)")
        print_out_path(out)
    return 0
