"""The controller interface shared by every law.

A controller is a frozen dataclass of gains plus the model parameters it was designed on.  It is
callable as ``(t, x) -> u`` [N], carries no state from one call (or run) to the next, has a
``name`` and reports its parameters with :meth:`Controller.params_dict`.

Each law is evaluated by :func:`dipc.kernels.control_law` on a packed float64 vector
(:meth:`Controller.packed`), the same function the compiled engine calls, so the Python call and
the compiled call cannot disagree.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from .. import kernels
from ..params import DIPCParams, check_finite, check_positive  # noqa: F401 (re-exported)

__all__ = ["Controller", "ControllerBase", "ParamSpec", "parse_vector", "check_positive", "check_finite"]


@runtime_checkable
class Controller(Protocol):
    """Anything callable as ``(t, x) -> u``; dipc's own controllers also have ``name``."""

    def __call__(self, t: float, x: np.ndarray) -> float: ...


@dataclass(frozen=True)
class ParamSpec:
    """Documentation of one controller parameter (for ``dipc controllers`` and ``--set``)."""

    name: str
    unit: str
    description: str
    vector: int = 0  # 0: scalar; n > 0: comma-separated vector of length n


def parse_vector(text: str, n: int, name: str) -> tuple[float, ...]:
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
class ControllerBase:
    """Common machinery: packing, calling, parameter reporting and ``--set`` parsing."""

    name: ClassVar[str] = "none"
    kind: ClassVar[int] = kernels.KIND_NONE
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
        return np.zeros(1)

    def _model_friction(self) -> np.ndarray:
        """The design model's friction as packed for the laws (:data:`dipc.kernels.FRIC_LEN` entries):
        a flag, 1.0 when the model has friction (the law's drift then includes it) and 0.0 when not,
        then the six coefficients of :meth:`dipc.DIPCParams.friction`."""
        flag = 1.0 if self.model.has_friction else 0.0
        return np.array([flag, *self.model.friction()], dtype=np.float64)

    # -- interface --
    def packed(self) -> np.ndarray:
        """Packed float64 parameter vector read by :func:`dipc.kernels.control_law`."""
        return self._packed

    def __call__(self, t: float, x) -> float:
        return float(kernels.control_law(self.kind, self._packed, np.asarray(x, dtype=np.float64)))

    def params_dict(self) -> dict[str, Any]:
        """Gains and settings for the record (vectors as lists), plus the design model."""
        out: dict[str, Any] = {}
        for spec in self.specs:
            value = getattr(self, spec.name)
            out[spec.name] = list(value) if spec.vector else float(value)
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
