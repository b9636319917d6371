"""The validation schema of a run's configuration, and the bounds on a run's size.

Every table of a ``--config`` TOML file (``[plant]``, ``[model]``, ``[controller]``,
``[simulation]``, and any table declared later, such as ``[realism]``) is a :class:`Table` of
:class:`Field` s, each with its type, unit and range; the same fields check the command-line flags
that set them (:meth:`Field.parse`), so a value is validated once, the same way, wherever it comes
from.  Errors are :class:`ConfigError` (a ``ValueError``) whose message names where the value came
from: ``run.toml: [plant] mass: unknown key; valid: ...`` or ``--t-final: ...``.

Declaring a table is one statement::

    register_table(Table.of("realism", "sensor and actuator realism", (Field("tau_u", "float", "s", low=0), ...)))

Booleans are not numbers; dates, lists and tables are refused where a number or a string is
expected; unknown tables and keys are errors.

:func:`run_size` tells, before anything is allocated, how many control periods, RK4 steps, stored
samples and bytes a run needs; :func:`check_run_size` refuses one above :data:`MAX_RUN_BYTES` or
:data:`MAX_RUN_STEPS` with a message saying how much it would need and which setting reduces it.
"""

from __future__ import annotations

import datetime
import math
import os
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .runargs import MAX_STORED_FLOATS

__all__ = [
    "ConfigError",
    "Field",
    "Table",
    "TABLES",
    "register_table",
    "table_fields",
    "check_path_text",
    "read_toml",
    "validate",
    "load_config",
    "RunSize",
    "run_size",
    "check_run_size",
    "periods_of",
    "MAX_RUN_BYTES",
    "MAX_RUN_STEPS",
    "BYTES_PER_SAMPLE",
    "BYTES_PER_PERIOD",
    "NAME_MAX",
    "PATH_MAX",
]


class ConfigError(ValueError):
    """A bad value, key, table, file or path; the message names where it came from."""


# ---- fields ----------------------------------------------------------------------------------


def _toml_type(value: Any) -> str:
    """The TOML name of a decoded value's type (for messages)."""
    if isinstance(value, bool):
        return f"a boolean ({'true' if value else 'false'})"
    if isinstance(value, int):
        return f"an integer ({value})"
    if isinstance(value, float):
        return f"a number ({value!r})"
    if isinstance(value, str):
        return f"a string ({value!r})" if len(value) <= 40 else "a string"
    if isinstance(value, (datetime.datetime, datetime.date, datetime.time)):
        return f"a date/time ({value.isoformat()})"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


_KINDS = {"float": "a number", "int": "an integer", "str": "a string", "vector": "a list"}


@dataclass(frozen=True)
class Field:
    """One setting: ``kind`` is ``"float"``, ``"int"``, ``"str"`` (with ``choices``) or
    ``"vector"`` (``length`` numbers, a TOML list or, on the command line, ``a,b,c``; with
    ``scalar_ok`` one number is accepted too and kept as a float).

    Range: ``low``/``high`` bounds, exclusive when ``low_open``/``high_open``; ``None``: unbounded
    (numbers are always finite).  ``flag``: the command-line option that sets it, if any.
    ``default``: what an absent field means (``None``: not set).
    """

    name: str
    kind: str = "float"
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    length: int = 0
    default: Any = None
    flag: str | None = None
    help: str = ""
    nullable: bool = False
    scalar_ok: bool = False
    metavar: str | None = None
    alias_of: str | None = None  # a deprecated name of that field (one release)

    # -- text for messages and --help --
    def range_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        return " and ".join(parts) or "finite"

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"Field {self.name}: kind must be one of {', '.join(_KINDS)}, got {self.kind!r}")
        if self.kind == "vector" and self.length < 1:
            raise ValueError(f"Field {self.name}: a vector needs a length >= 1")

    def type_text(self) -> str:
        what = f"a list of {self.length} numbers" if self.kind == "vector" else _KINDS[self.kind]
        if self.kind == "vector" and self.scalar_ok:
            what = f"a number or {what}"
        return what + (f" [{self.unit}]" if self.unit else "")

    def describe(self) -> str:
        """``name: type [unit], range (default d)``."""
        d = "" if self.default is None else f" (default {self.default:g})" if isinstance(self.default, float) else ""
        return f"{self.name}: {self.type_text()}, {self.range_text()}{d}"

    # -- checks --
    def _bad(self, where: str, got: str) -> ConfigError:
        return ConfigError(f"{where}: expected {self.type_text()}, {self.range_text()}; got {got}")

    def _number(self, value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self._bad(where, _toml_type(value))
        try:
            v = float(value)
        except OverflowError:  # an integer beyond the float range
            raise self._bad(where, "an integer too large for a float") from None
        if not math.isfinite(v):
            raise self._bad(where, repr(v))
        return v

    def _in_range(self, v: float, where: str, shown: Any) -> None:
        lo_bad = self.low is not None and (v < self.low or (self.low_open and v == self.low))
        hi_bad = self.high is not None and (v > self.high or (self.high_open and v == self.high))
        if lo_bad or hi_bad:
            raise self._bad(where, repr(shown))

    def check(self, value: Any, where: str) -> Any:
        """The value as the field's Python type; a :class:`ConfigError` naming ``where`` if it is
        of the wrong type or out of range (``value`` as decoded from TOML or given by a caller)."""
        if value is None and self.nullable:
            return None
        if self.kind == "str":
            if not isinstance(value, str):
                raise self._bad(where, _toml_type(value))
            if self.choices and value not in self.choices:
                raise self._bad(where, repr(value))
            return value
        if self.kind == "int":
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, bool) or not isinstance(value, int):
                raise self._bad(where, _toml_type(value))
            self._in_range(value, where, value)
            return value
        if self.kind == "vector":
            if self.scalar_ok and not isinstance(value, (list, tuple)):
                return Field(self.name, "float", self.unit, self.low, self.high, self.low_open, self.high_open).check(
                    value, where
                )
            if isinstance(value, tuple):
                value = list(value)
            if not isinstance(value, list) or len(value) != self.length:
                raise self._bad(where, _toml_type(value))
            out = tuple(self._number(v, f"{where}[{i}]") for i, v in enumerate(value))
            for v in out:
                self._in_range(v, where, list(value))
            return out
        v = self._number(value, where)
        self._in_range(v, where, value)
        return v

    def parse(self, text: str, where: str | None = None) -> Any:
        """A command-line string as the field's value (same checks as :meth:`check`)."""
        where = where or self.flag or self.name
        s = str(text).strip()
        if self.kind == "str":
            return self.check(s, where)
        if self.kind == "vector":
            parts = [p.strip() for p in s.replace(";", ",").split(",") if p.strip()]
            if self.scalar_ok and len(parts) == 1:
                return self.check(_parse_number(parts[0], self, where), where)
            return self.check([_parse_number(p, self, where) for p in parts], where)
        if self.kind == "int":
            try:
                return self.check(int(s), where)
            except ValueError as exc:
                if isinstance(exc, ConfigError):
                    raise
                raise self._bad(where, repr(text)) from None
        return self.check(_parse_number(s, self, where), where)


def _parse_number(s: str, field: Field, where: str) -> float:
    try:
        return float(s)
    except ValueError:
        raise field._bad(where, repr(s)) from None


# ---- tables ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Table:
    """One TOML table: its name, what it is for, and its fields (``fields(raw)`` may depend on the
    table's own content, e.g. ``[controller]`` on its ``name``).

    How the run commands use it (``dipc.cli.options``): with ``kwargs=True`` each field with a
    ``flag`` becomes a command-line option and each value a keyword argument of
    :func:`dipc.simulate` of the same name (``[simulation]``); with ``kwarg="name"`` the fields get
    their flags too and the values set (flag or file) become one object ``build(values)`` passed as
    ``simulate(name=...)`` (e.g. ``[realism]``: ``kwarg="realism", build=lambda v: Realism(**v)``).
    """

    name: str
    doc: str
    fields: Callable[[Mapping[str, Any]], tuple[Field, ...]]
    kwargs: bool = False
    kwarg: str | None = None
    build: Callable[[dict[str, Any]], Any] | None = None

    @property
    def has_flags(self) -> bool:
        return self.kwargs or self.kwarg is not None

    @classmethod
    def of(
        cls,
        name: str,
        doc: str,
        fields: tuple[Field, ...],
        kwargs: bool = False,
        kwarg: str | None = None,
        build: Callable[[dict[str, Any]], Any] | None = None,
    ) -> Table:
        """A table with a fixed set of fields."""
        return cls(name, doc, lambda _raw: fields, kwargs, kwarg, build)


TABLES: dict[str, Table] = {}


def register_table(table: Table) -> Table:
    """Declare a table (its name must be new)."""
    if table.name in TABLES:
        raise ValueError(f"table [{table.name}] is already declared")
    TABLES[table.name] = table
    return table


def table_fields(name: str, raw: Mapping[str, Any] | None = None) -> dict[str, Field]:
    """The fields of table ``name`` (for ``raw`` content, where they depend on it)."""
    return {f.name: f for f in TABLES[name].fields(raw or {})}


def _plant_fields(_raw: Mapping[str, Any]) -> tuple[Field, ...]:
    """Every field of :class:`dipc.DIPCParams`, with its unit; a field whose default is 0 (friction)
    may be 0, every other must be positive (DIPCParams then checks ``r_i <= L_i``)."""
    from .params import DIPCParams

    return tuple(
        Field(name, "float", unit, low=0.0, low_open=default != 0.0, default=default, help=desc)
        for name, unit, default, desc in DIPCParams.describe()
    )


def _controller_fields(raw: Mapping[str, Any]) -> tuple[Field, ...]:
    """``name`` and the parameters of the controller it names (their ranges are checked by the
    controller itself; see ``dipc controllers``)."""
    from .controllers import CONTROLLERS

    name_field = Field("name", "str", choices=tuple(CONTROLLERS), default="none", help="control law")
    name = raw.get("name")
    # without a name (given on the command line instead) any controller's parameter may appear
    classes = [CONTROLLERS[name]] if isinstance(name, str) and name in CONTROLLERS else list(CONTROLLERS.values())
    params: dict[str, Field] = {}
    for cls in classes:
        for s in cls.specs:
            params.setdefault(s.name, Field(s.name, "vector" if s.vector else "float", s.unit, length=s.vector))
    return (name_field, *params.values())


#: The values of ``[simulation] backend`` / ``--backend``.
BACKENDS: tuple[str, ...] = ("auto", "compiled", "numpy")
_UNIT_OF_STATE = {"x0": "m", "x0_dot": "m/s", "phi1": "rad", "phi1_dot": "rad/s", "phi2": "rad", "phi2_dot": "rad/s"}


def _simulation_fields() -> tuple[Field, ...]:
    from .tables import STATE_NAMES

    state = tuple(
        Field(k, "float", _UNIT_OF_STATE[k], default=0.0, flag=f"--{k.replace('_', '-')}", help=f"initial {k}")
        for k in STATE_NAMES
    )
    return state + (
        Field("t_final", "float", "s", low=0.0, low_open=True, default=10.0, flag="--t-final", help="horizon"),
        Field("dt", "float", "s", low=0.0, low_open=True, default=1e-3, flag="--dt", help="control period"),
        Field("substeps", "int", "", low=1, default=1, flag="--substeps", help="RK4 steps per control period"),
        Field(
            "record_every",
            "int",
            "",
            low=1,
            default=1,
            flag="--record-every",
            help="store every K-th control period (and the last), for long runs",
            metavar="K",
        ),
        Field("u_max", "float", "N", low=0.0, low_open=True, flag="--u-max", help="actuator saturation"),
        Field("track_limit", "float", "m", low=0.0, low_open=True, flag="--track-limit", help="cart track half-length"),
        Field(
            "backend",
            "str",
            choices=BACKENDS,
            default="auto",
            flag="--backend",
            help="simulation backend: the compiled engine, the numpy loop, or auto (compiled where it can)",
        ),
        Field(
            "method",
            "str",
            choices=BACKENDS,
            flag="--method",
            help="deprecated name of --backend (one release)",
            alias_of="backend",
        ),
    )


register_table(Table("plant", "the simulated plant: fields of DIPCParams", _plant_fields))
register_table(Table("model", "the controller's design model (default: the plant)", _plant_fields))
register_table(Table("controller", "the control law: name and its parameters", _controller_fields))
register_table(Table.of("simulation", "initial state, horizon, step, limits", _simulation_fields(), kwargs=True))


def _realism_fields() -> tuple[Field, ...]:
    """The fields of :class:`dipc.Realism` (``docs/realism.md``); every one off by default."""
    return (
        Field("tau_u", "float", "s", low=0.0, flag="--tau-u", help="actuator lag time constant (0: none)"),
        Field("du_max", "float", "N/s", low=0.0, low_open=True, flag="--du-max", help="slew-rate limit of the force"),
        Field("delay", "float", "s", low=0.0, flag="--delay", help="measurement delay, whole control periods"),
        Field(
            "noise_std",
            "vector",
            "",
            low=0.0,
            length=6,
            scalar_ok=True,
            flag="--noise-std",
            help="sensor noise std, one value or six comma-separated (x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)",
        ),
        Field("quant_x0", "float", "m", low=0.0, low_open=True, flag="--quant-x0", help="encoder resolution of x0"),
        Field(
            "quant_phi",
            "float",
            "rad",
            low=0.0,
            low_open=True,
            flag="--quant-phi",
            help="encoder resolution of the angles",
        ),
        Field(
            "velocity",
            "str",
            choices=("true", "diff"),
            flag="--velocity",
            help="velocities the controller sees: exact, or differenced measured positions",
        ),
        Field(
            "velocity_cutoff",
            "float",
            "Hz",
            low=0.0,
            low_open=True,
            flag="--velocity-cutoff",
            help="low-pass cutoff of the differenced velocities (needs --velocity diff)",
        ),
    )


def _build_realism(values: dict[str, Any]):
    from .realism import Realism

    return Realism(**values)


register_table(
    Table.of(
        "realism",
        "actuator lag and slew limit, measurement delay, sensor noise, quantisation, velocity estimation",
        _realism_fields(),
        kwarg="realism",
        build=_build_realism,
    )
)


# ---- files -----------------------------------------------------------------------------------

#: Longest file name (one path component) and path accepted [characters].
NAME_MAX = 255
PATH_MAX = 4096


def check_path_text(text: Any, option: str) -> str:
    """A path given by the user: not empty, no NUL, each name at most :data:`NAME_MAX` and the
    whole at most :data:`PATH_MAX` characters (before the filesystem is asked anything)."""
    s = os.fspath(text) if isinstance(text, os.PathLike) else text
    if not isinstance(s, str):
        raise ConfigError(f"{option}: expected a path, got {_toml_type(s)}")
    if s.strip() == "":
        raise ConfigError(f"{option}: the path must not be empty")
    if "\0" in s:
        raise ConfigError(f"{option}: the path contains a NUL character")
    if len(s) > PATH_MAX:
        raise ConfigError(f"{option}: the path is too long ({len(s)} characters; the limit is {PATH_MAX})")
    longest = max(Path(s).parts, key=len, default="")
    if len(longest.encode("utf-8", "surrogateescape")) > NAME_MAX:
        raise ConfigError(
            f"{option}: file name too long ({len(longest)} characters; the limit is {NAME_MAX}): {longest[:40]}..."
        )
    return s


def read_toml(path: str | os.PathLike, option: str = "--config") -> dict[str, Any]:
    """Decode a TOML file; every error names ``option`` and the file."""
    s = check_path_text(path, option)
    p = Path(s)
    if not p.exists():
        raise ConfigError(f"{option}: no such file {s!r}")
    if not p.is_file():
        raise ConfigError(f"{option}: {s!r} is not a file")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{option}: cannot read {s!r} ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{option}: {s}: not UTF-8 text (byte {exc.start}); a TOML file is UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{option}: {s}: not valid TOML ({exc})") from None


def validate(doc: Mapping[str, Any], source: str) -> dict[str, dict[str, Any]]:
    """Check every table and key of a decoded document against :data:`TABLES`; returns the values
    as the fields' types.  ``source`` (the file name) starts every message."""
    out: dict[str, dict[str, Any]] = {}
    for tname, raw in doc.items():
        if tname not in TABLES:
            raise ConfigError(f"{source}: [{tname}]: unknown table; valid: {', '.join(TABLES)}")
        if not isinstance(raw, dict):
            raise ConfigError(f"{source}: {tname}: expected a table [{tname}], got {_toml_type(raw)}")
        fields = table_fields(tname, raw)
        values = {}
        for key, value in raw.items():
            where = f"{source}: [{tname}] {key}"
            if key not in fields:
                raise ConfigError(f"{where}: unknown key; valid: {', '.join(fields)}")
            values[key] = fields[key].check(value, where)
        out[tname] = values
    return out


def load_config(path: str | os.PathLike, option: str = "--config") -> dict[str, dict[str, Any]]:
    """:func:`read_toml` then :func:`validate` (messages start with the file name)."""
    return validate(read_toml(path, option), str(path))


# ---- run size --------------------------------------------------------------------------------

#: Largest memory a single run may store [bytes]: :data:`dipc.runargs.MAX_STORED_FLOATS` floats,
#: the limit :func:`dipc.simulate` enforces itself (here checked first, to name the option).
MAX_RUN_BYTES = int(MAX_STORED_FLOATS) * 8
#: Most RK4 steps a single run may take (about two minutes on the compiled path at ~50 ns/step).
MAX_RUN_STEPS = 2_000_000_000
#: Stored per recorded sample: state (6), force, command, time [8-byte floats] (as in dipc.simulate).
BYTES_PER_SAMPLE = 9 * 8
#: Stored per control period whatever is recorded, when the run has a disturbance array (one sample
#: per period).  (The time grid and the stored arrays are assumed to be those of the recorded
#: samples only, as with ``simulate(record_every=K)``.)
BYTES_PER_PERIOD = 8


@dataclass(frozen=True)
class RunSize:
    """What a run needs (floats: a run may be too big for an int): ``periods`` control periods,
    ``steps`` RK4 steps, ``samples`` stored samples, ``bytes`` of memory."""

    periods: float
    steps: float
    samples: float
    bytes: float


def run_size(t_final: float, dt: float, substeps: int = 1, record_every: int = 1, disturbance: bool = False) -> RunSize:
    """The size of a run, computed in floating point (no overflow for any finite input);
    ``disturbance``: the run is given a disturbance array (one sample per period)."""
    periods = float(t_final) / float(dt)
    periods = float(round(periods)) if periods < 1e18 else periods
    if periods < 1e18:
        n = int(periods)
        samples = float(min(n // record_every + 2, n + 1))
    else:
        samples = periods / record_every
    per_period = periods * BYTES_PER_PERIOD if disturbance else 0.0
    return RunSize(periods, periods * substeps, samples, samples * BYTES_PER_SAMPLE + per_period)


def _human(n: float) -> str:
    if not math.isfinite(n) or n >= 1e30:
        return "more than 1e30 bytes"
    for unit, size in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


class _Where:
    """Where each run setting came from: ``labels[name]`` (a flag or ``file: [table] key``) and
    which of them the user gave; the culprit of a refusal is the first given, else the first."""

    def __init__(self, labels: Mapping[str, str] | None, given) -> None:
        self.labels = dict(labels or {})
        self.given = set(given or ())

    def label(self, name: str) -> str:
        return self.labels.get(name, name)

    def culprit(self, *names: str) -> str:
        return self.label(next((n for n in names if n in self.given), names[0]))


def periods_of(t_final: float, dt: float, labels: Mapping[str, str] | None = None, given=()) -> int:
    """Control periods in ``t_final``: at least one, a whole number, at most 1e18 (else a
    :class:`ConfigError` naming the setting: ``labels`` maps ``t_final``/``dt`` to a flag or a
    ``file: [table] key``, ``given`` lists those the user set)."""
    w = _Where(labels, given)
    periods = float(t_final) / float(dt)
    if not periods <= 1e18:
        raise ConfigError(
            f"{w.culprit('t_final', 'dt')}: t_final {t_final:g} s / dt {dt:g} s is {periods:.3g} control periods; "
            f"the limit is {MAX_RUN_STEPS:.3g} RK4 steps"
        )
    n = int(round(periods))
    if n < 1:
        raise ConfigError(f"{w.culprit('t_final', 'dt')}: t_final {t_final:g} s is shorter than dt {dt:g} s")
    if abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise ConfigError(
            f"{w.culprit('t_final', 'dt')}: t_final {t_final:g} s is not a whole number of control periods dt {dt:g} s"
        )
    return n


def check_run_size(
    t_final: float,
    dt: float,
    substeps: int = 1,
    record_every: int = 1,
    labels: Mapping[str, str] | None = None,
    given=(),
    disturbance: bool = False,
) -> RunSize:
    """:func:`run_size`, refused with a :class:`ConfigError` unless :func:`periods_of` accepts it
    and it stays within :data:`MAX_RUN_STEPS` and :data:`MAX_RUN_BYTES`.  ``labels`` maps each
    setting (``t_final``, ``dt``, ``substeps``, ``record_every``) to where it is set (``"--t-final"``,
    ``"run.toml: [simulation] dt"``), ``given`` lists those the user set; the message names the
    setting and says how much the run would need and what reduces it."""
    w = _Where(labels, given)
    periods_of(t_final, dt, labels, given)
    size = run_size(t_final, dt, substeps, record_every, disturbance)
    if size.steps > MAX_RUN_STEPS:
        who = w.culprit("substeps", "t_final", "dt") if substeps > 1 else w.culprit("t_final", "dt")
        raise ConfigError(
            f"{who}: the run would take {size.steps:.3g} RK4 steps ({size.periods:.3g} control periods x "
            f"{substeps} substeps); the limit is {MAX_RUN_STEPS:.3g}: shorten t_final, raise dt or lower substeps"
        )
    if size.bytes > MAX_RUN_BYTES:
        room = MAX_RUN_BYTES - (size.periods * BYTES_PER_PERIOD if disturbance else 0.0)
        if room > 4 * BYTES_PER_SAMPLE:
            k = math.ceil(size.periods / (room / BYTES_PER_SAMPLE - 2))
            hint = f"store every K-th sample with {w.label('record_every')} {k} (or more)"
        else:
            hint = "shorten t_final or raise dt"
        raise ConfigError(
            f"{w.culprit('t_final', 'dt', 'record_every')}: the run would store {size.samples:.4g} samples "
            f"({_human(size.bytes)}); the limit is {_human(MAX_RUN_BYTES)}: {hint}"
        )
    return size
