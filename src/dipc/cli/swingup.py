"""``dipc swingup``: plan the swing-up at the limits, track it, catch it, write the study."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .common import CLIError, check_path, nonnegative_int, parse_assignments, positive_float, positive_int
from .options import STATE_OPTS, add_run_options, build_run, run_seed


def register(sub) -> None:
    p = sub.add_parser(
        "swingup",
        help="swing both links up from hanging: a minimum-time plan, tracked, then caught",
        description="Plan the swing-up from hanging (or the given state) to the upright at rest within "
        "--u-max [N] and --track-limit [m] (CasADi/IPOPT collocation; pip install 'dipc[swingup]'), track a "
        "plan made at --margin of the limits with a time-varying LQR, catch it (--catch), and write "
        "plan.csv, run.json, summary.json, figures, a GIF and report.md into --out (docs/swingup.md). "
        "Takes the run options of dipc simulate (plant, realism, --dt, --t-final, the initial state).",
        epilog="Example: dipc swingup --u-max 30 --track-limit 1.0 --out swingup/",
    )
    add_run_options(p)
    p.add_argument("--out", "--output", dest="out", metavar="DIR", required=True, help="output directory")
    p.add_argument("--du-max-plan", dest="du_max_plan", type=positive_float, default=None, metavar="N_PER_S",
                   help="slew limit of the planned force [N/s] (default: none)")  # fmt: skip
    p.add_argument("--objective", choices=("time", "effort"), default="time",
                   help="minimum time (default) or minimum effort over a fixed --duration")  # fmt: skip
    p.add_argument("--duration", type=positive_float, default=None, help="plan length [s] (--objective effort)")
    p.add_argument("--margin", type=positive_float, default=None,
                   help="the tracked plan's fraction of --u-max and --track-limit (default 0.8)")  # fmt: skip
    p.add_argument("--catch", default="lqr", metavar="NAME",
                   help="the stabiliser after the plan: lqr (default), dbsmc, smc, another controller of "
                   "dipc controllers, or a law of your own, file.py:attr")  # fmt: skip
    p.add_argument("--catch-set", dest="catch_set", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter of the catch (repeatable; as --set of dipc simulate)")  # fmt: skip
    p.add_argument("--segments", type=positive_int, default=40, help="collocation segments (default 40)")
    p.add_argument(
        "--seed", type=nonnegative_int, default=None, help="seed of the sensor noise (--noise-std; default 0)"
    )
    p.add_argument("--no-gif", action="store_true", help="skip the GIF")
    p.add_argument("--verbose", action="store_true", help="show IPOPT's own output")
    p.set_defaults(handler=run)


def _check_out(path: str) -> Path:
    """``--out`` usable (nothing is created before the plan exists)."""
    p = Path(check_path(path, "--out"))
    if p.exists() and not p.is_dir():
        raise CLIError(f"--out: {str(p)!r} exists and is not a directory")
    parent = p if p.exists() else next((a for a in p.absolute().parents if a.exists()), Path("/"))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CLIError(f"--out: {str(parent)!r} is not writable")
    return p


def _nearest(spec, start, args) -> str:
    """``; nearest limits that work: ...`` where a plan at both limits scaled up exists, else ``""``."""
    from ..swingup.plan import nearest_limits
    from ..swingup.study import DEFAULT_TRACK_LIMIT, DEFAULT_U_MAX

    u_max, track = spec["u_max"] or DEFAULT_U_MAX, spec["track_limit"] or DEFAULT_TRACK_LIMIT
    found = nearest_limits(spec["params"], start, u_max=u_max, track_limit=track, du_max=args.du_max_plan,
                           objective=args.objective, duration=args.duration, segments=args.segments)  # fmt: skip
    return "" if found is None else f"; nearest limits that work: --u-max {found[0]:g} --track-limit {found[1]:g}"


def _check_catch(catch: str, settings: dict[str, str], model) -> None:
    """``--catch`` and ``--catch-set`` usable (before the plan is solved)."""
    from ..controllers.swingup import make_catcher

    try:
        make_catcher(catch, settings, model)
    except ValueError as exc:
        msg = str(exc).splitlines()[0].removeprefix("catch: ")
        blame = settings and ("parameter" in msg or any(msg.startswith(f"{k} ") for k in settings))
        raise CLIError(("--catch-set: " if blame else "--catch: ") + msg) from None


def run(args: argparse.Namespace) -> int:
    from ..swingup.plan import NoSwingUp
    from ..swingup.study import DEFAULT_MARGIN, DEFAULT_TRACK_LIMIT, DEFAULT_U_MAX, run_swingup, write_swingup
    from ..tasks import HANGING_X0

    out = _check_out(args.out)
    if args.controller is not None or args.set:
        raise CLIError("--controller: dipc swingup builds its own controller (the plan and its tracking); "
                       "choose the stabiliser with --catch")  # fmt: skip
    if args.task not in (None, "swingup"):
        raise CLIError("--task: dipc swingup runs the swingup task")
    margin = DEFAULT_MARGIN if args.margin is None else args.margin
    if margin > 1:
        raise CLIError(f"--margin must be in (0, 1], got {margin:g}")
    args.task = "swingup"
    spec = build_run(args)
    catch_settings = parse_assignments(args.catch_set, "--catch-set")
    model = spec["controller"].model if args.model_param else None
    _check_catch(args.catch, catch_settings, model or spec["params"])
    given = any(getattr(args, k) is not None for k, _ in STATE_OPTS)
    start = spec["x0"] if given else HANGING_X0
    try:
        study = run_swingup(
            spec["params"], start, u_max=spec["u_max"] or DEFAULT_U_MAX,
            track_limit=spec["track_limit"] or DEFAULT_TRACK_LIMIT, du_max=args.du_max_plan,
            objective=args.objective, duration=args.duration, margin=margin, catch=args.catch,
            catch_settings=catch_settings, model=model, dt=spec["dt"],
            t_final=spec["t_final"] if args.t_final is not None else None, realism=spec.get("realism"),
            seed=run_seed(args.seed, spec), segments=args.segments, backend=spec["backend"], verbose=args.verbose,
        )  # fmt: skip
    except NoSwingUp as exc:
        raise CLIError(str(exc) + _nearest(spec, start, args)) from None
    except ImportError as exc:
        raise CLIError(str(exc)) from None
    except ValueError as exc:
        msg = str(exc).splitlines()[0]
        for name, flag in (("duration", "--duration"), ("segments", "--segments"), ("start", "the initial state")):
            if msg.startswith(f"{name}"):
                raise CLIError(flag + msg[len(name) :]) from None
        raise CLIError(msg) from None
    write_swingup(study, out, gif=not args.no_gif)
    s = study.summary()
    print(
        f"swing-up: minimum time {s['optimal_time']:.3f} s at u_max={s['u_max']:g} N, track_limit={s['track_limit']:g} m "
        f"({s['solver_status']}, {s['solve_wall_s']:.2f} s); tracked plan {s['tracked_plan']['duration']:.3f} s; "
        f"closed loop {s['status']}, success {s['success']} -> {out}",
        file=sys.stdout,
    )
    return 0
