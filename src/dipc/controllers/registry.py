"""Controllers by name: dipc's own, a package's entry points, and ``module:attr`` / ``file.py:attr``.

A name given to ``--controller`` (or ``[controller] name`` in TOML) is, in this order:

* one of dipc's own (``dbsmc``, ``lqr``, ``smc``, ``none``: :data:`CONTROLLERS`);
* a name a package declares in the entry-point group ``dipc.controllers`` (its value an object
  of the forms below: ``mypkg.laws:pd``);
* ``module.path:attribute`` (an importable module) or ``path/to/file.py:attribute`` (a file).

The attribute is a :class:`~dipc.Law` (its declared parameters are what ``--set`` sets), a
controller class of dipc's kind (a :class:`~dipc.controllers.ControllerBase` subclass), or a plain
Python callable ``(t, y) -> u`` [N] (no parameters; it runs on the numpy path).  Every error is a
``ValueError`` naming the value and what is wrong.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import sys
from pathlib import Path

import numpy as np

from ..params import DIPCParams
from .base import ControllerBase, NoControl
from .dbsmc import DBSMC
from .energy import EnergySwingUp
from .law import Law, describe_params, python_law
from .law_controller import LawController, central_gain
from .lqr import LQR
from .mlp import MLP
from .smc import SMC
from .swingup import SwingUp

__all__ = [
    "CONTROLLERS",
    "ENTRY_POINT_GROUP",
    "PythonController",
    "resolve",
    "make_controller",
    "entry_point_names",
    "describe_controller",
]

#: dipc's own controllers by name.
CONTROLLERS: dict[str, type[ControllerBase]] = {
    "dbsmc": DBSMC, "lqr": LQR, "smc": SMC, "mlp": MLP, "swingup": SwingUp, "energy": EnergySwingUp,
    "none": NoControl,
}  # fmt: skip
#: The entry-point group in which a package declares its laws.
ENTRY_POINT_GROUP = "dipc.controllers"


class PythonController:
    """A plain Python callable ``(t, y) -> u`` as a controller (the numpy path; no parameters)."""

    def __init__(self, fn, name: str = "") -> None:
        self.fn = fn
        self.name = name or getattr(fn, "__name__", type(fn).__name__)
        self.description = (inspect.getdoc(fn) or "a Python callable (t, y) -> u").split("\n")[0]
        self.law = python_law(fn, self.name)
        #: No design model of its own: Table 1 (for the analysis of ``dipc analyze``).
        self.model = DIPCParams()

    def __call__(self, t, y) -> float:
        return self.fn(t, y)

    def __reduce__(self):
        spec = self.__dict__.get("spec")
        if spec is None:
            return (PythonController, (self.fn, self.name))
        return (_python_from_spec, (spec, self.name))

    def packed(self) -> np.ndarray:
        """No parameters: an empty vector."""
        return np.zeros(0)

    def params_dict(self) -> dict:
        return {}

    def gain_at_upright(self, h: float = 1e-6) -> np.ndarray:
        """``du/dx`` at the upright by central differences (:func:`dipc.controllers.law.central_gain`)."""
        return central_gain(self, h)


def entry_point_names() -> dict[str, str]:
    """``{name: value}`` of the entry points of the group ``dipc.controllers``."""
    import importlib.metadata  # noqa: PLC0415 (only where a name is looked up, not at import dipc)

    return {ep.name: ep.value for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}


def _import_file(path: Path, spec: str):
    key = hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:12]
    name = f"dipc_user_{''.join(c if c.isalnum() else '_' for c in path.stem)}_{key}"
    if name in sys.modules:
        return sys.modules[name]
    mod_spec = importlib.util.spec_from_file_location(name, path)
    if mod_spec is None or mod_spec.loader is None:
        raise ValueError(f"{spec}: {path} is not a Python file")
    module = importlib.util.module_from_spec(mod_spec)
    sys.modules[name] = module
    try:
        mod_spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[name]
        raise ValueError(f"{spec}: importing {path} failed: {type(exc).__name__}: {_line(exc)}") from None
    return module


def _line(exc) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _load(spec: str, shown: str):
    """The object ``spec`` (``module:attr`` or ``file.py:attr``) names."""
    where, sep, attr = spec.rpartition(":")
    if not sep or not where or not attr:
        raise ValueError(
            f"unknown controller {spec!r}; choose from {', '.join(CONTROLLERS)}, an entry point of "
            f"{ENTRY_POINT_GROUP}, module.path:attribute or path/to/file.py:attribute"
        )
    if where.endswith(".py") or "/" in where or "\\" in where:
        path = Path(where)
        if not path.is_file():
            raise ValueError(f"{shown}: no file {where}")
        module = _import_file(path, shown)
    else:
        try:
            module = importlib.import_module(where)
        except Exception as exc:  # anything the import raises is the user's module's error
            raise ValueError(f"{shown}: cannot import {where}: {type(exc).__name__}: {_line(exc)}") from None
    obj = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ValueError(f"{shown}: {where} has no attribute {attr!r}") from None
    return obj


def resolve(name: str):
    """What ``name`` names: a controller class, a :class:`~dipc.Law`, or a :class:`PythonController`."""
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"controller must be a name, got {name!r}")
    name = name.strip()
    if name in CONTROLLERS:
        return CONTROLLERS[name]
    shown = f"controller {name!r}"
    eps = entry_point_names()
    obj = _load(eps[name], shown) if name in eps else _load(name, shown)
    if isinstance(obj, type) and issubclass(obj, ControllerBase):
        return obj
    if isinstance(obj, LawController):
        return obj.law
    if isinstance(obj, Law):
        return _checked_law(obj, shown)
    if callable(obj):
        return _checked_callable(obj, name, shown)
    raise ValueError(
        f"{shown}: {type(obj).__name__} is not a law (a dipc.Law, a controller class or a callable (t, y))"
    )


def _number(u, shown: str) -> float:
    if isinstance(u, bool) or not isinstance(u, (int, float, np.integer, np.floating)):
        if not (isinstance(u, np.ndarray) and u.shape == ()):
            raise ValueError(f"{shown}: returns {type(u).__name__}, not a number [N]")
    return float(u)


def _checked_law(law: Law, shown: str) -> Law:
    missing = [p.name for p in law.params if p.default is None]
    if not missing:
        ctrl = law.controller()
        try:
            u = law.py(0.0, (0.0,) * 6, ctrl.packed())
        except Exception as exc:
            raise ValueError(f"{shown}: calling it at the upright failed: {type(exc).__name__}: {_line(exc)}") from None
        _number(u, shown)
    return law


def _checked_callable(fn, name: str, shown: str) -> PythonController:
    try:
        inspect.signature(fn).bind(0.0, np.zeros(6))
    except TypeError:
        raise ValueError(f"{shown}: a callable controller takes (t, y); a law (t, y, p) needs @dipc.law") from None
    except ValueError:
        pass  # no signature to inspect (a builtin): the call below tells
    try:
        u = fn(0.0, np.zeros(6))
    except Exception as exc:
        raise ValueError(f"{shown}: calling it at the upright failed: {type(exc).__name__}: {_line(exc)}") from None
    _number(u, shown)  # a non-finite number is valid here: it ends a run as diverged, with its reason
    ctrl = PythonController(fn, short_name(name))
    ctrl.spec = absolute_spec(name)
    return ctrl


def _python_from_spec(spec: str, name: str) -> PythonController:
    out = resolve(spec)
    out.name = name
    return out


def make_controller(name: str, settings: dict[str, str] | None = None, model: DIPCParams | None = None):
    """Controller ``name`` (see the module docstring) with ``settings`` as ``--set`` strings."""
    target = resolve(name)
    settings = settings or {}
    if isinstance(target, type):
        return target.from_settings(settings, model)
    if isinstance(target, Law):
        ctrl = LawController(target, settings, model)
        ctrl.origin = name
        ctrl.name = short_name(name)
        ctrl.spec = absolute_spec(name)
        return ctrl
    if settings:
        raise ValueError(
            f"unknown parameter {next(iter(settings))!r} for controller {name!r}; valid: (none: a plain callable)"
        )
    return target


def absolute_spec(name: str) -> str:
    """``name`` with a file's path made absolute (what another process, with another working
    directory, resolves to the same law)."""
    where, sep, attr = name.rpartition(":")
    if sep and (where.endswith(".py") or "/" in where or "\\" in where):
        return f"{Path(where).resolve()}:{attr}"
    return name


def short_name(name: str) -> str:
    """The name a controller made from ``name`` shows in records and legends: ``file.py:attr`` for a
    file (without its directory), ``name`` otherwise."""
    where, sep, attr = name.rpartition(":")
    if sep and (where.endswith(".py") or "/" in where or "\\" in where):
        return f"{Path(where).name}:{attr}"
    return name


def describe_controller(name: str) -> tuple[str, list[tuple[str, str, str, str]]]:
    """``(description, rows (name, default, unit, description))`` of controller ``name``."""
    target = resolve(name)
    if isinstance(target, type):
        return target.description, target.describe()
    if isinstance(target, Law):
        return target.description, describe_params(target.params)
    return target.description, []
