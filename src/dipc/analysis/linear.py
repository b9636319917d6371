"""Closed-loop analysis about the upright equilibrium.

For a controller with an exact linear part ``du/dx = K_u`` at upright (in the linear zone of every
sat()), the linearized closed loop of ``x_dot = F(x, u(x))`` on the *plant* ``params`` is
``A_cl = A + B K_u`` (``u(upright) = 0``).  For a sliding surface with gradient ``sigma``, the
motion constrained to ``sigma x = 0`` under the equivalent control is
``A_s = (I - B sigma / (sigma B)) A``: ``sigma`` is a left null vector of ``A_s`` and its other
five eigenvalues are the sliding dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import affine_terms, linearize
from ..params import DIPCParams

__all__ = [
    "ClosedLoop",
    "closed_loop",
    "sliding_eigenvalues",
    "g2_at",
    "g2_zero_phi1",
    "settling_estimate",
    "closed_loop_fd_jacobian",
]


@dataclass(frozen=True)
class ClosedLoop:
    """Linearized closed loop: ``A_cl`` (6, 6), its eigenvalues, and for surface controllers the sliding poles."""

    controller: str
    A_cl: np.ndarray
    eigenvalues: np.ndarray
    sliding: np.ndarray | None
    gain: np.ndarray

    @property
    def stable(self) -> bool:
        return bool(np.all(self.eigenvalues.real < 0))

    @property
    def slowest(self) -> complex:
        """Eigenvalue with the largest real part (the slowest or the unstable mode)."""
        return complex(self.eigenvalues[np.argmax(self.eigenvalues.real)])


def _sort(ev: np.ndarray) -> np.ndarray:
    return ev[np.lexsort((ev.imag, ev.real))]


def sliding_eigenvalues(sigma: np.ndarray, params: DIPCParams) -> np.ndarray:
    """Five eigenvalues of the motion on ``sigma x = 0`` (the zero eigenvalue removed)."""
    A, B = linearize(params)
    b = B[:, 0]
    sb = float(sigma @ b)
    if abs(sb) < 1e-12:
        raise ValueError("the surface gradient is orthogonal to B: no equivalent control")
    As = (np.eye(6) - np.outer(b, sigma) / sb) @ A
    ev = np.linalg.eigvals(As)
    idx = int(np.argmin(np.abs(ev)))
    return _sort(np.delete(ev, idx))


def closed_loop(controller, params: DIPCParams | None = None) -> ClosedLoop:
    """Linearized closed loop of a dipc controller on the plant ``params`` (default: its own model)."""
    params = controller.model if params is None else params
    A, B = linearize(params)
    K_u = np.asarray(controller.gain_at_upright(), dtype=np.float64)
    A_cl = A + np.outer(B[:, 0], K_u)
    ev = _sort(np.linalg.eigvals(A_cl))
    sliding = None
    if hasattr(controller, "surface_gradient"):
        sliding = sliding_eigenvalues(controller.surface_gradient(), params)
    return ClosedLoop(controller.name, A_cl, ev, sliding, K_u)


def closed_loop_fd_jacobian(controller, params: DIPCParams, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of ``x -> F(x, controller(0, x))`` at upright (for checks)."""
    from ..model import dynamics

    x_eq = np.zeros(6)
    if hasattr(controller, "yd0"):
        x_eq[0] = controller.yd0
    J = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        fp = dynamics(x_eq + e, controller(0.0, x_eq + e), params)
        fm = dynamics(x_eq - e, controller(0.0, x_eq - e), params)
        J[:, j] = (fp - fm) / (2 * h)
    return J


def g2_at(phi1, phi2, params: DIPCParams) -> np.ndarray:
    """``g2 = d(phi2_ddot)/du`` at rest, vectorised over angle grids [rad/(s^2 N)]."""
    phi1 = np.asarray(phi1, dtype=np.float64)
    phi2 = np.asarray(phi2, dtype=np.float64)
    out = np.empty(np.broadcast(phi1, phi2).shape)
    for idx in np.ndindex(out.shape):
        p1 = phi1[idx] if phi1.ndim else float(phi1)
        p2 = phi2[idx] if phi2.ndim else float(phi2)
        out[idx] = affine_terms(np.array([0.0, 0.0, p1, 0.0, p2, 0.0]), params)[1][2]
    return out


def g2_zero_phi1(phi2: float, params: DIPCParams) -> float | None:
    """Smallest ``phi1 >= 0`` where ``g2`` changes sign for the given ``phi2`` (None if none below pi/2).

    ``g2 = (rho2 rho5 cos(phi1) cos(phi1 - phi2) - rho3 rho4 cos(phi2)) / det D`` up to the
    positive factor ``1/det D``; the root is found by bracketing on a fine grid then brentq.
    """
    from scipy.optimize import brentq

    grid = np.linspace(0.0, np.pi / 2, 2001)
    vals = g2_at(grid, phi2, params)
    sign_change = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    if sign_change.size == 0:
        return None
    i = int(sign_change[0])
    return float(brentq(lambda p: float(g2_at(p, phi2, params)), grid[i], grid[i + 1], xtol=1e-12))


def settling_estimate(eigenvalues: np.ndarray, band_ratio: float = 0.02) -> float:
    """``ln(1/band_ratio) / |Re(lambda_slowest)|``: the 2 % settling time of the slowest mode [s]."""
    re = float(np.max(np.real(eigenvalues)))
    if re >= 0:
        return float("inf")
    return float(np.log(1.0 / band_ratio) / -re)
