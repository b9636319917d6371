"""The run options shared by ``dipc simulate`` and every command built on a run (sweeps, tuning,
animation): controller and gains, plant, design model, initial state, horizon, step, limits and a
``--config`` TOML file.  :func:`add_run_options` declares them, :func:`build_run` resolves them into
the keyword arguments of :func:`dipc.simulate`.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from .common import CLIError, finite_float, parse_assignments, positive_float, positive_int

__all__ = ["STATE_OPTS", "SIM_KEYS", "add_run_options", "load_config", "plant_from", "build_run"]

STATE_OPTS = (
    ("x0", "x0"),
    ("x0_dot", "x0-dot"),
    ("phi1", "phi1"),
    ("phi1_dot", "phi1-dot"),
    ("phi2", "phi2"),
    ("phi2_dot", "phi2-dot"),
)
SIM_KEYS = {"t_final", "dt", "substeps", "u_max", "track_limit", "method", *[k for k, _ in STATE_OPTS]}


def add_run_options(p) -> None:
    """Declare the run options on the argparse parser ``p``."""
    from ..controllers import CONTROLLERS

    p.add_argument(
        "--controller",
        choices=sorted(CONTROLLERS),
        default=None,
        help="control law (default: none, or [controller] name in --config)",
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        default=[],
        help="controller parameter (repeatable); see 'dipc controllers'",
    )
    p.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUE",
        default=[],
        help="plant parameter (repeatable), a field of DIPCParams, e.g. m_c=1.0 or b0=0.5 (friction); "
        "the controller is designed on the same values (friction-free) unless --model-param says otherwise",
    )
    p.add_argument(
        "--model-param",
        action="append",
        metavar="NAME=VALUE",
        default=[],
        help="parameter of the controller's design model only (repeatable): plant/model mismatch",
    )
    for key, opt in STATE_OPTS:
        unit = "m" if key == "x0" else "m/s" if key == "x0_dot" else "rad" if key in ("phi1", "phi2") else "rad/s"
        p.add_argument(
            f"--{opt}", dest=key, type=finite_float, default=None, help=f"initial {key} [{unit}] (default 0)"
        )
    p.add_argument("--t-final", type=positive_float, default=None, help="horizon [s] (default 10)")
    p.add_argument("--dt", type=positive_float, default=None, help="control period [s] (default 0.001)")
    p.add_argument("--substeps", type=positive_int, default=None, help="RK4 steps per control period (default 1)")
    p.add_argument("--u-max", type=positive_float, default=None, help="actuator saturation [N] (default none)")
    p.add_argument("--track-limit", type=positive_float, default=None, help="cart track half-length [m] (default none)")
    p.add_argument(
        "--method", choices=("auto", "numpy", "compiled"), default=None, help="simulation path (default auto)"
    )
    p.add_argument(
        "--config",
        metavar="FILE.toml",
        default=None,
        help="TOML with [plant], [model], [controller] (name + parameters) and [simulation] tables; "
        "command-line options override it",
    )


def load_config(path: str) -> dict[str, Any]:
    p = Path(path)
    if not p.is_file():
        raise CLIError(f"--config: no such file {path!r}")
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise CLIError(f"--config: {path} is not valid TOML ({exc})") from None
    unknown = sorted(set(data) - {"plant", "model", "controller", "simulation"})
    if unknown:
        raise CLIError(f"--config: unknown table(s) {', '.join(unknown)}; use plant, model, controller, simulation")
    sim_unknown = sorted(set(data.get("simulation", {})) - SIM_KEYS)
    if sim_unknown:
        raise CLIError(
            f"--config: unknown [simulation] key(s) {', '.join(sim_unknown)}; valid: {', '.join(sorted(SIM_KEYS))}"
        )
    return data


def plant_from(base: dict[str, Any], overrides: dict[str, str], option: str):
    from ..params import FIELD_NAMES, DIPCParams

    values: dict[str, Any] = dict(base)
    for key, text in overrides.items():
        if key not in FIELD_NAMES:
            raise CLIError(f"{option}: unknown plant parameter {key!r}; valid: {', '.join(FIELD_NAMES)}")
        try:
            values[key] = float(text)
        except ValueError:
            raise CLIError(f"{option}: {key} must be a number, got {text!r}") from None
    try:
        return DIPCParams.from_mapping(values, source=option)
    except ValueError as exc:
        raise CLIError(f"{option}: {exc}") from None


def build_run(args) -> dict[str, Any]:
    """Resolve config + options into the arguments of dipc.simulate (used by tests too)."""
    from ..controllers import make_controller

    cfg = load_config(args.config) if args.config else {}
    plant = plant_from(cfg.get("plant", {}), parse_assignments(args.param, "--param"), "--param")
    # the design model is the plant without its friction unless [model] / --model-param say otherwise
    model_base = {**plant.without_friction().to_dict(), **cfg.get("model", {})}
    model = plant_from(model_base, parse_assignments(args.model_param, "--model-param"), "--model-param")
    ctrl_cfg = dict(cfg.get("controller", {}))
    name = args.controller or ctrl_cfg.pop("name", "none")
    ctrl_cfg.pop("name", None)
    settings = {k: (",".join(str(x) for x in v) if isinstance(v, list) else str(v)) for k, v in ctrl_cfg.items()}
    settings.update(parse_assignments(args.set, "--set"))
    try:
        controller = make_controller(name, settings, model)
    except ValueError as exc:
        raise CLIError(f"--set: {exc}") from None
    sim = dict(cfg.get("simulation", {}))
    x0 = []
    for key, _ in STATE_OPTS:
        v = getattr(args, key)
        v = float(sim.get(key, 0.0)) if v is None else v
        if not math.isfinite(v):
            raise CLIError(f"initial {key} must be finite, got {v!r}")
        x0.append(v)
    opts = {}
    for key in ("t_final", "dt", "substeps", "u_max", "track_limit", "method"):
        v = getattr(args, key)
        opts[key] = sim.get(key) if v is None else v
    defaults = {"t_final": 10.0, "dt": 1e-3, "substeps": 1, "method": "auto"}
    for k, d in defaults.items():
        if opts[k] is None:
            opts[k] = d
    return {"controller": controller, "x0": np.array(x0), "params": plant, **opts}
