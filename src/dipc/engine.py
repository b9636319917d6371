"""Compiled simulation engine (numba): the same kernels as the numpy path, without Python overhead.

All physics and control laws come from :mod:`dipc.kernels` (``register_jitable``), so this module
only holds compiled drivers: the RK4 step, the zero-order-hold loop and the failure checks, which
mirror :func:`dipc.simulate._simulate_numpy` line for line.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from . import kernels
from .controllers.base import ControllerBase, NoControl

__all__ = ["supports", "simulate_one", "rk4_step", "controller_spec"]

_FALL = math.pi / 2


def supports(controller) -> bool:
    """True for ``None`` and dipc's own controllers (whose law is a kernel)."""
    return controller is None or isinstance(controller, ControllerBase)


def controller_spec(controller) -> tuple[int, np.ndarray]:
    """``(kind, packed parameters)`` of a dipc controller (``None`` -> no control)."""
    if controller is None:
        controller = NoControl()
    return controller.kind, np.ascontiguousarray(controller.packed(), dtype=np.float64)


@numba.njit(cache=True, fastmath=False)
def rk4_step(x, u, P, h, k1, k2, k3, k4, tmp, out):
    kernels.state_derivative(x, u, P, k1)
    for i in range(6):
        tmp[i] = x[i] + 0.5 * h * k1[i]
    kernels.state_derivative(tmp, u, P, k2)
    for i in range(6):
        tmp[i] = x[i] + 0.5 * h * k2[i]
    kernels.state_derivative(tmp, u, P, k3)
    for i in range(6):
        tmp[i] = x[i] + h * k3[i]
    kernels.state_derivative(tmp, u, P, k4)
    for i in range(6):
        out[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return out


@numba.njit(cache=True)
def failure_code(x, track_limit):
    for i in range(6):
        if not math.isfinite(x[i]):
            return 3
    if abs(x[2]) > _FALL or abs(x[4]) > _FALL:
        return 1
    if track_limit > 0.0 and abs(x[0]) > track_limit:
        return 2
    return 0


@numba.njit(cache=True)
def _saturate(u, u_max):
    if u_max > 0.0:
        if u > u_max:
            return u_max
        if u < -u_max:
            return -u_max
    return u


@numba.njit(cache=True)
def _run_one(kind, cp, x0, P, n, dt, substeps, d, u_max, track_limit, xs, us, ucs):
    """ZOH loop; fills xs (n+1, 6), us, ucs (n+1); returns (code, k_last)."""
    h = dt / substeps
    k1 = np.empty(6)
    k2 = np.empty(6)
    k3 = np.empty(6)
    k4 = np.empty(6)
    tmp = np.empty(6)
    x = x0.copy()
    xn = np.empty(6)
    for i in range(6):
        xs[0, i] = x[i]
    code = failure_code(x, track_limit)
    if code != 0:
        us[0] = 0.0
        ucs[0] = 0.0
        return code, 0
    for k in range(n):
        uc = kernels.control_law(kind, cp, x)
        ua = _saturate(uc, u_max) + d[k]
        ucs[k] = uc
        us[k] = ua
        if not math.isfinite(ua):
            for i in range(6):
                xs[k + 1, i] = np.nan
            us[k + 1] = ua
            ucs[k + 1] = uc
            return 3, k + 1
        for _ in range(substeps):
            rk4_step(x, ua, P, h, k1, k2, k3, k4, tmp, xn)
            for i in range(6):
                x[i] = xn[i]
        for i in range(6):
            xs[k + 1, i] = x[i]
        code = failure_code(x, track_limit)
        if code != 0:
            us[k + 1] = ua
            ucs[k + 1] = uc
            return code, k + 1
    uc = kernels.control_law(kind, cp, x)
    ucs[n] = uc
    us[n] = _saturate(uc, u_max) + (d[n - 1] if n > 0 else 0.0)
    return 0, n


def simulate_one(controller, x0, params, n, dt, substeps, d, u_max, track_limit):
    """Compiled counterpart of ``dipc.simulate._simulate_numpy`` (same arguments and returns)."""
    kind, cp = controller_spec(controller)
    xs = np.empty((n + 1, 6))
    us = np.empty(n + 1)
    ucs = np.empty(n + 1)
    code, k_last = _run_one(
        kind, cp, np.ascontiguousarray(x0, dtype=np.float64), params.as_array(), int(n), float(dt),
        int(substeps), np.ascontiguousarray(d, dtype=np.float64),
        -1.0 if u_max is None else float(u_max), -1.0 if track_limit is None else float(track_limit),
        xs, us, ucs,
    )
    return xs, us, ucs, int(code), int(k_last)
