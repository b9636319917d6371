"""The run options shared by ``dipc simulate`` and every command built on a run (sweeps, tuning,
animation): controller and gains, plant, design model, initial state, horizon, step, limits and a
``--config`` TOML file.  :func:`add_run_options` declares them, :func:`build_run` resolves them into
the keyword arguments of :func:`dipc.simulate`.

Every value is checked by the schema of :mod:`dipc.config`, whether it comes from a flag or from
the file; an error names the flag (``--t-final``, ``--param m_c``) or the file, table and key
(``run.toml: [plant] mass``).  The flags of a table's fields come from the schema too: a table
declared there with ``kwargs=True`` (such as ``[simulation]``) or ``kwarg=...`` (such as a
``[realism]`` table) gets one flag per field that has one, and its values are passed to
:func:`dipc.simulate` (see :class:`dipc.config.Table`).
"""

from __future__ import annotations

import argparse
import inspect
import warnings
from typing import Any

import numpy as np

from ..config import TABLES, ConfigError, Field, check_run_size, table_fields
from ..config import load_config as _load_config_file
from ..tables import STATE_NAMES
from .common import CLIError, flag_error, parse_assignments, path_arg

__all__ = [
    "STATE_OPTS",
    "SIM_KEYS",
    "add_run_options",
    "load_config",
    "plant_from",
    "build_run",
    "run_seed",
    "flag_type",
    "controller_from",
    "controller_list",
    "controller_params",
    "resolve_controller",
]

#: (state name, flag without ``--``) of the initial-state options.
STATE_OPTS = tuple((k, k.replace("_", "-")) for k in STATE_NAMES)
#: The keys of ``[simulation]``.
SIM_KEYS = frozenset(table_fields("simulation"))


def flag_type(field: Field):
    """An argparse ``type=`` that checks a flag's text with the field's schema."""

    def parse(text: str):
        try:
            return field.parse(text, where=field.flag)
        except ConfigError as exc:
            # argparse prefixes "argument --flag:"; keep the schema's words without repeating the flag
            raise argparse.ArgumentTypeError(str(exc).removeprefix(f"{field.flag}: ")) from None

    parse.__name__ = field.kind
    return parse


def _field_help(f: Field) -> str:
    default = "none" if f.default is None else f"{f.default:g}" if isinstance(f.default, float) else str(f.default)
    unit = f" [{f.unit}]" if f.unit else ""
    return f"{f.help}{unit}, {f.range_text()} (default {default})"


def add_run_options(p) -> None:
    """Declare the run options on the argparse parser ``p``."""
    from ..controllers import CONTROLLERS

    p.add_argument(
        "--controller",
        default=None,
        metavar="NAME",
        help=f"control law: {', '.join(CONTROLLERS)}, an entry point of dipc.controllers, module.path:attr "
        "or path/to/file.py:attr (default: none, or [controller] name in --config)",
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
    for table in TABLES.values():
        if not table.has_flags:
            continue
        for f in table.fields({}):
            if f.flag is None:
                continue
            kw: dict[str, Any] = {"dest": f.name, "default": None, "help": _field_help(f)}
            if f.choices:
                kw["choices"] = f.choices
            else:
                kw["type"] = flag_type(f)
                kw["metavar"] = f.metavar or {"int": "N", "vector": "A,B,..."}.get(f.kind, "NUM")
            p.add_argument(f.flag, **kw)
    p.add_argument(
        "--config",
        metavar="FILE.toml",
        type=path_arg("--config"),
        default=None,
        help="TOML with " + ", ".join(f"[{t}]" for t in TABLES) + " tables (README: Configuration files); "
        "command-line options override it",
    )


def load_config(path: str) -> dict[str, dict[str, Any]]:
    """The validated tables of a ``--config`` file (errors name the file, the table and the key)."""
    try:
        return _load_config_file(path, "--config")
    except ConfigError as exc:
        raise CLIError(str(exc)) from None


class _Source:
    """Where the values of one run come from: the config file's tables and the command line."""

    def __init__(self, args) -> None:
        self.args = args
        self.file = args.config
        self.cfg = load_config(args.config) if args.config is not None else {}

    def table(self, name: str) -> dict[str, Any]:
        return self.cfg.get(name, {})

    def where(self, table: str, key: str) -> str:
        return f"{self.file}: [{table}] {key}" if self.file is not None else f"[{table}] {key}"


def plant_from(base: dict[str, Any], overrides: dict[str, str], option: str, base_where: str | None = None):
    """:class:`dipc.DIPCParams` from ``base`` values and ``NAME=VALUE`` texts of ``option``; an
    error names ``option`` and the parameter (or ``base_where`` when only the base is at fault)."""
    from ..params import FIELD_NAMES, DIPCParams

    fields = table_fields("plant")
    values: dict[str, Any] = dict(base)
    for key, text in overrides.items():
        if key not in fields:
            raise CLIError(f"{option}: unknown plant parameter {key!r}; valid: {', '.join(FIELD_NAMES)}")
        try:
            values[key] = fields[key].parse(text, where=f"{option} {key}")
        except ConfigError as exc:
            raise CLIError(str(exc)) from None
    who = option if overrides or base_where is None else base_where
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            return DIPCParams.from_mapping(values, source=who)
    except (ValueError, ArithmeticError, RuntimeWarning) as exc:
        raise CLIError(f"{who}: {exc}") from None


def _design_model(plant, src: _Source):
    """The controller's design model: the plant without its friction, then ``[model]``, then
    ``--model-param``."""
    model = src.table("model")
    base = {**plant.without_friction().to_dict(), **model}
    where = f"{src.file}: [model]" if model else None
    return plant_from(base, parse_assignments(src.args.model_param, "--model-param"), "--model-param", where)


def _controller_settings(name: str, src: _Source) -> tuple[dict[str, str], dict[str, str]]:
    """The controller's ``--set``-style settings and where each came from."""
    valid = {row[0] for row in _described(name)}
    settings: dict[str, str] = {}
    origin: dict[str, str] = {}
    for key, v in src.table("controller").items():
        if key == "name":
            continue
        if key not in valid:
            raise CLIError(
                f"{src.where('controller', key)}: not a parameter of controller {name!r}; "
                f"valid: {', '.join(sorted(valid)) or '(none)'}"
            )
        settings[key] = v if isinstance(v, str) else ",".join(repr(x) for x in v) if isinstance(v, tuple) else repr(v)
        origin[key] = src.where("controller", key)
    for key, text in parse_assignments(src.args.set, "--set").items():
        settings[key] = text
        origin[key] = f"--set {key}"
    return settings, origin


def _described(name: str):
    """The parameter rows of controller ``name``; a name that does not resolve is a CLIError of
    ``--controller`` (one line: the value and what is wrong)."""
    from ..controllers import describe_controller

    try:
        return describe_controller(name)[1]
    except ValueError as exc:
        raise CLIError(f"--controller: {exc}") from None


def controller_list(text: str, all_names: tuple[str, ...] | None = None) -> list[str]:
    """``"lqr,laws.py:pd"`` -> ``["lqr", "laws.py:pd"]``, each name resolved (dipc's own, an entry
    point, ``module:attr``, ``file.py:attr``; ``all`` -> ``all_names`` when given); a bad one is a
    CLIError of ``--controller`` naming it."""
    if all_names is not None and text.strip() == "all":
        return list(all_names)
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise CLIError(f"--controller: expected one or more comma-separated controllers, got {text!r}")
    if len(set(names)) != len(names):
        raise CLIError(f"--controller: {text!r} names a controller twice")
    for n in names:
        _described(n)
    return names


def controller_params(name: str) -> set[str]:
    """The parameter names of controller ``name`` (what ``--set`` may set)."""
    return {row[0] for row in _described(name)}


def _controller(src: _Source, model, model_who: str | None):
    name = src.args.controller or src.table("controller").get("name", "none")
    settings, origin = _controller_settings(name, src)
    return controller_from(name, settings, origin, model, model_who or ("--set" if src.args.set else None))


def controller_from(name: str, settings: dict[str, str], origin: dict[str, str], model, model_who: str | None):
    """``make_controller(name, settings, model)`` with its errors (and numpy/scipy warnings) as a
    CLIError naming the option they came from: ``origin[key]`` for a parameter's own error, else
    ``model_who`` (the option that changed the design model), else ``--controller``."""
    from ..controllers import make_controller

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            return make_controller(name, settings, model)
    except (ValueError, ArithmeticError, RuntimeWarning, np.linalg.LinAlgError) as exc:
        msg = str(flag_error(exc, {}))  # its words, not its arguments: those are origin's
        key = next((k for k in origin if msg.startswith(f"{k} ") or f"{k!r}" in msg), None)
        if key is not None:
            raise CLIError(f"{origin[key]}: {msg}") from None
        if "unknown parameter" in msg:
            raise CLIError(f"--set: {msg}") from None
        param = next((p for p in controller_params(name) if msg.startswith(f"{p}: ")), None)
        if param is not None:  # a parameter's own check (the MLP's weights): blame --set NAME
            raise CLIError(f"--set {msg}") from None
        if isinstance(exc, (RuntimeWarning, ArithmeticError)):
            msg = f"a numerical failure in its design ({msg})"
        raise CLIError(f"{model_who or '--controller'}: {name} cannot be designed on this model: {msg}") from None


def _model_who(src: _Source) -> str | None:
    """The option that changed the design model, if any (blamed when a design fails)."""
    a = src.args
    if a.model_param:
        return "--model-param " + ", ".join(parse_assignments(a.model_param, "--model-param"))
    if src.table("model"):
        return f"{src.file}: [model] " + ", ".join(src.table("model"))
    if a.param:
        return "--param " + ", ".join(parse_assignments(a.param, "--param"))
    if src.table("plant"):
        return f"{src.file}: [plant] " + ", ".join(src.table("plant"))
    return None


def _table_values(src: _Source, name: str) -> tuple[dict[str, Any], dict[str, str], set[str]]:
    """A kwargs table's values (flag over file over default), where each is set, which were given."""
    values: dict[str, Any] = {}
    labels: dict[str, str] = {}
    given: set[str] = set()
    file_values = src.table(name)
    for f in TABLES[name].fields({}):
        flag_value = getattr(src.args, f.name, None) if f.flag else None
        if flag_value is not None:
            values[f.name], labels[f.name] = flag_value, str(f.flag)
            given.add(f.name)
        elif f.name in file_values:
            values[f.name], labels[f.name] = file_values[f.name], src.where(name, f.name)
            given.add(f.name)
        else:
            values[f.name], labels[f.name] = f.default, f.flag or src.where(name, f.name)
    for f in TABLES[name].fields({}):
        if f.alias_of is not None:
            _resolve_alias(f, values, labels, given)
    return values, labels, given


def _resolve_alias(f: Field, values: dict[str, Any], labels: dict[str, str], given: set[str]) -> None:
    """A deprecated name (``--method``, ``[simulation] method``) sets its field with a warning."""
    target = str(f.alias_of)
    value, label = values.pop(f.name), labels.pop(f.name)
    if f.name not in given:
        return
    given.discard(f.name)
    if target in given and values[target] != value:
        raise CLIError(f"{label}: deprecated name of {labels[target]}, which says {values[target]!r}; give only one")
    instead = labels[target] if label.startswith("--") else label.removesuffix(f.name) + target
    warnings.warn(f"{label} is deprecated; use {instead}", DeprecationWarning, stacklevel=2)
    values[target] = value
    given.add(target)


def _plant_and_controller(src: _Source):
    args = src.args
    plant_where = f"{src.file}: [plant]" if src.table("plant") else None
    plant = plant_from(src.table("plant"), parse_assignments(args.param, "--param"), "--param", plant_where)
    model = _design_model(plant, src)
    return plant, _controller(src, model, _model_who(src))


def resolve_controller(args):
    """``(plant, controller)`` of ``--config`` ([plant], [model], [controller]), ``--param``,
    ``--model-param``, ``--controller`` and ``--set``, resolved as :func:`build_run` does (for the
    commands that take a controller but not a run, such as ``dipc analyze``)."""
    return _plant_and_controller(_Source(args))


def build_run(args) -> dict[str, Any]:
    """Resolve config + options into the arguments of :func:`dipc.simulate` (used by tests too):
    ``controller``, ``x0``, ``params`` and the ``[simulation]`` settings.  The run's size is
    checked before anything is allocated (:func:`dipc.config.check_run_size`)."""
    src = _Source(args)
    plant, controller = _plant_and_controller(src)
    sim, labels, given = _table_values(src, "simulation")
    x0 = np.array([sim.pop(k) for k in STATE_NAMES], dtype=np.float64)
    try:
        check_run_size(sim["t_final"], sim["dt"], sim["substeps"], sim["record_every"], labels=labels, given=given)
    except ConfigError as exc:
        raise CLIError(str(exc)) from None
    spec: dict[str, Any] = {"controller": controller, "x0": x0, "params": plant, **sim}
    for name, table in TABLES.items():
        if table.kwargs and name != "simulation":
            spec.update(_table_values(src, name)[0])
        elif table.kwarg is not None:
            _object_kwarg(spec, table, src)
    _record_every(spec, labels["record_every"])
    _check_realism(spec, src)
    return spec


def run_seed(seed: int | None, spec: dict[str, Any]) -> int | None:
    """The seed a run command passes to :func:`dipc.simulate`: ``--seed``; without it 0 (the
    documented default of ``--seed``) for a run with sensor noise, which needs a seed, else None."""
    realism = spec.get("realism")
    if seed is None and realism is not None and realism.has_noise:
        return 0
    return seed


def _check_realism(spec: dict[str, Any], src: _Source) -> None:
    """The realism's delay against the run: a whole number of control periods, not longer than the run."""
    realism = spec.get("realism")
    if realism is None:
        return
    from ..config import periods_of

    try:
        realism.delay_periods(spec["dt"], periods_of(spec["t_final"], spec["dt"]))
    except ValueError as exc:
        where = "--delay" if getattr(src.args, "delay", None) is not None else src.where("realism", "delay")
        raise CLIError(f"{where}: {str(exc).splitlines()[0]}") from None


def _object_kwarg(spec: dict[str, Any], table, src: _Source) -> None:
    """``spec[table.kwarg] = table.build(values set)`` when any of the table's values is set; an
    error names the flag or file key it mentions, else the table."""
    from ..sim import simulate

    values, labels, given = _table_values(src, table.name)
    if not given:
        return
    if table.kwarg not in inspect.signature(simulate).parameters:
        raise CLIError(f"{labels[sorted(given)[0]]}: this dipc.simulate does not take {table.kwarg} yet")
    chosen = {k: values[k] for k in given}
    try:
        spec[table.kwarg] = table.build(chosen) if table.build is not None else chosen
    except ValueError as exc:
        msg = str(exc).splitlines()[0]
        key = next((k for k in sorted(given, key=len, reverse=True) if k in msg), None)
        raise CLIError(f"{labels[key] if key else f'[{table.name}]'}: {msg}") from None


def _record_every(spec: dict[str, Any], label: str) -> None:
    """Pass ``record_every`` on only where it is not 1: the commands that hand the spec to
    something other than :func:`dipc.simulate` (a sweep, a tuning) do not take it."""
    if spec["record_every"] == 1:
        del spec["record_every"]
