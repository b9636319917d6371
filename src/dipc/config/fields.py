"""A setting of a run's configuration (:class:`Field`: type, unit, range, flag) and the error of a bad one.

A field checks a value decoded from TOML or given by a caller (:meth:`Field.check`) and a
command-line string (:meth:`Field.parse`) the same way.  Booleans are not numbers; dates, lists and
tables are refused where a number or a string is expected.  Errors are :class:`ConfigError` (a
``ValueError``) whose message names where the value came from.
"""

from __future__ import annotations

import datetime
import math
from dataclasses import dataclass
from typing import Any

__all__ = ["ConfigError", "Field", "describe_value"]


class ConfigError(ValueError):
    """A bad value, key, table, file or path; the message names where it came from."""


def describe_value(value: Any) -> str:
    """The TOML name of a decoded value's type, with the value where it is short (for messages)."""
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
            raise self._bad(where, describe_value(value))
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
                raise self._bad(where, describe_value(value))
            if self.choices and value not in self.choices:
                raise self._bad(where, repr(value))
            return value
        if self.kind == "int":
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, bool) or not isinstance(value, int):
                raise self._bad(where, describe_value(value))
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
                raise self._bad(where, describe_value(value))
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
