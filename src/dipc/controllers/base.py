"""The controller interface shared by every law.

A controller is a frozen dataclass of gains plus the model parameters it was designed on.  It is
callable as ``(t, x) -> u`` [N], carries no state from one call (or run) to the next, has a
``name`` and reports its parameters with :meth:`Controller.params_dict`.

Each controller class is the design step of one :class:`dipc.Law` (its class attribute ``law``):
it turns gains and a design model into the law's parameter vector (:meth:`ControllerBase.packed`),
and the law, a kernel of :mod:`dipc.kernels.laws`, is what runs, in Python and in the compiled
engine alike, so the two cannot disagree.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from .. import kernels
from ..params import DIPCParams, check_finite, check_positive  # noqa: F401 (re-exported)
from .law import Law, Param, parse_vector

__all__ = ["Controller", "ControllerBase", "ParamSpec", "parse_vector", "check_positive", "check_finite", "NO_CONTROL"]

#: The law of no control, ``u = 0``.
NO_CONTROL = Law(kernels.no_control, name="none", description="no control: u = 0", fn_t=kernels.no_control_t, length=0)


@runtime_checkable
class Controller(Protocol):
    """Anything callable as ``(t, x) -> u``; dipc's own controllers also have ``name``."""

    def __call__(self, t: float, x: np.ndarray) -> float: ...


#: The declaration of one controller parameter (the same class as a user law's :class:`dipc.Param`).
ParamSpec = Param


@dataclass(frozen=True)
class ControllerBase:
    """Common machinery: packing, calling, parameter reporting and ``--set`` parsing."""

    name: ClassVar[str] = "none"
    law: ClassVar[Law] = NO_CONTROL
    description: ClassVar[str] = "no control: u = 0"
    specs: ClassVar[tuple[ParamSpec, ...]] = ()

    model: DIPCParams = field(default_factory=DIPCParams)
    _packed: np.ndarray = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        if not isinstance(self.model, DIPCParams):
            raise ValueError(f"{self.name}: model must be a DIPCParams, got {type(self.model).__name__}")
        self._validate()
        packed = np.ascontiguousarray(self._pack(), dtype=np.float64)
        packed.setflags(write=False)
        object.__setattr__(self, "_packed", packed)

    # -- to be specialised --
    def _validate(self) -> None:
        pass

    def _pack(self) -> np.ndarray:
        return np.zeros(0)

    def _model_friction(self) -> np.ndarray:
        """The design model's friction as packed for the laws (:data:`dipc.kernels.FRIC_LEN` entries):
        a flag, 1.0 when the model has friction (the law's drift then includes it) and 0.0 when not,
        then the six coefficients of :meth:`dipc.DIPCParams.friction`."""
        flag = 1.0 if self.model.has_friction else 0.0
        return np.array([flag, *self.model.friction()], dtype=np.float64)

    # -- interface --
    def packed(self) -> np.ndarray:
        """The law's parameter vector ``p`` (read-only float64)."""
        return self._packed

    def __call__(self, t: float, x) -> float:
        return float(self.law.py(t, np.asarray(x, dtype=np.float64), self._packed))

    def params_dict(self) -> dict[str, Any]:
        """Gains and settings for the record (vectors as lists), plus the design model."""
        out: dict[str, Any] = {}
        for spec in self.specs:
            value = getattr(self, spec.name)
            out[spec.name] = value if spec.kind == "text" else list(value) if spec.vector else float(value)
        out["model"] = self.model.to_dict()
        out.update(self._derived())
        return out

    def _derived(self) -> dict[str, Any]:
        return {}

    def gain_at_upright(self) -> np.ndarray:
        """Exact ``du/dx`` at the upright equilibrium, shape (6,) (linear zone of every sat)."""
        return np.zeros(6)

    def replace(self, **changes: Any) -> ControllerBase:
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_settings(cls, settings: dict[str, str], model: DIPCParams | None = None) -> ControllerBase:
        """Build from ``--set NAME=VALUE`` strings; unknown names raise ``ValueError``."""
        by_name = {s.name: s for s in cls.specs}
        kwargs: dict[str, Any] = {}
        for key, text in settings.items():
            if key not in by_name:
                valid = ", ".join(by_name) or "(none)"
                raise ValueError(f"unknown parameter {key!r} for controller {cls.name!r}; valid: {valid}")
            spec = by_name[key]
            if spec.vector:
                kwargs[key] = parse_vector(text, spec.vector, key)
            else:
                try:
                    kwargs[key] = float(text)
                except ValueError:
                    raise ValueError(f"{key} must be a number, got {text!r}") from None
        if model is not None:
            kwargs["model"] = model
        return cls(**kwargs)

    @classmethod
    def describe(cls) -> list[tuple[str, str, str, str]]:
        """Rows ``(name, default, unit, description)``."""
        defaults = {f.name: f.default for f in fields(cls)}
        rows = []
        for s in cls.specs:
            d = defaults.get(s.name)
            if s.vector and d is not None:
                d = ",".join(f"{v:g}" for v in d)
            rows.append(
                (s.name, "" if d is None else f"{d:g}" if isinstance(d, float) else str(d), s.unit, s.description)
            )
        return rows


@dataclass(frozen=True)
class NoControl(ControllerBase):
    """``u = 0`` (open loop)."""

    name: ClassVar[str] = "none"
