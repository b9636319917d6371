"""Continuous-time LQR on the upright linearization: the paper's baseline."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .. import kernels
from .. import model as _model
from .base import ControllerBase, ParamSpec, check_finite, check_positive
from .law import Law

__all__ = ["LQR", "LQRDesign", "lqr_design", "DEFAULT_Q", "DEFAULT_R"]

#: Default state weights, Bryson's rule (1 / max acceptable value^2) for ``|x0| <= 0.5`` m,
#: ``|x0_dot| <= 1`` m/s, ``|phi1|, |phi2| <= 0.1`` rad and ``|phi_dot| <= 1`` rad/s (docs/controllers.md).
DEFAULT_Q: tuple[float, ...] = (4.0, 1.0, 100.0, 1.0, 100.0, 1.0)
#: Default input weight, Bryson's rule for ``|u| <= 25`` N (the paper's peak force).
DEFAULT_R: float = 1.0 / 25.0**2


class LQRDesign(NamedTuple):
    """Result of :func:`lqr_design`: gain ``K`` (1, n), Riccati solution ``S`` (n, n), closed-loop poles."""

    K: np.ndarray
    S: np.ndarray
    poles: np.ndarray


def lqr_design(A, B, Q, R) -> LQRDesign:
    """Continuous-time LQR.

    Minimises :math:`J = \\int_0^\\infty (x^T Q x + u^T R u)\\,dt` for ``x_dot = A x + B u``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    Q : array_like, shape (n, n), symmetric positive semidefinite
    R : array_like, shape (m, m), symmetric positive definite

    Returns
    -------
    LQRDesign
        ``K = R^{-1} B^T S`` with ``S`` the stabilising solution of the CARE
        (:func:`scipy.linalg.solve_continuous_are`), and the eigenvalues of ``A - B K``.

    Examples
    --------
    Scalar integrator ``A = 0, B = 1`` has ``K = sqrt(Q / R)``:

    >>> d = lqr_design([[0.0]], [[1.0]], [[4.0]], [[1.0]])
    >>> float(d.K[0, 0])
    2.0
    """
    from scipy.linalg import solve_continuous_are  # noqa: PLC0415  (kept out of `import dipc`)

    A = np.atleast_2d(np.asarray(A, dtype=np.float64))
    B = np.atleast_2d(np.asarray(B, dtype=np.float64))
    Q = np.atleast_2d(np.asarray(Q, dtype=np.float64))
    R = np.atleast_2d(np.asarray(R, dtype=np.float64))
    S = solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ S)
    poles = np.linalg.eigvals(A - B @ K)
    return LQRDesign(K, S, poles)


@dataclass(frozen=True)
class LQR(ControllerBase):
    """``u = -K (x - x_ref)``, ``K`` from :func:`lqr_design` on the model's upright linearization.

    ``x_ref = (yd0, 0, 0, 0, 0, 0)``.  ``Q = diag(Q)``, ``R`` scalar.
    """

    name: ClassVar[str] = "lqr"
    description: ClassVar[str] = "LQR on the upright linearization (scipy solve_continuous_are)"
    law: ClassVar[Law] = Law(
        kernels.lqr_law,
        name="lqr",
        description="LQR on the upright linearization (scipy solve_continuous_are)",
        fn_t=kernels.lqr_law_t,
        length=kernels.LQR_LEN,
    )
    specs: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("Q", "SI^-2", "diagonal state weights q1..q6 (paper state order)", vector=6),
        ParamSpec("R", "1/N^2", "input weight"),
        ParamSpec("yd0", "m", "cart set point"),
    )

    Q: tuple[float, ...] = DEFAULT_Q
    R: float = DEFAULT_R
    yd0: float = 0.0
    design: LQRDesign = field(init=False, repr=False, compare=False, default=None)

    def _validate(self) -> None:
        q = tuple(float(v) for v in self.Q)
        if len(q) != 6:
            raise ValueError(f"Q needs 6 diagonal weights, got {len(q)}")
        for i, v in enumerate(q):
            check_positive(f"Q[{i}]", v, allow_zero=True)
        object.__setattr__(self, "Q", q)
        object.__setattr__(self, "R", check_positive("R", self.R))
        object.__setattr__(self, "yd0", check_finite("yd0", self.yd0))
        A, B = _model.linearize(self.model)
        try:
            d = lqr_design(A, B, np.diag(q), [[self.R]])
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ValueError(f"LQR design failed for Q={q}, R={self.R}: {exc}") from None
        object.__setattr__(self, "design", d)

    @property
    def K(self) -> np.ndarray:
        """Gain row, shape (6,)."""
        return self.design.K[0]

    def _pack(self) -> np.ndarray:
        xref = np.array([self.yd0, 0, 0, 0, 0, 0], dtype=np.float64)
        return np.concatenate([self.K, xref])

    def gain_at_upright(self) -> np.ndarray:
        return -self.K.copy()

    def _derived(self) -> dict[str, Any]:
        return {"K": self.K.tolist()}
