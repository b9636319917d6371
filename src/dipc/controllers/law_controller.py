"""A user's :class:`~dipc.Law` with its parameter values: :class:`LawController`, what the simulator runs.

``law.controller(**values)`` (or ``dipc.controllers.make_controller("file.py:attr", settings)``) makes
one: the values are checked against the law's declared parameters (:class:`~dipc.Param`), the
defaults fill the others, and ``packed()`` is their concatenation, the law's ``p``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..params import DIPCParams
from .law import Law, Param, describe_params

__all__ = ["LawController", "central_gain"]


class LawController:
    """A user's :class:`Law` with its parameter values: what ``simulate`` and the batch run.

    Callable as ``(t, x) -> u`` [N] like every dipc controller; :meth:`packed` is ``p``.
    """

    def __init__(self, law: Law, values: dict | None = None, model: DIPCParams | None = None) -> None:
        if not isinstance(law, Law):
            raise ValueError(f"LawController: law must be a dipc.Law, got {type(law).__name__}")
        values = dict(values or {})
        by_name = {p.name: p for p in law.params}
        unknown = [k for k in values if k not in by_name]
        if unknown:
            valid = ", ".join(by_name) or "(none)"
            raise ValueError(f"unknown parameter {unknown[0]!r} for controller {law.name!r}; valid: {valid}")
        checked = {}
        for p in law.params:
            if p.name in values:
                checked[p.name] = p.check(values[p.name])
            elif p.default is None:
                raise ValueError(f"controller {law.name!r}: parameter {p.name} has no default; give it a value")
            else:
                checked[p.name] = p.default
        if model is not None and not isinstance(model, DIPCParams):
            raise ValueError(f"{law.name}: model must be a DIPCParams, got {type(model).__name__}")
        self.law = law
        self.name = law.name
        #: The name it was made from (``--controller`` / ``[controller] name``; the law's name by default).
        self.origin = law.name
        self.description = law.description
        self.values = checked
        self.model = DIPCParams() if model is None else model
        flat = [v for p in law.params for v in (checked[p.name] if p.vector else (checked[p.name],))]
        packed = np.ascontiguousarray(flat, dtype=np.float64)
        packed.setflags(write=False)
        self._packed = packed

    def packed(self) -> np.ndarray:
        """The parameter vector ``p`` (read-only float64)."""
        return self._packed

    @property
    def specs(self) -> tuple[Param, ...]:
        """The law's declared parameters (as a controller class's ``specs``)."""
        return self.law.params

    def __getattr__(self, name: str):
        values = self.__dict__.get("values")
        if values is not None and name in values:
            return values[name]
        raise AttributeError(f"{type(self).__name__} of law {self.__dict__.get('name')!r} has no attribute {name!r}")

    def __call__(self, t: float, x) -> float:
        return float(self.law.py(t, tuple(float(v) for v in x), self._packed))

    def params_dict(self) -> dict[str, Any]:
        """The parameter values for the record (vectors as lists)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.values.items()}

    def replace(self, **changes) -> LawController:
        model = changes.pop("model", self.model)
        out = LawController(self.law, {**self.values, **changes}, model)
        out.origin, out.name = self.origin, self.name
        return out

    def gain_at_upright(self, h: float = 1e-6) -> np.ndarray:
        """``du/dx`` at the upright by central differences (:func:`central_gain`)."""
        return central_gain(self, h)

    def from_settings(self, settings: dict[str, str], model: DIPCParams | None = None) -> LawController:
        out = LawController(self.law, settings, model)
        out.origin, out.name = self.origin, self.name
        return out

    def describe(self) -> list[tuple[str, str, str, str]]:
        return describe_params(self.law.params)

    def __repr__(self) -> str:
        vals = ", ".join(f"{k}={v!r}" for k, v in self.values.items())
        return f"LawController({self.law.name}, {vals})"

    def __reduce__(self):
        """Made from a name (``file.py:attr``, ``module:attr``, an entry point): rebuilt from that name
        in the process that unpickles it (a worker of a sweep), so a law from a file travels as its
        path; otherwise pickled as the law object itself."""
        spec = self.__dict__.get("spec")
        if spec is None:
            return (_rebuild, (self.law, self.values, self.model, self.origin, self.name))
        return (_rebuild_from_spec, (spec, self.values, self.model, self.origin, self.name))

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, LawController)
            and other.law is self.law
            and other.values == self.values
            and other.model == self.model
        )

    __hash__ = None  # type: ignore[assignment]


def _rebuild(law, values, model, origin, name):
    out = LawController(law, values, model)
    out.origin, out.name = origin, name
    return out


def _rebuild_from_spec(spec, values, model, origin, name):
    from .registry import resolve

    out = _rebuild(resolve(spec), values, model, origin, name)
    out.spec = spec
    return out


def central_gain(controller, h: float = 1e-6) -> np.ndarray:
    """``du/dx`` of ``controller(t, x)`` at the upright (``x = 0``, ``t = 0``) by central differences of
    step ``h``: the gain of a law that gives no exact one (a user's law, a Python callable, the MLP)."""
    grad = np.empty(6)
    for i in range(6):
        e = np.zeros(6)
        e[i] = h
        grad[i] = (float(controller(0.0, e)) - float(controller(0.0, -e))) / (2 * h)
    return grad
