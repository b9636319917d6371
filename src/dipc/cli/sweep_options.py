"""Options shared by the sweep commands (``dipc roa``, ``dipc montecarlo``, ``dipc benchmark``).

On top of the run options of ``dipc simulate`` (:func:`dipc.cli.options.add_run_options`):
``--controller NAME|a,b|all`` (several controllers on the same runs), ``--out DIR``, ``--force``,
``--scheduler``, ``--seed``, ``--success``, ``--success-band``, ``--chunk-size``, ``--no-progress``.

``--set NAME=VALUE`` goes to every selected controller that has a parameter ``NAME``;
``--set CTRL:NAME=VALUE`` to controller ``CTRL`` only.
"""

from __future__ import annotations

import argparse
import copy
import json
import math

from .common import CLIError, flag_error, nonnegative_int, parse_assignments, path_arg, positive_int
from .options import STATE_OPTS, add_run_options, build_run, controller_list, controller_params, load_config

__all__ = [
    "CONNECT_TIMEOUT_S",
    "reach_scheduler",
    "ALL_CONTROLLERS",
    "add_sweep_options",
    "resolve_sweep",
    "sweep_dir",
    "manifest_of",
    "parse_pair",
    "run_sweep",
    "print_out_path",
]

#: What ``--controller all`` selects.
ALL_CONTROLLERS = ("dbsmc", "lqr", "smc")
#: Options that do not change a sweep's results (left out of the manifest: a sweep may resume under
#: another scheduler or progress setting).
_NOT_IN_MANIFEST = {"out", "force", "scheduler", "no_progress", "quiet", "handler", "command"}


def add_sweep_options(p) -> None:
    add_run_options(p)
    from ..sweeps.success import DEFAULT_SWEEP_T_FINAL, SUCCESS_KINDS

    p.add_argument(
        "--controller",
        default="all",
        metavar="NAME|a,b|all",
        help=f"controller(s) run on the same runs, side by side (default all = {','.join(ALL_CONTROLLERS)})",
    )
    p.add_argument(
        "--t-final",
        type=_positive,
        default=None,
        help=f"horizon [s] (default {DEFAULT_SWEEP_T_FINAL:g}: the DB-SMC's slow cart mode, docs/robustness.md)",
    )
    p.add_argument(
        "--out",
        type=path_arg("--out"),
        metavar="DIR",
        default=None,
        help="write the per-run CSV, figures, summary.json, report.md",
    )
    p.add_argument("--force", action="store_true", help="overwrite an --out DIR that holds a sweep of other options")
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="local|tcp://HOST:PORT",
        help="run the chunks on Dask: a LocalCluster or an existing scheduler (needs dipc[dask])",
    )
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of every random draw (default 0)")
    p.add_argument(
        "--success",
        choices=SUCCESS_KINDS,
        default="upright",
        help="upright: not fallen and within the band of upright at rest at t_final (default); kept-up: not fallen",
    )
    p.add_argument(
        "--success-band",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="band of a state component at t_final (repeatable; defaults x0=1, x0_dot=0.1, phi1=phi2=0.05, "
        "phi1_dot=phi2_dot=0.5; inf for none)",
    )
    p.add_argument("--chunk-size", type=positive_int, default=1024, help="runs per chunk on disk (default 1024)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def parse_pair(text: str | None, option: str) -> tuple[float, float] | None:
    """``"A,B"`` -> ``(A, B)`` (finite, ``A <= B``); ``None`` stays ``None``."""
    if text is None:
        return None
    parts = text.split(",")
    try:
        a, b = (float(x) for x in parts)
    except ValueError:
        raise CLIError(f"{option} expects A,B (two numbers), got {text!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise CLIError(f"{option} must be finite, got {text!r}")
    if b < a:
        raise CLIError(f"{option} must be increasing (A <= B), got {text!r}")
    return a, b


def _controller_names(text: str) -> list[str]:
    return controller_list(text, ALL_CONTROLLERS)


def _settings_for(names: list[str], items: list[str]) -> dict[str, dict[str, str]]:
    per: dict[str, dict[str, str]] = {n: {} for n in names}
    for key, value in parse_assignments(items, "--set").items():
        target, _, pname = key.rpartition(":")
        if target:
            if target not in per:
                raise CLIError(f"--set {key}: controller {target!r} is not selected by --controller")
            per[target][pname] = value
            continue
        # NAME.PARAM: a parameter of the controller inside one's parameter NAME (the swing-up's catch)
        takers = [n for n in names if pname in controller_params(n) or pname.partition(".")[0] in controller_params(n)]
        if not takers:
            raise CLIError(f"--set: no selected controller has a parameter {pname!r}")
        for n in takers:
            per[n][pname] = value
    return per


def resolve_sweep(args) -> dict:
    """The selected controllers (each designed on the design model) and the run settings."""
    from ..sweeps.success import DEFAULT_SWEEP_T_FINAL, Success

    names = _controller_names(args.controller)
    per = _settings_for(names, args.set)
    cfg = load_config(args.config) if args.config else {}
    cfg_name = cfg.get("controller", {}).get("name")
    base_args = copy.copy(args)
    base_args.controller = cfg_name or "none"
    base_args.set = [f"{k}={v}" for k, v in per.get(base_args.controller, {}).items()]
    if args.t_final is None and "t_final" not in cfg.get("simulation", {}):
        base_args.t_final = DEFAULT_SWEEP_T_FINAL
    from ..controllers import make_controller

    spec = build_run(base_args)
    base = spec.pop("controller")
    ctrls = []
    for n in names:
        if n == base_args.controller:
            ctrls.append(base)
            continue
        try:
            ctrls.append(make_controller(n, per[n], base.model))
        except ValueError as exc:
            raise CLIError(f"--set: {flag_error(exc, {})}") from None
    band = {}
    for key, text in parse_assignments(args.success_band, "--success-band").items():
        try:
            band[key] = float(text)
        except ValueError:
            raise CLIError(f"--success-band: {key} must be a number, got {text!r}") from None
    try:
        success = Success(args.success, band)
    except ValueError as exc:
        raise CLIError(f"--success-band: {exc}") from None
    state_given = any(getattr(args, k) is not None for k, _ in STATE_OPTS) or any(
        k in cfg.get("simulation", {}) for k, _ in STATE_OPTS
    )
    spec.pop("backend", None)
    spec.pop("method", None)
    return {"controllers": dict(zip(names, ctrls)), "success": success, "state_given": state_given, **spec}


def manifest_of(command: str, args) -> dict:
    """The options that define a sweep's results (``sweep.json``)."""
    from .. import __version__

    # options left at None (not given) are left out: the record does not depend on which optional
    # flags this dipc declares, only on the values that were set
    opts = {
        k: v for k, v in sorted(vars(args).items()) if k not in _NOT_IN_MANIFEST and not callable(v) and v is not None
    }
    if args.config:
        with open(args.config, "rb") as fh:
            opts["config_content"] = fh.read().decode("utf-8", "replace")
    return json.loads(json.dumps({"command": command, "dipc": __version__, "options": opts}, default=str))


#: How long ``--scheduler tcp://HOST:PORT`` waits for the scheduler before exit 2 [s].
CONNECT_TIMEOUT_S = 30.0


def reach_scheduler(scheduler):
    """``(client, close)`` for ``--scheduler tcp://HOST:PORT``: the sweeps runner's Dask client
    (:func:`dipc.sweeps.runner.connect`), made before anything is written, so that a bad or
    unreachable address is exit 2 with one line and no output.  Any other value (``None``,
    ``local``): ``(None, close)`` with a ``close`` that does nothing."""
    if not (isinstance(scheduler, str) and scheduler.startswith("tcp://")):
        return None, lambda: None
    from ..sweeps.runner import check_scheduler, connect

    try:
        check_scheduler(scheduler)
        return connect(scheduler, timeout=CONNECT_TIMEOUT_S)
    except ValueError as exc:
        raise flag_error(exc) from None
    except OSError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CLIError(f"--scheduler: cannot reach the Dask scheduler {scheduler}: {msg}") from None


def sweep_dir(command: str, args, outputs=()):
    """A checked :class:`dipc.sweeps.runner.SweepDir` for ``--out`` (None without ``--out``); with
    ``outputs`` (the file names the command writes) it is opened for them, ``summary.json`` and
    ``report.md``."""
    from ..sweeps.runner import SweepDir, check_scheduler

    try:
        check_scheduler(args.scheduler)
    except ValueError as exc:
        raise flag_error(exc) from None
    if args.out is None:
        return None
    d = SweepDir(args.out, manifest_of(command, args), force=args.force, option="--out")
    try:
        d.check()
    except ValueError as exc:
        raise flag_error(exc) from None
    if outputs:
        d.open(tuple(outputs) + ("summary.json", "report.md"))
    return d


def run_sweep(command: str, args, spec: dict, outputs, sweep, write, flags=None, **options):
    """The run of ``dipc montecarlo`` and ``dipc benchmark``: the checked ``--out`` directory opened
    for ``outputs`` (:func:`sweep_dir`), ``sweep(controllers, out_dir=..., **options, ...)`` with the
    settings both pass alike (the seed; the initial state, ``None`` for the sweep's default unless one
    was given; the plant, success test and run settings of ``spec`` from :func:`resolve_sweep`;
    ``--scheduler``, ``--chunk-size``, ``--no-progress``), then ``write(out, result, options=...)``.
    The sweep's errors name the flags of ``flags`` (the command's table, :func:`dipc.cli.common.flag_error`).
    Returns the result and the directory (``None`` without ``--out``)."""
    client, close = reach_scheduler(args.scheduler)
    try:
        out = sweep_dir(command, args, outputs)
        res = _sweep(sweep, spec, args, out, args.scheduler if client is None else client, options, flags)
    finally:
        close()
    if out is not None:
        write(out, res, options=out.manifest["options"])
    return res, out


def _sweep(sweep, spec, args, out, scheduler, options, flags):
    try:
        return _call_sweep(sweep, spec, args, out, scheduler, options)
    except ValueError as exc:
        raise flag_error(exc, flags) from None


def _call_sweep(sweep, spec, args, out, scheduler, options):
    return sweep(
        spec["controllers"],
        **options,
        out_dir=out,
        seed=args.seed,
        x0=spec["x0"] if spec["state_given"] else None,
        params=spec["params"],
        success=spec["success"],
        t_final=spec["t_final"],
        dt=spec["dt"],
        substeps=spec["substeps"],
        u_max=spec["u_max"],
        track_limit=spec["track_limit"],
        task=spec["task"],
        scheduler=scheduler,
        chunk_size=args.chunk_size,
        progress=not args.no_progress,
    )


def print_out_path(out) -> None:
    """The last line of a sweep command: ``-> DIR`` where it wrote (nothing without ``--out``)."""
    if out is not None:
        print(f"-> {out.path}")
