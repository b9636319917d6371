"""Classical (conventional) sliding-mode control on one linear surface over the full state.

Design (``docs/controllers.md``):

* surface ``s = S (x - x_ref)`` with ``S`` from Ackermann's formula for sliding surfaces,
  ``S = e_n^T [B, AB, ..., A^5 B]^{-1} p(A)``, where ``p`` is the monic polynomial of the five
  desired sliding poles (``poles``) and ``(A, B)`` the model's upright linearization.  Then
  ``S B = 1`` and the motion on ``s = 0`` of the linearized plant has exactly those poles;
* equivalent control from the *nonlinear* model, ``s_dot = S F(x) + (S G(x)) u`` (the model's
  friction, when it has one, is in ``F`` and, through the linearization, in ``A`` and so in ``S``);
* reaching law ``s_dot = -lam s - eta sat(s / phi)`` (boundary layer ``phi``; ``phi = 0`` is
  the pure sign() law).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .. import kernels
from .. import model as _model
from .base import ControllerBase, ParamSpec, check_finite, check_positive
from .law import Law

__all__ = ["SMC", "ackermann_surface", "DEFAULT_POLES"]

#: Default sliding poles [1/s]: a Butterworth-like spread around 2.5 rad/s, a little slower
#: than the DB-SMC's fastest surface (c2 = 6.5) and comparable to the LQR default's slow poles.
DEFAULT_POLES: tuple[float, ...] = (-1.5, -2.0, -2.5, -3.0, -3.5)


def ackermann_surface(A, B, poles) -> np.ndarray:
    """Sliding surface row ``S`` (n,) with ``S B = 1`` and sliding poles ``poles`` (n - 1 of them)."""
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64).reshape(-1, 1)
    n = A.shape[0]
    poles = np.asarray(poles, dtype=complex)
    if poles.size != n - 1:
        raise ValueError(f"poles needs {n - 1} values, got {poles.size}")
    coeffs = np.real(np.poly(poles))  # monic, degree n-1
    pA = np.zeros_like(A)
    for c in coeffs:
        pA = pA @ A + c * np.eye(n)
    ctrb = _model.controllability_matrix(A, B)
    en = np.zeros(n)
    en[-1] = 1.0
    return np.linalg.solve(ctrb.T, en) @ pA


@dataclass(frozen=True)
class SMC(ControllerBase):
    """Conventional SMC: one linear surface, nonlinear equivalent control, boundary-layer switching."""

    name: ClassVar[str] = "smc"
    description: ClassVar[str] = "classical SMC: Ackermann surface, nonlinear equivalent control, boundary layer"
    law: ClassVar[Law] = Law(
        kernels.smc_law,
        name="smc",
        description="classical SMC: Ackermann surface, nonlinear equivalent control, boundary layer",
        fn_t=kernels.smc_law_t,
        length=kernels.SMC_LEN,
    )
    specs: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("poles", "1/s", "five real sliding poles (negative), Ackermann design", vector=5),
        ParamSpec("lam", "1/s", "linear reaching gain"),
        ParamSpec("eta", "m/s^2", "switching gain"),
        ParamSpec("phi", "m/s", "boundary-layer width; 0 = pure sign()"),
        ParamSpec("den_min", "1/kg", "floor on |S G(x)| when dividing by it"),
        ParamSpec("yd0", "m", "cart set point"),
    )

    poles: tuple[float, ...] = DEFAULT_POLES
    lam: float = 5.0
    eta: float = 1.0
    phi: float = 0.5
    den_min: float = 0.05
    yd0: float = 0.0
    S: np.ndarray = field(init=False, repr=False, compare=False, default=None)

    def _validate(self) -> None:
        poles = tuple(float(v) for v in self.poles)
        if len(poles) != 5:
            raise ValueError(f"poles needs 5 values, got {len(poles)}")
        for i, v in enumerate(poles):
            if not check_finite(f"poles[{i}]", v) < 0.0:
                raise ValueError(f"poles[{i}] must be negative (a stable sliding motion), got {v!r}")
        object.__setattr__(self, "poles", poles)
        object.__setattr__(self, "lam", check_positive("lam", self.lam, allow_zero=True))
        object.__setattr__(self, "eta", check_positive("eta", self.eta, allow_zero=True))
        object.__setattr__(self, "phi", check_positive("phi", self.phi, allow_zero=True))
        object.__setattr__(self, "den_min", check_positive("den_min", self.den_min))
        object.__setattr__(self, "yd0", check_finite("yd0", self.yd0))
        A, B = _model.linearize(self.model)
        S = ackermann_surface(A, B, poles)
        S.setflags(write=False)
        object.__setattr__(self, "S", S)

    def _pack(self) -> np.ndarray:
        xref = np.array([self.yd0, 0, 0, 0, 0, 0], dtype=np.float64)
        head = np.array([self.lam, self.eta, self.phi, self.den_min])
        out = np.concatenate([self.S, xref, head, self.model.as_array(), self._model_friction()])
        if out.size != kernels.SMC_LEN:  # pragma: no cover - layout guard
            raise RuntimeError("SMC packed layout out of date")
        return out

    def surface_gradient(self) -> np.ndarray:
        return np.array(self.S)

    def gain_at_upright(self) -> np.ndarray:
        A, B = _model.linearize(self.model)
        sw = self.eta / self.phi if self.phi > 0 else 0.0
        return -(self.S @ A + (self.lam + sw) * self.S) / float(self.S @ B[:, 0])

    def _derived(self) -> dict[str, Any]:
        return {"S": self.S.tolist()}
