"""The single-run driver: the zero-order-hold closed loop of one run, compiled.

It mirrors :func:`dipc.simulate.simulate`'s numpy loop line for line and calls the same kernels,
so the two agree to rounding (tested <= 1e-12, in practice bitwise).
"""

from __future__ import annotations

import math

import numpy as np

from .. import kernels
from ..controllers.base import ControllerBase, NoControl
from .cache import compile_inlined, jit
from .noise import disturbance
from .summaries import acc_init, acc_update, u_update, write_summary

__all__ = ["supports", "controller_spec", "rk4", "rk4_step", "failure_code", "run_one", "simulate_one"]


def supports(controller) -> bool:
    """True for ``None`` and dipc's own controllers (whose law is a kernel)."""
    return controller is None or isinstance(controller, ControllerBase)


def controller_spec(controller) -> tuple[int, np.ndarray]:
    """``(kind, packed parameters)`` of a dipc controller (``None`` -> no control)."""
    if controller is None:
        controller = NoControl()
    return controller.kind, np.ascontiguousarray(controller.packed(), dtype=np.float64)


@jit(inline="always")
def rk4(x, u, P, h):
    """One RK4 step on a 6-tuple state (kept in registers): :func:`dipc.kernels.rk4_step`."""
    return kernels.rk4_step(x, u, P, h)


@jit()
def rk4_step(x, u, P, h, out):
    """Array interface of one RK4 step: writes ``x(t + h)`` into ``out`` (and returns it)."""
    r = rk4((x[0], x[1], x[2], x[3], x[4], x[5]), u, P, h)
    for i in range(6):
        out[i] = r[i]
    return out


@jit()
def failure_code(x, track_limit):
    """:func:`dipc.kernels.failure_code` of an array state."""
    return kernels.failure_code((x[0], x[1], x[2], x[3], x[4], x[5]), track_limit)


@jit()
def run_one(kind, cp, x0, P, n, dt, substeps, d_row, dp, seed, u_max, track_limit, bands, dec, xs, us, ucs, summ):
    """The ZOH closed loop of one run (semantics of ``dipc.simulate._simulate_numpy``).

    ``d_row``: explicit disturbance samples (length n, or 0 for none), added to the in-kernel
    disturbance ``dp``.  Records every ``dec``-th sample into ``xs`` (rows, 6) / ``us`` / ``ucs``
    where they have rows; fills ``summ`` (length :data:`NSUMMARY`, or 0 to skip the metrics).
    Returns ``(code, k_last)``.
    """
    h = dt / substeps
    x = (x0[0], x0[1], x0[2], x0[3], x0[4], x0[5])
    rec_x = xs.shape[0] > 0
    rec_u = us.shape[0] > 0
    rec_uc = ucs.shape[0] > 0
    do_sum = summ.shape[0] > 0
    has_d = d_row.shape[0] > 0
    # metric accumulators of the signals x0, phi1, phi2 (states 0, 2, 4), see acc_update
    A0 = acc_init(x[0])
    A1 = acc_init(x[2])
    A2 = acc_init(x[4])
    u_peak = 0.0
    u_eff = 0.0
    u_tv = 0.0
    u_prev = 0.0

    code = 0
    k_last = n
    uc = 0.0
    ua = 0.0
    for k in range(n + 1):
        # ---- sample k: record and measure the state x_k
        if rec_x and k % dec == 0:
            r = k // dec
            for i in range(6):
                xs[r, i] = x[i]
        if do_sum:
            A0 = acc_update(A0, x[0], k, bands[0])
            A1 = acc_update(A1, x[2], k, bands[1])
            A2 = acc_update(A2, x[4], k, bands[2])
        # ---- failure check of x_k (x_0 included)
        code = kernels.failure_code(x, track_limit)
        if code != 0:
            k_last = k
            if k == 0:
                uc = 0.0
                ua = 0.0
            break
        if k == n:
            break
        # ---- control over [t_k, t_k+1)
        # sin/cos of the angles at x_k, shared by the control law and the first RK4 step
        s1 = math.sin(x[2])
        c1 = math.cos(x[2])
        s2 = math.sin(x[4])
        c2 = math.cos(x[4])
        uc = kernels.control_law_t(kind, cp, x, s1, c1, s2, c2)
        ua = kernels.saturate(uc, u_max)
        if has_d:
            ua += d_row[k]
        ua += disturbance(dp, seed, k, dt)
        if rec_u and k % dec == 0:
            us[k // dec] = ua
        if rec_uc and k % dec == 0:
            ucs[k // dec] = uc
        if do_sum:
            u_peak, u_eff, u_tv, u_prev = u_update(k, ua, u_peak, u_eff, u_tv, u_prev, dt)
        if not math.isfinite(ua):
            x = (np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
            continue  # recorded and measured as sample k+1, then fails (code 3)
        x = kernels.rk4_step_t(x, ua, P, h, s1, c1, s2, c2)
        for _ in range(substeps - 1):
            x = rk4(x, ua, P, h)

    # ---- the entry at k_last: the held force on failure, the final command otherwise
    if code == 0:
        uc = kernels.control_law(kind, cp, x)
        ua = kernels.saturate(uc, u_max)
        if n > 0:
            if has_d:
                ua += d_row[n - 1]
            ua += disturbance(dp, seed, n - 1, dt)
    if k_last % dec == 0:
        if rec_u:
            us[k_last // dec] = ua
        if rec_uc:
            ucs[k_last // dec] = uc
    first_unset = k_last // dec + 1
    if rec_x:
        for r in range(first_unset, xs.shape[0]):
            for i in range(6):
                xs[r, i] = np.nan
    if rec_u:
        for r in range(first_unset, us.shape[0]):
            us[r] = np.nan
    if rec_uc:
        for r in range(first_unset, ucs.shape[0]):
            ucs[r] = np.nan

    if do_sum:
        write_summary(code, k_last, x, A0, A1, A2, u_peak, u_eff, u_tv, dt, summ)
    return code, k_last


_EMPTY1 = np.empty(0)
_EMPTY2 = np.empty((0, 6))


def simulate_one(controller, x0, params, n, dt, substeps, d, u_max, track_limit):
    """Compiled counterpart of ``dipc.simulate._simulate_numpy`` (same arguments and returns)."""
    kind, cp = controller_spec(controller)
    xs = np.empty((n + 1, 6))
    us = np.empty(n + 1)
    ucs = np.empty(n + 1)
    args = (
        kind,
        cp,
        np.ascontiguousarray(x0, dtype=np.float64),
        params.as_array(),
        int(n),
        float(dt),
        int(substeps),
        np.ascontiguousarray(d, dtype=np.float64),
        _EMPTY1,
        np.uint64(0),
        -1.0 if u_max is None else float(u_max),
        -1.0 if track_limit is None else float(track_limit),
        np.zeros(3),
        1,
        xs,
        us,
        ucs,
        _EMPTY1,
    )
    compile_inlined(run_one, args)
    code, k_last = run_one(*args)
    return xs, us, ucs, int(code), int(k_last)
