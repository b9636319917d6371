"""The one law interface: ``law(t, y, p) -> u`` [N], with its declared parameters.

A :class:`Law` is a pure function of the time ``t`` [s], what the controller sees ``y`` (6 floats,
the paper's state order ``x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot``) and a parameter vector
``p`` (float64), plus the declaration of its parameters (:class:`Param`: name, default, unit,
description and, for ``dipc tune``, bounds and a scale).  dipc's DB-SMC, LQR, SMC and no-control
are laws of this form (:mod:`dipc.kernels.laws`); their controller classes are the design step that
turns gains and a design model into ``p``.  A user's law declares its parameters and ``p`` is their
values, concatenated in the declared order::

    import dipc

    @dipc.law(params=[dipc.Param("k", default=(10.0, 5.0, -80.0, -5.0, 120.0, 10.0), vector=6, unit="N/SI")])
    def pd(t, y, p):
        u = 0.0
        for i in range(6):
            u -= p[i] * y[i]
        return u

    run = dipc.simulate(pd, dipc.PAPER_X0)                 # the defaults
    run = dipc.simulate(pd.controller(k=(...)), dipc.PAPER_X0)   # a LawController (law_controller.py)

A law that numba can compile (``@numba.njit`` or plain Python in numba's subset) runs in the
compiled engine (:mod:`dipc.engine`); ``y`` is then a tuple of 6 floats and ``p`` a float64 array
(a tuple of floats in the lanes of a batch), so a law indexes both (``y[i]``, ``p[i]``).  Any other
Python callable ``(t, y) -> u`` runs on the numpy path (``docs/custom-controllers.md``).
"""

from __future__ import annotations

import hashlib
import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..params import DIPCParams

if TYPE_CHECKING:
    from .law_controller import LawController

__all__ = ["Param", "Law", "law", "parse_vector", "python_function", "python_law", "describe_params"]

#: Scales of a parameter's search range (``dipc tune``).
SCALES = ("linear", "log")


def parse_vector(text: str, n: int, name: str) -> tuple[float, ...]:
    """``n`` finite numbers from ``"a,b,c"`` (``;`` also separates); ``ValueError`` naming ``name``."""
    parts = [p for p in str(text).replace(";", ",").split(",") if p.strip() != ""]
    if len(parts) != n:
        raise ValueError(f"{name} needs {n} comma-separated numbers, got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{name} needs {n} comma-separated numbers, got {text!r}") from None
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {text!r}")
    return values


@dataclass(frozen=True)
class Param:
    """One declared parameter of a law (for ``dipc controllers``, ``--set`` and ``dipc tune``).

    Parameters
    ----------
    name : str
        The name ``--set NAME=VALUE`` and the TOML ``[controller]`` table use.
    unit, description : str
        For the listing.
    vector : int
        0 for a scalar; ``n > 0`` for a vector of ``n`` numbers (comma-separated on the command line).
    default : float or tuple of float, optional
        The value when none is given (required for a user's law; dipc's own controllers keep their
        defaults in their dataclass fields).
    bounds : (float, float), optional
        The search range of ``dipc tune``.
    scale : {"linear", "log"}
        How ``dipc tune`` searches the range.
    kind : {"number", "text"}
        ``"text"`` for a parameter that is a string (a file name, a choice), not part of ``p``
        (a controller class reads it in its design step).
    """

    name: str
    unit: str = ""
    description: str = ""
    vector: int = 0
    default: Any = None
    bounds: tuple[float, float] | None = None
    scale: str = "linear"
    kind: str = "number"

    def __post_init__(self) -> None:
        if self.kind not in ("number", "text"):
            raise ValueError(f"Param {self.name}: kind must be 'number' or 'text', got {self.kind!r}")
        if not str(self.name).isidentifier():
            raise ValueError(f"Param: name must be an identifier, got {self.name!r}")
        if self.scale not in SCALES:
            raise ValueError(f"Param {self.name}: scale must be one of {', '.join(SCALES)}, got {self.scale!r}")
        if self.bounds is not None:
            lo, hi = (float(v) for v in self.bounds)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi) or (self.scale == "log" and lo <= 0):
                raise ValueError(f"Param {self.name}: bounds must be finite with low < high (> 0 on a log scale)")
            object.__setattr__(self, "bounds", (lo, hi))
        if self.default is not None:
            object.__setattr__(self, "default", self.check(self.default))

    @property
    def size(self) -> int:
        """Entries of ``p`` this parameter takes."""
        return self.vector if self.vector else 1

    def check(self, value) -> float | tuple[float, ...]:
        """``value`` as a float (or a tuple of ``vector`` floats), finite; ``ValueError`` naming it."""
        if isinstance(value, str):
            return self.parse(value)
        if self.vector:
            try:
                values = tuple(float(v) for v in np.asarray(value, dtype=np.float64).reshape(-1))
            except (TypeError, ValueError):
                raise ValueError(f"{self.name} needs {self.vector} numbers, got {value!r}") from None
            if len(values) != self.vector or not all(map(math.isfinite, values)):
                raise ValueError(f"{self.name} needs {self.vector} finite numbers, got {value!r}")
            return values
        if isinstance(value, bool):
            raise ValueError(f"{self.name} must be a number, got {value!r}")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{self.name} must be a number, got {value!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"{self.name} must be finite, got {value!r}")
        return v

    def parse(self, text: str) -> float | tuple[float, ...]:
        """The value of ``--set NAME=TEXT``."""
        if self.vector:
            return parse_vector(text, self.vector, self.name)
        try:
            v = float(text)
        except ValueError:
            raise ValueError(f"{self.name} must be a number, got {text!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"{self.name} must be finite, got {text!r}")
        return v


def python_function(fn: Callable) -> Callable:
    """The plain Python function of ``fn`` (a numba dispatcher's ``py_func``, else ``fn``)."""
    return getattr(fn, "py_func", fn)


def _source_digest(*fns) -> str:
    """16 hex digits of SHA-256 over the qualified names and the source files of ``fns`` (a law's
    compiled code depends on its file: an edit there selects a fresh compile cache)."""
    h = hashlib.sha256()
    for fn in fns:
        if fn is None:
            continue
        py = python_function(fn)
        h.update(f"{getattr(py, '__module__', '')}:{getattr(py, '__qualname__', repr(py))}".encode())
        try:
            h.update(Path(inspect.getsourcefile(py)).read_bytes())
        except (OSError, TypeError):
            h.update(py.__code__.co_code)
    return h.hexdigest()[:16]


@dataclass(frozen=True, eq=False)
class Law:
    """A control law ``fn(t, y, p) -> u`` [N] and its declared parameters.

    Parameters
    ----------
    fn : callable
        ``fn(t, y, p) -> u``: a pure function of the time [s], what the controller sees (6 floats)
        and the parameter vector.  ``@numba.njit`` or plain Python in numba's subset to run compiled.
    name : str
        The name in records and listings (default: the function's name).
    params : sequence of Param
        The declared parameters; ``p`` is their values concatenated in this order (unless a
        controller class packs ``p`` itself, as dipc's own do).
    description : str
        One line for ``dipc controllers``.
    fn_t : callable, optional
        The engine's fast form ``fn_t(t, y, p, s1, c1, s2, c2)`` with the sines and cosines of
        ``y``'s angles given (the engine computes them once per step); the same number as ``fn``.
    length : int, optional
        The length of ``p`` when a controller class packs it (dipc's own laws); default: the
        entries of the declared parameters.
    jit : bool
        False for a law that is not meant for numba (a Python callable, :func:`python_law`): it
        runs on the numpy path without trying to compile.
    parts : tuple of Law
        The laws this one calls (a composition, such as a swing-up with a user's catch): their keys
        enter its :attr:`key`, so an edit to one of them selects a fresh compile cache.
    """

    fn: Callable
    name: str = ""
    params: tuple[Param, ...] = ()
    description: str = ""
    fn_t: Callable | None = None
    length: int | None = None
    jit: bool = True
    parts: tuple[Law, ...] = ()

    def __post_init__(self) -> None:
        if not callable(self.fn):
            raise ValueError(f"Law: fn must be callable, got {type(self.fn).__name__}")
        py = python_function(self.fn)
        try:
            inspect.signature(py).bind(0.0, (0.0,) * 6, ())
        except (TypeError, ValueError):
            raise ValueError(f"law {self.name or getattr(py, '__name__', '?')}: must take (t, y, p)") from None
        name = self.name or getattr(py, "__name__", "law")
        object.__setattr__(self, "name", str(name))
        params = tuple(self.params)
        for p in params:
            if not isinstance(p, Param):
                raise ValueError(f"law {name}: params must be dipc.Param objects, got {type(p).__name__}")
        names = [p.name for p in params]
        if len(set(names)) != len(names):
            raise ValueError(f"law {name}: parameter names repeat: {', '.join(names)}")
        object.__setattr__(self, "params", params)
        parts = tuple(self.parts)
        for part in parts:
            if not isinstance(part, Law):
                raise ValueError(f"law {name}: parts must be dipc.Law objects, got {type(part).__name__}")
        object.__setattr__(self, "parts", parts)

    @property
    def key(self) -> str:
        """``<name>-<digest of its source file>`` (and of its :attr:`parts`' keys): what the engine's
        compile cache of the law is named by (computed at the first compiled use, not when the law is
        made)."""
        key = self.__dict__.get("_key")
        if key is None:
            digest = _source_digest(self.fn, self.fn_t)
            if self.parts:
                joined = "+".join([digest, *(part.key for part in self.parts)])
                digest = hashlib.sha256(joined.encode()).hexdigest()[:16]
            key = f"{_safe(self.name)}-{digest}"
            object.__setattr__(self, "_key", key)
        return key

    @property
    def size(self) -> int:
        """Entries of ``p``: ``length``, or those of the declared parameters."""
        return int(self.length) if self.length is not None else sum(p.size for p in self.params)

    def py(self, t, y, p) -> float:
        """The law evaluated as plain Python (the numpy path)."""
        return python_function(self.fn)(t, y, p)

    def py_t(self, t, y, p, s1, c1, s2, c2) -> float:
        """The engine's form evaluated as plain Python (``fn`` when there is no ``fn_t``)."""
        if self.fn_t is None:
            return python_function(self.fn)(t, y, p)
        return python_function(self.fn_t)(t, y, p, s1, c1, s2, c2)

    def controller(self, model: DIPCParams | None = None, **values) -> LawController:
        """The law with parameter ``values`` (the defaults for the others) and a design ``model``."""
        from .law_controller import LawController

        return LawController(self, values, model)

    def __repr__(self) -> str:
        return f"Law({self.name!r}, params={[p.name for p in self.params]})"


def python_law(fn: Callable, name: str = "") -> Law:
    """A Python callable ``fn(t, y) -> u`` as a :class:`Law` without parameters that runs on the
    numpy path (``jit=False``)."""

    def call(t, y, p):
        return fn(t, y)

    call.__qualname__ = f"python_law.{getattr(fn, '__qualname__', type(fn).__name__)}"
    return Law(call, name=name or getattr(fn, "__name__", type(fn).__name__), jit=False)


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in name)[:40] or "law"


def law(fn: Callable | None = None, *, name: str = "", params=(), description: str = "", fn_t=None):
    """Decorator: ``@dipc.law(params=[...])`` makes a :class:`Law` of a function ``(t, y, p) -> u``.

    Also usable bare (``@dipc.law``) for a law without parameters.
    """

    def deco(f):
        desc = description or (inspect.getdoc(python_function(f)) or "").split("\n")[0]
        return Law(f, name=name, params=tuple(params), description=desc, fn_t=fn_t)

    return deco if fn is None else deco(fn)


def describe_params(params) -> list[tuple[str, str, str, str]]:
    """Rows ``(name, default, unit, description)`` of declared parameters."""
    rows = []
    for p in params:
        d = p.default
        text = "" if d is None else ",".join(f"{v:g}" for v in d) if isinstance(d, tuple) else f"{d:g}"
        rows.append((p.name, text, p.unit, p.description))
    return rows
