"""The sampled closed loop about the upright with measurement delay, actuator lag and friction.

dipc's loop is sampled: the controller reads a measurement every ``dt``, its command is held (ZOH),
and with :class:`dipc.Realism` the measurement may be ``d`` periods old and the force may follow
the command through a first-order lag ``tau_u``.  About the upright, in the linear zone of every
sat(), a controller is ``u_cmd = K_u y`` (``K_u = controller.gain_at_upright()``), and the plant
(friction included, :func:`dipc.model.linearize`) is ``x_dot = A x + B u_a``.  With the lag,
``tau_u u_a_dot = u_cmd - u_a``: the augmented plant ``(x, u_a)`` is linear with the held input
``u_cmd``, so its exact ZOH discretization is ``z_{k+1} = Phi z_k + Gam u_cmd_k`` (matrix
exponential of the augmented system).  The delay adds ``d`` past states to the state of the loop:

``xi_k = (z_k, x_{k-1}, ..., x_{k-d})``,  ``u_cmd_k = K_u x_{k-d}``.

The loop is locally asymptotically stable iff every eigenvalue of the resulting matrix lies inside
the unit circle; :func:`sampled_loop` returns them, :func:`critical_delay` and
:func:`critical_lag` find where the spectral radius reaches 1.  The per-period eigenvalues ``mu``
map to continuous rates ``log(mu) / dt``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import linearize
from ..params import DIPCParams

__all__ = ["SampledLoop", "sampled_loop", "critical_delay", "critical_lag"]


@dataclass(frozen=True)
class SampledLoop:
    """The sampled closed loop: its matrix, its eigenvalues (per period) and their spectral radius."""

    matrix: np.ndarray
    eigenvalues: np.ndarray
    radius: float
    dt: float
    delay_periods: int
    tau_u: float

    @property
    def stable(self) -> bool:
        return bool(self.radius < 1.0)

    @property
    def rates(self) -> np.ndarray:
        """Continuous-time equivalents ``log(mu) / dt`` [1/s] of the eigenvalues (0 eigenvalues dropped)."""
        mu = self.eigenvalues[np.abs(self.eigenvalues) > 1e-300]
        return np.log(mu.astype(complex)) / self.dt


def _plant_zoh(params: DIPCParams, dt: float, tau_u: float) -> tuple[np.ndarray, np.ndarray, int]:
    """``(Phi, Gam, nz)``: the exact ZOH discretization of the plant (with the lag state when ``tau_u > 0``)."""
    from scipy.linalg import expm  # noqa: PLC0415  (kept out of `import dipc`)

    A, B = linearize(params)
    if tau_u > 0.0:
        Ac = np.zeros((7, 7))
        Ac[:6, :6] = A
        Ac[:6, 6] = B[:, 0]
        Ac[6, 6] = -1.0 / tau_u
        Bc = np.zeros((7, 1))
        Bc[6, 0] = 1.0 / tau_u
    else:
        Ac, Bc = A, B
    nz = Ac.shape[0]
    M = np.zeros((nz + 1, nz + 1))
    M[:nz, :nz] = Ac
    M[:nz, nz:] = Bc
    E = expm(M * dt)
    return E[:nz, :nz], E[:nz, nz:], nz


def sampled_loop(
    controller, params: DIPCParams | None = None, *, dt: float = 1e-3, delay_periods: int = 0, tau_u: float = 0.0
) -> SampledLoop:
    """The sampled closed loop of ``controller`` on the plant ``params`` (see the module docstring).

    Parameters
    ----------
    controller : a dipc controller (with ``gain_at_upright``)
    params : DIPCParams, optional
        The *plant* (default Table 1; its friction enters ``A``).  The controller keeps its own model.
    dt : float
        Control period [s].
    delay_periods : int
        Measurement delay in periods (``>= 0``).
    tau_u : float
        Actuator lag [s] (``>= 0``).
    """
    params = DIPCParams() if params is None else params
    d = int(delay_periods)
    if d < 0:
        raise ValueError(f"delay_periods must be >= 0, got {delay_periods!r}")
    if not tau_u >= 0.0:
        raise ValueError(f"tau_u must be >= 0, got {tau_u!r}")
    Phi, Gam, nz = _plant_zoh(params, dt, tau_u)
    K = np.asarray(controller.gain_at_upright(), dtype=np.float64).reshape(1, 6)
    n = nz + 6 * d
    M = np.zeros((n, n))
    M[:nz, :nz] = Phi
    # the command reads x_{k-d}: x_k itself (d = 0) or the last stored past state
    col = 0 if d == 0 else nz + 6 * (d - 1)
    M[:nz, col : col + 6] += Gam @ K
    if d > 0:
        M[nz : nz + 6, :6] = np.eye(6)  # x_{k-1} <- x_k
        for i in range(1, d):  # x_{k-1-i} <- x_{k-i}
            M[nz + 6 * i : nz + 6 * (i + 1), nz + 6 * (i - 1) : nz + 6 * i] = np.eye(6)
    ev = np.linalg.eigvals(M)
    ev = ev[np.argsort(-np.abs(ev))]
    return SampledLoop(M, ev, float(np.max(np.abs(ev))), float(dt), d, float(tau_u))


def critical_delay(
    controller, params: DIPCParams | None = None, *, dt: float = 1e-3, max_periods: int = 500
) -> int | None:
    """Smallest delay (in periods) at which the sampled loop is no longer stable, or None up to ``max_periods``."""
    if not sampled_loop(controller, params, dt=dt).stable:
        return 0
    lo, hi = 0, None
    d = 1
    while d <= max_periods:  # doubling, then bisection (the radius grows with the delay here)
        if not sampled_loop(controller, params, dt=dt, delay_periods=d).stable:
            hi = d
            break
        lo = d
        d *= 2
    if hi is None:
        if lo < max_periods and not sampled_loop(controller, params, dt=dt, delay_periods=max_periods).stable:
            hi = max_periods
        else:
            return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if sampled_loop(controller, params, dt=dt, delay_periods=mid).stable:
            lo = mid
        else:
            hi = mid
    return hi


def critical_lag(
    controller, params: DIPCParams | None = None, *, dt: float = 1e-3, tau_max: float = 1.0, rtol: float = 1e-3
) -> float | None:
    """Smallest actuator lag ``tau_u`` [s] (to ``rtol``) at which the sampled loop is no longer stable,
    or None up to ``tau_max`` (the radius is assumed to cross 1 once, checked on a coarse grid first)."""
    grid = np.geomspace(1e-5, tau_max, 60)
    stable = [sampled_loop(controller, params, dt=dt, tau_u=t).stable for t in grid]
    if all(stable):
        return None
    i = stable.index(False)
    if i == 0:
        return float(grid[0])
    lo, hi = grid[i - 1], grid[i]
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if sampled_loop(controller, params, dt=dt, tau_u=mid).stable:
            lo = mid
        else:
            hi = mid
    return float(hi)
