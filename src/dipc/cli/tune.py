"""``dipc tune``: tune a controller's parameters with CMA-ES on the batch engine (docs/tuning.md)."""

from __future__ import annotations

import argparse
import re
import shlex
import sys
import time
from pathlib import Path

from .common import (
    CLIError,
    flag_error,
    nonnegative_int,
    parse_assignments,
    path_arg,
    positive_float,
    positive_int,
)
from .options import STATE_OPTS, add_run_options, build_run
from .sweep_options import reach_scheduler

# The arguments that dipc.tuning's errors name -> the flags they come from (dipc.cli.common.flag_error),
# one table per library call (``seed`` is --scenario-seed in make_scenarios, --seed in tune).
SPACE_FLAGS = {"controller": "--controller", "bounds": "--bound", "bound": "--bound"}
SCENARIO_FLAGS = {"n": "--scenarios", "seed": "--scenario-seed"}
TUNE_FLAGS = {"seed": "--seed", "popsize": "--popsize", "sigma0": "--sigma0", "budget": "--budget", "out_dir": "--out"}
COMPARE_FLAGS = {"tuned_dir": "--compare", "path": "--compare", "n": "--scenarios"}
# tune's messages that name an argument again at their end, after a path: the library's words -> the flag's.
_TAILS = (
    (re.compile(r"; use another out_dir$"), "; use another --out"),
    (re.compile(r"more than budget (\d+)$"), r"more than --budget \1"),
)


def tune_error(exc: Exception, flags: dict[str, str]) -> CLIError:
    """A ``dipc.tuning`` error as the command line's: its arguments named as the flags in ``flags``."""
    msg = str(flag_error(exc, flags))
    for pattern, flag in _TAILS:
        msg = pattern.sub(flag, msg)
    return CLIError(msg)


def register(sub) -> None:
    from ..tuning.costs import COSTS, WEIGHT_NAMES

    p = sub.add_parser(
        "tune",
        help="tune a controller's parameters with CMA-ES over a scenario set",
        description="Tune the parameters of a controller (DB-SMC: c0..c3, C, Delta, Dz1, Dz2, zu1, zu2; LQR: the "
        "diagonals of Q and R; SMC: sliding poles, lam, eta, phi) with CMA-ES against a named cost over a seeded "
        "scenario set; each population is one batch call.  DIR receives best.toml (loads back with --config), "
        "history.csv, report.md and cost_curve.png; the same command resumes an interrupted run.  The controller's "
        "--set/--config values are the start, the plant options the nominal plant of the scenario set, --t-final "
        "the scenario horizon (default 10 s).  With --compare DIR it writes the tuned-vs-tuned report instead.",
        epilog="Example: dipc tune --controller dbsmc --cost itae --budget 2000 --out tuned-dbsmc --seed 0",
    )
    add_run_options(p)
    p.add_argument("--cost", choices=sorted(COSTS), default="itae", help="named cost (default itae; docs/tuning.md)")
    p.add_argument(
        "--weight",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"cost weight (repeatable), NAME one of {', '.join(WEIGHT_NAMES)} "
        "(defaults x0 = phi1 = phi2 = 1, effort = 0.01, penalty = 100)",
    )
    p.add_argument("--budget", type=positive_int, default=None, help="number of evaluations (the start included)")
    p.add_argument(
        "--out",
        type=path_arg("--out"),
        metavar="DIR",
        default=None,
        help="output directory (created; a rerun resumes in it)",
    )
    p.add_argument("--seed", type=nonnegative_int, default=0, help="optimiser seed (default 0)")
    p.add_argument("--popsize", type=positive_int, default=None, help="CMA-ES population (default: cma's 4 + 3 ln n)")
    p.add_argument("--sigma0", type=positive_float, default=0.25, help="initial step, fraction of each range (0.25)")
    p.add_argument("--scenarios", type=positive_int, default=50, help="size of the scenario set (default 50)")
    p.add_argument("--scenario-seed", type=nonnegative_int, default=0, help="seed of the scenario set (default 0)")
    p.add_argument(
        "--bound",
        action="append",
        default=[],
        metavar="NAME=LOW:HIGH",
        help="override a parameter's bounds (repeatable)",
    )
    p.add_argument(
        "--scheduler",
        default="local",
        metavar="local|tcp://HOST:PORT",
        help="where each population runs: 'local' (default: one batch call on this machine's cores) or an "
        "existing Dask scheduler (needs dipc[dask]): the population's runs cut into --chunk-size chunks on its "
        "workers; the same history either way",
    )
    p.add_argument(
        "--chunk-size",
        type=positive_int,
        default=None,
        help="runs per Dask task with --scheduler tcp://... (default: one candidate's scenario set)",
    )
    p.add_argument(
        "--compare",
        metavar="TUNED_DIR",
        default=None,
        help="write the tuned-vs-tuned report from TUNED_DIR/{dbsmc,lqr,smc}.toml into --out (no tuning)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(handler=run)


def _check_out(out: str | None) -> Path:
    if not out:
        raise CLIError("--out DIR is required")
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise CLIError(f"--out: {out!r} exists and is not a directory")
    return p


def _connect(scheduler: str):
    """``(client, close)`` for ``--scheduler``: no client for ``local``, else the sweeps' Dask client
    (:func:`dipc.cli.sweep_options.reach_scheduler`); a bad or unreachable address is exit 2."""
    if scheduler == "local":
        return None, lambda: None
    if not scheduler.startswith("tcp://"):
        raise CLIError(f"--scheduler must be 'local' or tcp://HOST:PORT, got {scheduler!r}")
    return reach_scheduler(scheduler)


def _command(args: argparse.Namespace) -> str:
    """The canonical command line of this tuning run (printed in report.md)."""
    parts = ["dipc", "tune", "--controller", args.controller_name, "--cost", args.cost, "--budget", str(args.budget)]
    parts += ["--out", str(args.out), "--seed", str(args.seed)]
    if args.config:
        parts += ["--config", args.config]
    for opt in ("set", "param", "model_param", "weight", "bound"):
        for item in getattr(args, opt):
            parts += [f"--{opt.replace('_', '-')}", item]
    defaults = {"scenarios": 50, "scenario_seed": 0, "sigma0": 0.25}
    for opt in ("t_final", "dt", "substeps", "u_max", "track_limit", "popsize", "scenarios", "scenario_seed", "sigma0"):
        v = getattr(args, opt)
        if v is not None and v != defaults.get(opt):
            parts += [f"--{opt.replace('_', '-')}", f"{v:g}" if isinstance(v, float) else str(v)]
    return " ".join(shlex.quote(p) for p in parts)


def build_problem(args: argparse.Namespace):
    """Resolve the options into a :class:`dipc.tuning.Problem` (every check before anything is written)."""
    from ..tuning import Cost, Problem, make_scenarios, make_space
    from ..tuning.space import parse_bound

    for key, opt in STATE_OPTS:
        if getattr(args, key) is not None:
            raise CLIError(f"--{opt}: dipc tune takes its initial states from the scenario set (docs/tuning.md)")
    for opt, value in (("--backend", args.backend), ("--method", args.method)):
        if value not in (None, "compiled"):
            raise CLIError(f"{opt}: dipc tune always runs on the compiled batch engine")
    if getattr(args, "record_every", None) is not None:
        raise CLIError("--record-every: dipc tune keeps no trajectories (summaries only)")
    spec = build_run(args)
    if spec.get("realism") is not None:
        raise CLIError("[realism]: dipc tune draws the hardware effects from its scenario set (docs/tuning.md)")
    if spec.get("task") not in (None, "balance"):
        raise CLIError("--task: dipc tune tunes the balance task (its scenarios start near upright)")
    controller = spec["controller"]
    if controller.name == "none":
        raise CLIError("--controller is required (dbsmc, lqr or smc)")
    args.controller_name = args.controller or controller.name
    weights = {}
    for k, v in parse_assignments(args.weight, "--weight").items():
        try:
            weights[k] = float(v)
        except ValueError:
            raise CLIError(f"--weight: {k} must be a number, got {v!r}") from None
    from ..tuning.costs import WEIGHT_NAMES

    unknown = sorted(set(weights) - set(WEIGHT_NAMES))
    if unknown:
        raise CLIError(f"--weight: unknown weight(s) {', '.join(unknown)}; valid: {', '.join(WEIGHT_NAMES)}")
    bounds = {}
    for text in args.bound:
        try:
            name, lo, hi = parse_bound(text)
        except ValueError as exc:
            raise tune_error(exc, SPACE_FLAGS) from None
        bounds[name] = (lo, hi)
    try:
        cost = Cost(args.cost, **weights)
    except ValueError as exc:
        raise tune_error(exc, {"name": "--cost", **{w: f"--weight: {w}" for w in WEIGHT_NAMES}}) from None
    try:
        space = make_space(controller, bounds)
    except ValueError as exc:
        raise tune_error(exc, SPACE_FLAGS) from None
    try:
        scenarios = make_scenarios(args.scenarios, args.scenario_seed, plant=spec["params"], t_final=spec["t_final"])
    except ValueError as exc:
        raise tune_error(exc, SCENARIO_FLAGS) from None
    return Problem(
        space,
        cost,
        scenarios,
        dt=spec["dt"],
        substeps=spec["substeps"],
        u_max=spec["u_max"],
        track_limit=spec["track_limit"],
    )


def run(args: argparse.Namespace) -> int:
    if args.compare is not None:
        return _compare(args)
    if args.budget is None:
        raise CLIError("--budget N is required")
    out = _check_out(args.out)
    problem = build_problem(args)
    from ..tuning import tune
    from ..tuning.cmaes import optimiser_settings
    from ..tuning.files import best_toml, write_text
    from ..tuning.report import write_report

    try:
        settings = optimiser_settings(args.seed, args.popsize, args.sigma0)
    except ValueError as exc:
        raise tune_error(exc, TUNE_FLAGS) from None
    if args.chunk_size is not None and args.scheduler == "local":
        raise CLIError("--chunk-size: only with --scheduler tcp://HOST:PORT (locally a population is one batch call)")
    client, close = _connect(args.scheduler)
    t0 = time.perf_counter()
    try:
        result = tune(
            problem,
            args.budget,
            out,
            seed=args.seed,
            popsize=args.popsize,
            sigma0=args.sigma0,
            progress=not args.no_progress,
            scheduler=client,
            chunk_size=args.chunk_size,
        )
    except ValueError as exc:
        raise tune_error(exc, TUNE_FLAGS) from None
    finally:
        close()
    wall = time.perf_counter() - t0
    best = result.best
    ctrl = problem.space.build(best["params"])
    header = [
        f"dipc tune: best of {len(result.rows)} evaluations (evaluation {best['evaluation']}),",
        f"cost {problem.cost.name} = {best['cost']:.6g} over {len(problem.scenarios)} scenarios "
        f"(start: {result.rows[0]['cost']:.6g}); {_command(args)}",
    ]
    write_text(out / "best.toml", best_toml(ctrl, problem.scenarios.plant, header))
    write_report(problem, result, out, command=_command(args), settings=settings)
    if not args.quiet:
        print(
            f"{problem.space.controller}: best cost {best['cost']:.6g} (start {result.rows[0]['cost']:.6g}) "
            f"at evaluation {best['evaluation']} of {len(result.rows)} ({result.new} new, {wall:.1f} s, "
            f"stopped by {result.stop}) -> {out}",
            file=sys.stdout,
        )
    return 0


def _compare(args: argparse.Namespace) -> int:
    from ..tuning.compare import write_comparison

    out = _check_out(args.out)
    src = Path(args.compare)
    if not src.is_dir():
        raise CLIError(f"--compare: {args.compare!r} is not a directory")
    command = f"dipc tune --compare {args.compare} --out {args.out}"
    if args.scenarios != 50:
        command += f" --scenarios {args.scenarios}"
    t_final = 10.0 if args.t_final is None else args.t_final
    if args.t_final is not None:
        command += f" --t-final {t_final:g}"
    try:
        path = write_comparison(src, out, command=command, scenarios=args.scenarios, t_final=t_final)
    except ValueError as exc:
        raise tune_error(exc, COMPARE_FLAGS) from None
    if not args.quiet:
        print(f"tuned vs tuned -> {path}", file=sys.stdout)
    return 0
