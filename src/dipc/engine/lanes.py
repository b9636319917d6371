"""Batch lanes: W runs advanced in lock step so that LLVM vectorises the step across runs.

A summaries-only batch sends queues of runs through :data:`LANES` lanes in lock step
(:func:`lanes_queue`): every per-lane quantity lives in one workspace array indexed
``[row, lane]``, and each phase of a step (measure and check; sin/cos; control law; force; RK4)
is a loop over the lanes that calls the same kernels as :func:`dipc.engine.single.run_one` (and the
law this module instance was compiled with, :mod:`dipc.engine.law`).  Each lane keeps its own
sample index; a lane whose run ends writes the run's summary and takes the next run of the queue.  With the kernels inlined, LLVM vectorises the law
and RK4 loops across lanes (4 doubles per AVX2 instruction).  The RK4 lanes use the branch-free
polynomial stage shifts of :func:`dipc.kernels.rk4_stages`; a lane whose stage offsets reach
``SHIFT_POLY_MAX`` is redone by :func:`dipc.kernels.rk4_step_t`, which is exactly what the
single-run loop computes, so the summaries equal :func:`~dipc.engine.single.run_one`'s bit for bit (tested).  Lanes
without a run (the end of a queue) are computed, not committed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .. import kernels
from .cache import jit
from .law import LANE_PARAMS, LAW_T, PLEN
from .noise import disturbance
from .summaries import acc_init, acc_update, u_update, write_summary

__all__ = ["LANES", "lanes_queue", "batch_lanes", "run_row"]

#: Lanes (runs advanced together) of the summaries-only batch (:func:`run_batch` ``lanes``).
LANES = 16

# Rows of the lanes' workspace (rows x lanes): every per-lane quantity lives in one array, indexed
# [row, lane], so that each lane loop reads and writes unit-stride rows of a single array (the
# loop vectoriser then needs no run-time alias checks between arrays).
_WX = 0  # state (6)
_WXO = 6  # state at the start of the step (6)
_WS = 12  # sin phi1, cos phi1, sin phi2, cos phi2 at the state (4)
_WUC = 16  # commanded force
_WUA = 17  # applied force (saturated, plus disturbance)
_WM = 18  # largest stage offset of the step (kernels.rk4_stages)
_WLIVE = 19  # 1 while the run goes on, 0 once it has ended
_WP = 20  # plant parameters (10)
_WCP = 30  # the law's parameter vector (PLEN rows)
_WACC = _WCP + PLEN  # metric accumulators of x0, phi1, phi2 (3 x 8, see acc_init)
_WUM = _WACC + 24  # u_peak, u_eff, u_tv, u_prev
_WCODE = _WUM + 4  # status code (as a float)
_WKLAST = _WCODE + 1  # last sample (as a float)
_WUMAX = _WKLAST + 1  # saturation limit
_WTRACK = _WUMAX + 1  # track limit
_WRUN = _WTRACK + 1  # index of the lane's run (-1: the lane is idle)
_WK = _WRUN + 1  # the lane's sample index k
_WEND = _WK + 1  # 1 when the lane's run has just ended (failed, or reached its last sample)
_WROWS = _WEND + 1


@jit(inline="always")
def run_row(a, i):
    """Row ``i`` of a per-run input, or its only row when shared."""
    return a[i] if a.shape[0] > 1 else a[0]


@jit(inline="always")
def lane_state(WS, o, j):
    """The 6 rows ``o .. o+5`` of lane ``j`` of a workspace (a state) as a tuple."""
    return WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j], WS[o + 4, j], WS[o + 5, j]


@jit(inline="always")
def lane_params(WS, o, j):
    """The 10 rows ``o .. o+9`` of lane ``j`` (the plant parameters, :meth:`dipc.DIPCParams.as_array`) as a tuple."""
    return (
        WS[o, j],
        WS[o + 1, j],
        WS[o + 2, j],
        WS[o + 3, j],
        WS[o + 4, j],
        WS[o + 5, j],
        WS[o + 6, j],
        WS[o + 7, j],
        WS[o + 8, j],
        WS[o + 9, j],
    )


@jit(inline="always")
def _acc_load(WS, o, j):
    """The accumulators of :func:`acc_init` stored in rows ``o .. o+7`` of lane ``j``."""
    return (WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j], WS[o + 4, j], WS[o + 5, j], WS[o + 6, j], WS[o + 7, j])


@jit(inline="always")
def _acc_store(WS, o, j, A):
    WS[o, j] = A[0]
    WS[o + 1, j] = A[1]
    WS[o + 2, j] = A[2]
    WS[o + 3, j] = A[3]
    WS[o + 4, j] = A[4]
    WS[o + 5, j] = A[5]
    WS[o + 6, j] = A[6]
    WS[o + 7, j] = A[7]


@jit(inline="always")
def _lanes_law(WS, W, dt):
    """Commanded force of every lane: the law (:mod:`dipc.engine.law`) on the lane's state, at the
    lane's time, with its parameters read as a tuple (``LANE_PARAMS``), so the loop vectorises."""
    for j in range(W):
        WS[_WUC, j] = LAW_T(
            WS[_WK, j] * dt,
            lane_state(WS, _WX, j),
            LANE_PARAMS(WS, _WCP, j),
            WS[_WS, j],
            WS[_WS + 1, j],
            WS[_WS + 2, j],
            WS[_WS + 3, j],
        )


@jit(inline="always")
def lanes_trig(WS, W, ox, os):
    """Rows ``os .. os+3`` of lanes ``0 .. W-1``: the sines and cosines (libm) of both angles of the
    state in rows ``ox .. ox+5``."""
    for j in range(W):
        WS[os, j] = math.sin(WS[ox + 2, j])
        WS[os + 1, j] = math.cos(WS[ox + 2, j])
        WS[os + 2, j] = math.sin(WS[ox + 4, j])
        WS[os + 3, j] = math.cos(WS[ox + 4, j])


@jit(inline="always")
def _lanes_rk4(WS, h, W):
    """One RK4 step of every live lane: SIMD with polynomial stage shifts, then the lanes whose
    stage offsets reached ``SHIFT_POLY_MAX`` redone by :func:`dipc.kernels.rk4_step_t` (exactly the
    step of the single-run engine).  A non-finite force makes the state NaN (as ``run_one``)."""
    for j in range(W):
        for i in range(6):
            WS[_WXO + i, j] = WS[_WX + i, j]
    for j in range(W):
        x = lane_state(WS, _WX, j)
        ua = WS[_WUA, j]
        r, m = kernels.rk4_stages(
            x, ua, lane_params(WS, _WP, j), h, WS[_WS, j], WS[_WS + 1, j], WS[_WS + 2, j], WS[_WS + 3, j], False
        )
        if not math.isfinite(ua):
            r = (np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
            m = 0.0
        if WS[_WLIVE, j] == 0.0:
            r = x
            m = 0.0
        WS[_WX, j] = r[0]
        WS[_WX + 1, j] = r[1]
        WS[_WX + 2, j] = r[2]
        WS[_WX + 3, j] = r[3]
        WS[_WX + 4, j] = r[4]
        WS[_WX + 5, j] = r[5]
        WS[_WM, j] = m
    for j in range(W):
        if not (WS[_WM, j] < kernels.SHIFT_POLY_MAX):
            r = kernels.rk4_step_t(
                lane_state(WS, _WXO, j),
                WS[_WUA, j],
                lane_params(WS, _WP, j),
                h,
                WS[_WS, j],
                WS[_WS + 1, j],
                WS[_WS + 2, j],
                WS[_WS + 3, j],
            )
            for i in range(6):
                WS[_WX + i, j] = r[i]


@jit(inline="always")
def _lanes_flush(WS, W):
    """:func:`dipc.kernels.flush_tiny` of the lanes whose period is due (as the single-run loop)."""
    for j in range(W):
        if kernels.flush_due(np.int64(WS[_WK, j])):
            r = kernels.flush_tiny(lane_state(WS, _WX, j))
            for i in range(6):
                WS[_WX + i, j] = r[i]


@jit(inline="always")
def _lane_load(WS, j, i, cps, x0s, Ps, u_maxs, track_limits, n, L):
    """Put run ``i`` into lane ``j`` at its sample 0."""
    x0 = run_row(x0s, i)
    P = run_row(Ps, i)
    cp = run_row(cps, i)
    for r in range(6):
        WS[_WX + r, j] = x0[r]
    for r in range(10):
        WS[_WP + r, j] = P[r]
    for r in range(L):
        WS[_WCP + r, j] = cp[r]
    WS[_WLIVE, j] = 1.0
    WS[_WRUN, j] = i
    WS[_WK, j] = 0.0
    WS[_WEND, j] = 0.0
    WS[_WCODE, j] = 0.0
    WS[_WKLAST, j] = n
    WS[_WUMAX, j] = run_row(u_maxs, i)
    WS[_WTRACK, j] = run_row(track_limits, i)
    _acc_store(WS, _WACC, j, acc_init(x0[0]))
    _acc_store(WS, _WACC + 8, j, acc_init(x0[2]))
    _acc_store(WS, _WACC + 16, j, acc_init(x0[4]))
    for r in range(4):
        WS[_WUM + r, j] = 0.0


@jit(inline="always")
def _lane_measure(WS, j, n, b0, b1, b2, fall):
    """Sample ``k`` of lane ``j``: fold it into the metrics, then the failure check (as :func:`run_one`).

    Branch-free (an ended or idle lane computes and keeps its values), so that the loop over the
    lanes vectorises.  Sets ``_WEND`` when the run ends at this sample (it failed, or ``k == n``).
    """
    k = WS[_WK, j]  # a float: exact, and the accumulators' arithmetic gives what run_one's integer k gives
    x = lane_state(WS, _WX, j)
    A0 = _acc_load(WS, _WACC, j)
    A1 = _acc_load(WS, _WACC + 8, j)
    A2 = _acc_load(WS, _WACC + 16, j)
    alive = WS[_WLIVE, j] != 0.0
    N0 = acc_update(A0, x[0], k, b0)
    N1 = acc_update(A1, x[2], k, b1)
    N2 = acc_update(A2, x[4], k, b2)
    if alive:
        A0 = N0
        A1 = N1
        A2 = N2
    _acc_store(WS, _WACC, j, A0)
    _acc_store(WS, _WACC + 8, j, A1)
    _acc_store(WS, _WACC + 16, j, A2)
    c = kernels.failure_code(x, WS[_WTRACK, j], fall)
    if alive and c != 0:
        WS[_WCODE, j] = c
        WS[_WKLAST, j] = k
    if alive and (c != 0 or k == n):
        WS[_WLIVE, j] = 0.0
        WS[_WEND, j] = 1.0


@jit()
def lanes_queue(
    lo, hi, W, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, fall_angle, bands, summ
):
    """Runs ``lo .. hi-1`` through ``W`` lanes in lock step, summaries only (the semantics of
    :func:`run_one`, which the tests check bit for bit).  A lane whose run ends writes the run's
    summary and takes the next run of the queue, so runs that end early leave no lane idle until
    the queue runs out.  Every run has this module's law (:mod:`dipc.engine.law`)."""
    W = min(W, hi - lo)
    h = dt / substeps
    WS = np.zeros((_WROWS, W))
    has_d = ds.shape[1] > 0
    has_dp = dps.shape[1] > 0
    L = min(cps.shape[1], PLEN)
    b0, b1, b2 = bands[0], bands[1], bands[2]
    nxt = lo
    for j in range(W):
        _lane_load(WS, j, nxt, cps, x0s, Ps, u_maxs, track_limits, n, L)
        nxt += 1
    while True:
        # ---- each lane's current sample: measure, then the failure check
        for j in range(W):
            _lane_measure(WS, j, n, b0, b1, b2, fall_angle)
        # ---- ended runs: write the summary, refill the lane (its sample 0 is measured at once)
        for j in range(W):
            while WS[_WEND, j] != 0.0:
                WS[_WEND, j] = 0.0
                write_summary(
                    np.int64(WS[_WCODE, j]),
                    np.int64(WS[_WKLAST, j]),
                    lane_state(WS, _WX, j),
                    _acc_load(WS, _WACC, j),
                    _acc_load(WS, _WACC + 8, j),
                    _acc_load(WS, _WACC + 16, j),
                    WS[_WUM, j],
                    WS[_WUM + 1, j],
                    WS[_WUM + 2, j],
                    dt,
                    summ[np.int64(WS[_WRUN, j])],
                )
                if nxt < hi:
                    _lane_load(WS, j, nxt, cps, x0s, Ps, u_maxs, track_limits, n, L)
                    nxt += 1
                    _lane_measure(WS, j, n, b0, b1, b2, fall_angle)
                else:
                    WS[_WRUN, j] = -1.0
        live = 0
        for j in range(W):
            live += WS[_WLIVE, j] != 0.0
        if live == 0:
            break
        # ---- control over [t_k, t_k+1) of every lane
        lanes_trig(WS, W, _WX, _WS)
        _lanes_law(WS, W, dt)
        if has_d or has_dp:
            for j in range(W):
                ua = kernels.saturate(WS[_WUC, j], WS[_WUMAX, j])
                if WS[_WLIVE, j] != 0.0:
                    i = np.int64(WS[_WRUN, j])
                    k = np.int64(WS[_WK, j])
                    if has_d:
                        ua += ds[i if ds.shape[0] > 1 else 0, k]
                    ua += disturbance(run_row(dps, i), run_row(seeds, i), k, dt)
                WS[_WUA, j] = ua
        else:
            for j in range(W):
                WS[_WUA, j] = kernels.saturate(WS[_WUC, j], WS[_WUMAX, j]) + 0.0  # + 0.0: as run_one's zero disturbance
        for j in range(W):
            o = _WUM
            ua = WS[_WUA, j]
            old = (WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j])
            r = u_update(WS[_WK, j], ua, old[0], old[1], old[2], old[3], dt)
            if WS[_WLIVE, j] == 0.0:
                r = old
            WS[o, j] = r[0]
            WS[o + 1, j] = r[1]
            WS[o + 2, j] = r[2]
            WS[o + 3, j] = r[3]
        _lanes_rk4(WS, h, W)
        for _ in range(substeps - 1):
            lanes_trig(WS, W, _WX, _WS)
            _lanes_rk4(WS, h, W)
        _lanes_flush(WS, W)
        for j in range(W):
            WS[_WK, j] += WS[_WLIVE, j]
    return hi - lo


@jit(parallel=True)
def batch_lanes(
    count, lanes, queue, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, fall_angle, bands, summ
):
    """Summaries of runs ``0 .. count-1``: queues of ``queue`` runs, each through ``lanes`` lanes in
    lock step (:func:`lanes_queue`), queues in parallel."""
    nq = (count + queue - 1) // queue
    for b in prange(nq):
        lo = np.int64(b) * queue
        hi = min(count, lo + queue)
        lanes_queue(
            lo, hi, lanes, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, fall_angle, bands, summ
        )
    return count
