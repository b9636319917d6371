"""``dipc bench``: parse the sizes, run :func:`dipc.bench.run_bench`, print its report, write the rows.

What is timed and how is documented in :mod:`dipc.bench`.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..bench import SKIP_NAMES
from .common import CLIError, atomic_write, check_output_path, path_arg, positive_float, positive_int


def register(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="time the closed loop: python-control, solve_ivp, numpy, compiled, batch",
        description="Benchmark one closed loop (nominal plant, DB-SMC, x0=0, phi1=pi/12, phi2=0.1, 10 s, "
        "control at 1 kHz) with python-control, scipy solve_ivp, dipc's numpy path, dipc's compiled "
        "path and the compiled batch, in one process; print median times, ns per step, "
        "trajectory-steps per second and ratios, and each controller's cost per evaluation; then the "
        "study rows: dipc roa's default grid (roa) and a few CMA-ES generations of "
        "dipc tune --controller lqr --cost itae over 50 scenarios, projected to 2000 evaluations (tune); "
        "and env-steps per second of the Gymnasium vector env (1024 envs), of SyncVectorEnv and, when mujoco "
        "is installed, of SyncVectorEnv of MuJoCo's InvertedDoublePendulum-v5 (vector-env).",
        epilog="Example: dipc bench --json bench.json",
    )
    p.add_argument(
        "--repeats",
        type=positive_int,
        default=5,
        help="timed repeats of compiled-batch; compiled runs 5 x max(5, this) (default 5)",
    )
    p.add_argument(
        "--slow-repeats",
        type=positive_int,
        default=3,
        help="timed repeats of python-control, solve_ivp and numpy (default 3)",
    )
    p.add_argument("--n-batch", type=positive_int, default=10_000, help="trajectories in the batch (default 10000)")
    p.add_argument("--t-final", type=positive_float, default=10.0, help="horizon [s] (default 10)")
    p.add_argument(
        "--law-calls",
        type=positive_int,
        default=1_000_000,
        help="compiled calls per controller-cost measurement (default 1e6)",
    )
    p.add_argument(
        "--skip",
        action="append",
        default=[],
        choices=SKIP_NAMES,
        metavar="NAME",
        help=f"leave a method or a study row out (repeatable): {', '.join(SKIP_NAMES)}",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="tiny sizes for a smoke test (0.2 s horizon, N=64, 1-2 repeats): numbers are not meaningful",
    )
    p.add_argument(
        "--json", metavar="FILE", type=path_arg("--json"), default=None, help="write the rows as JSON to FILE"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress messages on stderr")
    p.set_defaults(handler=run)


def settings_from(args: argparse.Namespace):
    """The :class:`dipc.bench.BenchSettings` of the options (errors name the option)."""
    from ..bench import BenchSettings

    if args.quick:
        return BenchSettings.make_quick(skip=args.skip)
    s = BenchSettings(
        t_final=args.t_final,
        n_batch=args.n_batch,
        repeats=args.repeats,
        slow_repeats=args.slow_repeats,
        law_calls=args.law_calls,
        skip=frozenset(args.skip),
    )
    try:
        s.check()
    except ValueError as exc:
        setting = str(exc).split(":", 1)[0]
        raise CLIError(f"--{setting.replace('_', '-')}: {str(exc).split(': ', 1)[1]}") from None
    return s


def fmt_time(s: float) -> str:
    if s >= 1.0:
        return f"{s:.3f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3f} ms"
    if s >= 1e-6:
        return f"{s * 1e6:.2f} us"
    return f"{s * 1e9:.1f} ns"


def print_methods(rep) -> None:
    n = rep.n_steps
    print(
        f"dipc bench: DB-SMC closed loop, nominal plant, x0=(0, 0, pi/12, 0, 0.1, 0), {n * 1e-3:g} s at 1 kHz "
        f"({n} RK4 steps); numba {rep.numba_version}, {rep.threads} threads"
    )
    print(
        f"{'method':<29} {'median/traj':>12} {'ns/step':>12} {'traj-steps/s':>14} {'repeats':>8} "
        f"{'max|dphi| vs ZOH':>17}"
    )
    for r in rep.rows + rep.extra:
        print(
            f"{r.method:<29} {fmt_time(r.seconds):>12} {r.ns_per_step(n):>12.1f} {r.traj_steps_per_s(n):>14.3e} "
            f"{r.repeats:>8} {r.deviation:>17.2e}" + (f"   ({r.note})" if r.note else "")
        )
    for m, why in rep.skipped.items():
        print(f"{m:<29} skipped: {why}")


def print_ratios(rep) -> None:
    from ..bench import LANES_ONE

    lanes = rep.lanes_speedup()
    if lanes is not None:
        print(
            f"(compiled-batch: N = {rep.settings.n_batch} trajectories per call, time per trajectory = call time / N; "
            f"lock-step lanes of {rep.lanes} runs, SIMD across runs)"
        )
        print(
            f"compiled-batch lanes speed-up: {lanes:.2f}x vs {LANES_ONE} "
            f"(the two alternate, {rep.settings.repeats} calls each)"
        )
    if rep.realistic is not None:
        print_realistic(rep.realistic, rep.realistic_measured)
    for fast in ("compiled", "compiled-batch"):
        ratios = rep.speedups(fast)
        if rep.row(fast) is not None and ratios:  # nothing to compare with when the slower rows were skipped
            print(f"{fast} speed-up: " + ", ".join(f"{x:,.1f}x vs {m}" for m, x in ratios))
    user = rep.user_law_ratios()
    if user:
        print(
            "the LQR law written as a user would (examples/user_lqr.py), per step: "
            + ", ".join(f"{m} {x:.3f}x the built-in lqr" for m, x in user)
        )
    lr = rep.long_run
    if lr is not None:
        a, b = lr.ns_per_step
        print(
            f"compiled long run (DB-SMC, phi1=0.1, state decaying to ~0): {lr.t_final:g} s in one run {a:.1f} ns/step, "
            f"in {lr.pieces} runs of {lr.t_final / lr.pieces:g} s {b:.1f} ns/step: ratio {lr.ratio:.2f}"
        )


def print_laws(rep) -> None:
    print()
    print("controller cost per evaluation (states along the DB-SMC trajectory)")
    print(
        f"{'controller':<10} {'compiled':>10} {'share 1 kHz':>12} {'share 10 kHz':>13} {'python call':>12} "
        f"{'share 1 kHz':>12} {'share 10 kHz':>13}"
    )
    for c in rep.laws:
        print(
            f"{c.controller:<10} {fmt_time(c.compiled_s):>10} {c.compiled_s / 1e-3:>12.4%} "
            f"{c.compiled_s / 1e-4:>13.4%} {fmt_time(c.python_s):>12} {c.python_s / 1e-3:>12.2%} "
            f"{c.python_s / 1e-4:>13.2%}"
        )


def run(args: argparse.Namespace) -> int:
    from ..bench import run_bench

    if args.json:
        check_output_path(args.json, "--json", (".json",))
    settings = settings_from(args)

    def log(msg: str) -> None:
        if not args.no_progress:
            print(f"[bench] {msg}", file=sys.stderr, flush=True)

    rep = run_bench(settings, log)
    print_methods(rep)
    print_ratios(rep)
    print_laws(rep)
    if rep.vector_env is not None:
        print()
        print("\n".join(rep.vector_env.lines()))
    if settings.quick:
        print("(--quick: tiny sizes, the numbers are not meaningful)")
    if args.json:
        text = json.dumps(rep.json_rows(), indent=2) + "\n"
        atomic_write(args.json, lambda fh: fh.write(text))
        log(f"wrote {args.json}")
    return 0


def print_realistic(pairs, measured=None) -> None:
    """The realistic row's ratios: its fastest run against the ideal run's (both recording the state,
    the force and the command), the median of the pairs' ratios and the spread of the groups'; then,
    given ``measured``, the same two ratios with the measured states recorded too (``docs/performance.md``)."""
    print(
        f"compiled-realistic (friction, actuator lag, delay, sensor noise, differenced velocities): "
        f"{pairs.fastest_ratio():.3f}x the ideal compiled step by the fastest runs, the same records; "
        f"median of the {len(pairs.pair_ratios())} alternating pairs {pairs.median_ratio():.3f}x"
        + _group_spread(pairs.group_ratios())
    )
    if measured is not None:
        print(
            f"  with its measured states recorded too (dipc.simulate's default): {measured.fastest_ratio():.3f}x "
            f"by the fastest runs, median of the pairs {measured.median_ratio():.3f}x"
        )


#: Spread of the realistic row's group ratios beyond which the bench says the machine was busy.
BUSY_SPREAD = 1.2


def _group_spread(groups: list[float]) -> str:
    """``"; groups LO-HIx"``, with a note to rerun when the groups differ by more than :data:`BUSY_SPREAD`."""
    if not groups:
        return ""
    lo, hi = min(groups), max(groups)
    busy = hi / lo > BUSY_SPREAD
    note = f" (they differ by more than {100 * (BUSY_SPREAD - 1):.0f} %: a busy machine, rerun)" if busy else ""
    return f"; groups {lo:.2f}-{hi:.2f}x" + note
