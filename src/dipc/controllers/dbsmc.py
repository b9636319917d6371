"""Decoupled Backstepping Sliding Mode Controller (DB-SMC), paper eq. (10)-(25).

========  =========================================================  =======
symbol    meaning (paper equation)                                   default
========  =========================================================  =======
yd0       cart set point y_d0 [m] (eq. 10)                           0
yd1, yd2  angle references y_d1, y_d2 [rad] (eq. 10)                 0, 0
c0        cart surface slope, s0 = c0 e0 + e0_dot [1/s] (eq. 14)     0.2
c1        slope of s_d1 = c1 (e1 - z_D1) + e1_dot [1/s] (eq. 21)     1
c2        slope of s_d2 = c2 (e2 - z_D2) + e2_dot [1/s] (eq. 23)     6.5
c3        reaching gain on s_d2 [1/s] (eq. 18, 25)                   1
C         switching gain [rad/s^2] (eq. 19, 25)                      6
Delta     boundary layer of the switching term [rad/s] (sec. 4)      5
Dz1, Dz2  boundary layers Delta_Dz1, Delta_Dz2 (eq. 22, 24)          5, 5
zu1, zu2  bounds z_Du1, z_Du2 of z_D1, z_D2 [rad], 0 < zu < 1        0.92
g2_min    floor on ``|g2(x)|`` in 1/g2 [rad/(s^2 N)] (dipc's guard)  0.05
========  =========================================================  =======

The law (eq. 25)::

    u = (1/g2) (-f2 - e2 - c2 e2_dot + yd2_ddot - c3 s_d2 - C sw(s_d2))

with ``sw(s) = sat(s / Delta)`` for ``Delta > 0`` and ``sw(s) = sign(s)`` (eq. 25 as printed)
for ``Delta = 0``.  ``f2, g2`` come from the controller's *own* model, its friction included
when it has one (``f2`` then holds the friction's generalized forces; ``g2`` does not change).  Where
``|g2(x)| < g2_min`` the divisor is replaced by ``g2_min`` with the sign of ``g2`` (everywhere
else the law is eq. 25 unchanged).  See ``docs/controllers.md`` for both decisions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .. import kernels
from .. import model as _model
from .base import ControllerBase, ParamSpec, check_finite, check_positive
from .law import Law

__all__ = ["DBSMC"]


@dataclass(frozen=True)
class DBSMC(ControllerBase):
    """The paper's DB-SMC with its section-4 gains as defaults (see the module table)."""

    name: ClassVar[str] = "dbsmc"
    description: ClassVar[str] = "Decoupled backstepping sliding-mode control, paper eq. (10)-(25)"
    law: ClassVar[Law] = Law(
        kernels.dbsmc_law,
        name="dbsmc",
        description="Decoupled backstepping sliding-mode control, paper eq. (10)-(25)",
        fn_t=kernels.dbsmc_law_t,
        length=kernels.DB_LEN,
    )
    specs: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("yd0", "m", "cart set point y_d0 (eq. 10)"),
        ParamSpec("yd1", "rad", "reference of phi1, y_d1 (eq. 10)"),
        ParamSpec("yd2", "rad", "reference of phi2, y_d2 (eq. 10)"),
        ParamSpec("c0", "1/s", "slope of s0 (eq. 14)"),
        ParamSpec("c1", "1/s", "slope of s_d1 (eq. 21)"),
        ParamSpec("c2", "1/s", "slope of s_d2 (eq. 23)"),
        ParamSpec("c3", "1/s", "reaching gain on s_d2 (eq. 25)"),
        ParamSpec("C", "rad/s^2", "switching gain (eq. 25)"),
        ParamSpec("Delta", "rad/s", "boundary layer of the switching term; 0 = pure sign() (eq. 25)"),
        ParamSpec("Dz1", "m/s", "boundary layer Delta_Dz1 of z_D1 (eq. 22)"),
        ParamSpec("Dz2", "rad/s", "boundary layer Delta_Dz2 of z_D2 (eq. 24)"),
        ParamSpec("zu1", "rad", "bound z_Du1 of z_D1, 0 < zu1 < 1 (eq. 22)"),
        ParamSpec("zu2", "rad", "bound z_Du2 of z_D2, 0 < zu2 < 1 (eq. 24)"),
        ParamSpec("g2_min", "rad/(s^2 N)", "floor on |g2(x)| when dividing by it (dipc guard)"),
    )

    yd0: float = 0.0
    yd1: float = 0.0
    yd2: float = 0.0
    c0: float = 0.2
    c1: float = 1.0
    c2: float = 6.5
    c3: float = 1.0
    C: float = 6.0
    Delta: float = 5.0
    Dz1: float = 5.0
    Dz2: float = 5.0
    zu1: float = 0.92
    zu2: float = 0.92
    g2_min: float = 0.05

    def _validate(self) -> None:
        for name in ("yd0", "yd1", "yd2"):
            object.__setattr__(self, name, check_finite(name, getattr(self, name)))
        for name in ("c0", "c1", "c2", "c3", "Dz1", "Dz2", "g2_min"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "C", check_positive("C", self.C, allow_zero=True))
        object.__setattr__(self, "Delta", check_positive("Delta", self.Delta, allow_zero=True))
        for name in ("zu1", "zu2"):
            v = check_finite(name, getattr(self, name))
            if not 0.0 < v < 1.0:
                raise ValueError(f"{name} must satisfy 0 < {name} < 1 (paper eq. 22/24), got {v!r}")
            object.__setattr__(self, name, v)

    def _pack(self) -> np.ndarray:
        head = [
            self.yd0,
            self.yd1,
            self.yd2,
            self.c0,
            self.c1,
            self.c2,
            self.c3,
            self.C,
            self.Delta,
            self.Dz1,
            self.Dz2,
            self.zu1,
            self.zu2,
            self.g2_min,
        ]
        recip = [1.0 / self.Dz1, 1.0 / self.Dz2, 1.0 / self.Delta if self.Delta > 0 else 0.0]
        out = np.concatenate(
            [np.array(head, dtype=np.float64), self.model.as_array(), np.array(recip), self._model_friction()]
        )
        if out.size != kernels.DB_LEN:  # pragma: no cover - layout guard
            raise RuntimeError("DB-SMC packed layout out of date")
        return out

    def signals(self, x) -> dict[str, float]:
        """The internal signals ``e0, e1, e2, s0, z_D1, s_d1, z_D2, s_d2`` and ``g2`` at ``x``."""
        x = np.asarray(x, dtype=np.float64)
        names = ("e0", "e1", "e2", "s0", "z_D1", "s_d1", "z_D2", "s_d2")
        out = dict(zip(names, (float(v) for v in kernels.dbsmc_signals(x, self._packed))))
        out["g2"] = float(kernels.affine_terms(x, self._packed[kernels.DB_MODEL : kernels.DB_MODEL + 10])[5])
        return out

    def surface_gradient(self) -> np.ndarray:
        """Gradient of ``s_d2`` with respect to ``x`` in the linear zone of both sat()s."""
        e = np.eye(6)
        grad_s0 = self.c0 * e[0] + e[1]
        grad_sd1 = self.c1 * (e[2] - self.zu1 / self.Dz1 * grad_s0) + e[3]
        return self.c2 * (e[4] - self.zu2 / self.Dz2 * grad_sd1) + e[5]

    def gain_at_upright(self) -> np.ndarray:
        """Exact ``du/dx`` at the set point (linear zone of sat(); ``Delta > 0``).

        With ``Delta = 0`` the sign() term has no derivative; the linear part returned is then
        that of the equivalent control alone (``C`` acts as a relay, see ``docs/controllers.md``, "Closed-loop analysis").
        """
        A, B = _model.linearize(self.model)
        g2 = B[5, 0]
        e = np.eye(6)
        sw_gain = self.C / self.Delta if self.Delta > 0 else 0.0
        grad = -A[5] - e[4] - self.c2 * e[5] - (self.c3 + sw_gain) * self.surface_gradient()
        return grad / g2

    def _derived(self) -> dict[str, Any]:
        return {"switching": "sat(s_d2/Delta)" if self.Delta > 0 else "sign(s_d2)"}
