"""``dipc analyze``: parse, call :func:`dipc.analysis.summary.analyze_controller`, print, write the JSON."""

from __future__ import annotations

import json
import warnings

import numpy as np

from .common import CLIError, check_output_path, path_arg, positive_float


def register(sub) -> None:
    from ..controllers import CONTROLLERS

    p = sub.add_parser(
        "analyze",
        help="closed-loop eigenvalues and sliding dynamics of a controller",
        description="Linearize the closed loop x_dot = F(x, u(x)) about upright (exact Jacobian of the "
        "control law in the linear zone of every sat()) and print its eigenvalues, the 2%% "
        "settling-time estimate of the slowest mode, the dynamics on the sliding surface "
        "(DB-SMC: s_d2 = 0; SMC: s = 0) and where g2(x) changes sign.",
    )
    p.add_argument(
        "--controller",
        default=None,
        metavar="NAME",
        help=f"control law: {', '.join(c for c in CONTROLLERS if c != 'none')} or a user's law (module:attr, "
        "file.py:attr; required unless --config has [controller] name)",
    )
    p.add_argument("--set", action="append", metavar="NAME=VALUE", default=[], help="controller parameter (repeatable)")
    p.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUE",
        default=[],
        help="plant parameter (repeatable); as in dipc simulate, the controller is designed on the same values "
        "(friction-free) unless --model-param says otherwise",
    )
    p.add_argument(
        "--model-param",
        action="append",
        metavar="NAME=VALUE",
        default=[],
        help="parameter of the controller's design model (repeatable)",
    )
    p.add_argument(
        "--config",
        metavar="FILE.toml",
        type=path_arg("--config"),
        default=None,
        help="TOML file as in dipc simulate (e.g. a dipc tune best.toml): its [controller], [plant] and [model] "
        "tables, and [simulation] t_final for the nominal run; the other tables do not enter the analysis; "
        "command-line options override it",
    )
    p.add_argument(
        "--t-final",
        type=positive_float,
        default=None,
        help="horizon of the nominal run from the paper's initial state [s] (default 20, or [simulation] t_final "
        "in --config)",
    )
    p.add_argument("--no-run", action="store_true", help="skip the nominal run")
    p.add_argument(
        "--json", metavar="FILE", type=path_arg("--json"), default=None, help="also write the analysis as JSON"
    )
    p.set_defaults(handler=run)


def _fmt(ev) -> str:
    return ", ".join(f"{z.real:.4f}{z.imag:+.4f}j" if abs(z.imag) > 1e-12 else f"{z.real:.4f}" for z in ev)


def print_linear(a: dict, controller) -> None:
    ev = np.array([complex(*z) for z in a["eigenvalues"]])
    print(f"controller: {controller.name}  ({controller.description})")
    print(f"du/dx at upright: {np.array2string(np.array(a['gain_du_dx']), precision=4, separator=', ')}")
    print(f"closed-loop eigenvalues (linearized about upright): {_fmt(ev)}")
    print(
        f"  stable: {a['stable']}; slowest mode {_fmt([complex(*a['slowest'])])} -> 2% settling estimate "
        f"{a['settling_estimate_s']:.2f} s"
    )
    if a["sliding_eigenvalues"] is not None:
        sev = np.array([complex(*z) for z in a["sliding_eigenvalues"]])
        surface = "s_d2 = 0" if controller.name == "dbsmc" else "s = 0"
        print(f"dynamics on the sliding surface {surface}: {_fmt(sev)}  (stable: {a['sliding_stable']})")
    print(f"g2 at upright (controller model): {a['g2_upright_model']:.6f} rad/(s^2 N)")
    for p2, root in a["g2_sign_change_phi1_at_phi2"].items():
        where = "never for |phi1| < pi/2" if root is None else f"at phi1 = {root:.4f} rad ({np.degrees(root):.2f} deg)"
        print(f"  g2 changes sign (phi2 = {p2} rad, at rest): {where}")
    print_margins(a["margins"])


def print_margins(m: dict) -> None:
    """The margins of the loop broken at the plant input (dipc.analysis.margins)."""
    if not m["stable"]:
        print("margins (loop broken at the plant input): none, the linearized closed loop is unstable")
        return

    def num(v, fmt):  # a stable loop's None is an unbounded margin
        return "inf" if v is None else format(v, fmt)

    print(
        f"margins (loop broken at the plant input): gain x{num(m['gain_lower'], '.4g')} .. x{num(m['gain_upper'], '.4g')}, "
        f"phase {num(m['phase_deg'], '.2f')} deg, delay {num(None if m['delay_s'] is None else 1e3 * m['delay_s'], '.2f')} ms "
        f"(gain crossovers {', '.join(f'{w:.3g}' for w in m['crossover_rad_s']) or 'none'} rad/s)"
    )


def print_nominal(n: dict) -> None:
    def st(key):
        v = n[key]
        return "not settled" if v is None else f"{v:.2f} s"

    print(
        f"nominal run from x0=0, phi1=pi/12, phi2=0.1 rad for {n['t_final']:g} s: status={n['status']}"
        + (f" (t_fail={n['t_fail']:.3f} s)" if n["t_fail"] is not None else "")
    )
    print(
        f"  settling (|y| <= 0.01 m or rad, then stays): x0 {st('settling_x0')}, phi1 {st('settling_phi1')}, "
        f"phi2 {st('settling_phi2')}; velocities (0.01 m/s or rad/s): x0_dot {st('settling_x0_dot')}, "
        f"phi1_dot {st('settling_phi1_dot')}, phi2_dot {st('settling_phi2_dot')}"
    )
    print(
        f"  peak |u| {n['peak_u']:.2f} N, peak |x0| {n['peak_x0']:.3f} m, overshoot phi1 {n['overshoot_phi1']:.4f} rad, "
        f"phi2 {n['overshoot_phi2']:.4f} rad, chattering {n['chattering']:.1f} N/s"
    )


def _nominal_horizon(args) -> float | None:
    """The nominal run's horizon: ``--t-final``, else ``[simulation] t_final`` of ``--config``, else 20 s
    (None with ``--no-run``); checked before anything runs."""
    from ..config import ConfigError, check_run_size
    from .options import load_config

    if args.no_run:
        return None
    t_final, label = args.t_final, "--t-final"
    if t_final is None and args.config is not None:
        sim = load_config(args.config).get("simulation", {})
        if "t_final" in sim:
            t_final, label = sim["t_final"], f"{args.config}: [simulation] t_final"
    if t_final is None:
        return 20.0
    try:
        check_run_size(t_final, 1e-3, labels={"t_final": label}, given={"t_final"})
    except ConfigError as exc:
        raise CLIError(str(exc)) from None
    return float(t_final)


def run(args) -> int:
    from ..analysis.summary import analyze_controller
    from ..io import json_safe
    from .common import atomic_write
    from .options import resolve_controller

    if args.json:
        check_output_path(args.json, "--json", (".json",))
    t_final = _nominal_horizon(args)
    plant, controller = resolve_controller(args)
    if controller.name == "none":
        raise CLIError("--controller is required (or [controller] name in --config)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            a = analyze_controller(controller, plant, t_final)
    except (ArithmeticError, RuntimeWarning, np.linalg.LinAlgError) as exc:
        who = next((o for o, v in (("--param", args.param), ("--model-param", args.model_param)) if v), None)
        who = who or ("--config" if args.config and not args.set else "--set")
        raise CLIError(f"{who}: the analysis fails on these values ({exc})") from None
    print_linear(a, controller)
    if "nominal_run" in a:
        print_nominal(a["nominal_run"])
    if "note" in a:
        print(f"note: {a['note']}")
    if args.json:
        text = json.dumps(json_safe(a), indent=2, allow_nan=False, default=str) + "\n"
        atomic_write(args.json, lambda fh: fh.write(text))
    return 0
