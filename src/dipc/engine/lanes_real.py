"""Batch lanes with friction and realism: the lock-step lanes of :mod:`.lanes` for runs whose plant
has friction or whose :class:`dipc.Realism` is not ideal.

The same phases as :func:`dipc.engine.lanes.lanes_queue` (measure and check; sin/cos; control law;
force; RK4), plus the sensor (noise, quantisation, differenced velocities, the delay buffer, held in
rows of the workspace) before the law and the actuator (the exact lag and slew limit, sampled at
the RK4 stage times) around the step, in the order of :func:`dipc.engine.single.run_one`, so each
lane's summary equals the single run's bit for bit (tested).  The ideal lanes are not touched:
:func:`dipc.engine.driver.run_batch` sends only runs with friction or realism here.  Friction
``Fs`` is ``None`` or ``(R, 6)``, realism ``rps`` ``None`` or ``(R, RL_LEN)``; numba prunes the
``None`` cases when it compiles.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .. import kernels
from .cache import jit
from .lanes import (
    _WACC,
    _WCODE,
    _WEND,
    _WK,
    _WKIND,
    _WKLAST,
    _WLIVE,
    _WM,
    _WROWS,
    _WRUN,
    _WS,
    _WUA,
    _WUC,
    _WUM,
    _WUMAX,
    _WX,
    _WXO,
    _acc_load,
    _lane_load,
    _lane_measure,
    _lane_packed,
    _lane_params,
    _lane_state,
    _lanes_trig,
    _row,
)
from .noise import disturbance
from .summaries import u_update, write_summary

__all__ = ["lanes_queue_real", "batch_lanes_real"]

# rows after those of .lanes
_WF = _WROWS  # friction (6)
_WRP = _WF + 6  # packed realism (kernels.RL_LEN)
_WUS = _WRP + kernels.RL_LEN  # actuator state: the applied force at the step's start
_WUCMD = _WUS + 1  # the saturated command
_WDIST = _WUCMD + 1  # the period's disturbance
_WU2 = _WDIST + 1  # force at h/2
_WU4 = _WU2 + 1  # force at h
_WMEM = _WU4 + 1  # sensor memory (6)
_WRING = _WMEM + 6  # the delay buffer, kernels.SLOT rows per slot (kernels.delay_slots)


@jit(inline="always")
def _lane_fric(WS, j):
    o = _WF
    return WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j], WS[o + 4, j], WS[o + 5, j]


@jit()
def _load_real(WS, SS, j, i, x0s, Fs, rps, seeds):
    """The friction and realism rows of run ``i`` in lane ``j`` (after :func:`.lanes._lane_load`)."""
    if Fs is not None:
        F = _row(Fs, i)
        for r in range(6):
            WS[_WF + r, j] = F[r]
    if rps is not None:
        rp = _row(rps, i)
        for r in range(kernels.RL_LEN):
            WS[_WRP + r, j] = rp[r]
        mem = kernels.sense_init(_row(x0s, i))
        for r in range(6):
            WS[_WMEM + r, j] = mem[r]
        SS[j] = kernels.sensor_seed(_row(seeds, i))
    WS[_WUS, j] = 0.0


@jit()
def _sense_and_law(kind, WS, SS, W, dt, rps):
    """Each lane's command from what its sensor shows (as :func:`.single.run_one`)."""
    for j in range(W):
        yd = _lane_state(WS, _WX, j)
        ty = (WS[_WS, j], WS[_WS + 1, j], WS[_WS + 2, j], WS[_WS + 3, j])
        if rps is not None:
            rp = WS[_WRP : _WRP + kernels.RL_LEN, j]
            if rp[kernels.RL_SENSE] != 0.0 and WS[_WLIVE, j] != 0.0:
                k = np.int64(WS[_WK, j])
                m = _WMEM
                mem = (WS[m, j], WS[m + 1, j], WS[m + 2, j], WS[m + 3, j], WS[m + 4, j], WS[m + 5, j])
                n = kernels.sensor_noise(SS[j], k, rp)
                y, t, mem = kernels.sense(yd, k, dt, rp, n, mem, ty[0], ty[1], ty[2], ty[3])
                w, r = kernels.delay_slots(k, np.int64(rp[kernels.RL_DELAY]))
                o = _WRING + kernels.SLOT * w
                for i in range(6):
                    WS[m + i, j] = mem[i]
                    WS[o + i, j] = y[i]
                for i in range(4):
                    WS[o + 6 + i, j] = t[i]
                o = _WRING + kernels.SLOT * r
                yd = (WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j], WS[o + 4, j], WS[o + 5, j])
                ty = (WS[o + 6, j], WS[o + 7, j], WS[o + 8, j], WS[o + 9, j])
        kk = kind if kind >= 0 else np.int64(WS[_WKIND, j])
        WS[_WUC, j] = kernels.control_law_t(kk, _lane_packed(WS, j), yd, ty[0], ty[1], ty[2], ty[3])


@jit()
def _forces(WS, W, ds, dps, seeds, dt, has_d, rps):
    """The applied force of every lane (the ideal sequence of run_one, or the actuator's)."""
    for j in range(W):
        ua = kernels.saturate(WS[_WUC, j], WS[_WUMAX, j])
        act = False
        if rps is not None:
            act = WS[_WRP + kernels.RL_ACT, j] != 0.0
        if act:
            WS[_WUCMD, j] = ua
            dist = 0.0
            if WS[_WLIVE, j] != 0.0:
                i = np.int64(WS[_WRUN, j])
                k = np.int64(WS[_WK, j])
                if has_d:
                    dist += ds[i if ds.shape[0] > 1 else 0, k]
                dist += disturbance(_row(dps, i), _row(seeds, i), k, dt)
            WS[_WDIST, j] = dist
            WS[_WUA, j] = WS[_WUS, j] + dist
        else:
            if WS[_WLIVE, j] != 0.0:
                i = np.int64(WS[_WRUN, j])
                k = np.int64(WS[_WK, j])
                if has_d:
                    ua += ds[i if ds.shape[0] > 1 else 0, k]
                ua += disturbance(_row(dps, i), _row(seeds, i), k, dt)
            else:
                ua += 0.0
            WS[_WUA, j] = ua


@jit()
def _rk4_real(WS, h, W, Fs, rps):
    """One RK4 step of every live lane with its stage forces and friction (as :func:`.lanes._lanes_rk4`)."""
    for j in range(W):
        for i in range(6):
            WS[_WXO + i, j] = WS[_WX + i, j]
        ua = WS[_WUA, j]
        WS[_WU2, j] = ua
        WS[_WU4, j] = ua
        if rps is not None and WS[_WRP + kernels.RL_ACT, j] != 0.0:
            rp = WS[_WRP : _WRP + kernels.RL_LEN, j]
            u0 = WS[_WUS, j]
            uc = WS[_WUCMD, j]
            u2 = kernels.actuator_at(u0, uc, 0.5 * h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EH])
            u4 = kernels.actuator_at(u0, uc, h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EF])
            d = WS[_WDIST, j]
            WS[_WUA, j] = u0 + d
            WS[_WU2, j] = u2 + d
            WS[_WU4, j] = u4 + d
            if WS[_WLIVE, j] != 0.0 and math.isfinite(ua):
                WS[_WUS, j] = u4
    for j in range(W):
        x = _lane_state(WS, _WX, j)
        ua = WS[_WUA, j]
        s = (WS[_WS, j], WS[_WS + 1, j], WS[_WS + 2, j], WS[_WS + 3, j])
        if Fs is None:
            r, m = kernels.rk4_stages3(
                x, ua, WS[_WU2, j], WS[_WU4, j], _lane_params(WS, j), None, h, s[0], s[1], s[2], s[3], False
            )
        else:
            r, m = kernels.rk4_stages3(
                x,
                ua,
                WS[_WU2, j],
                WS[_WU4, j],
                _lane_params(WS, j),
                _lane_fric(WS, j),
                h,
                s[0],
                s[1],
                s[2],
                s[3],
                False,
            )
        if not math.isfinite(ua):
            r = (np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
            m = 0.0
        if WS[_WLIVE, j] == 0.0:
            r = x
            m = 0.0
        for i in range(6):
            WS[_WX + i, j] = r[i]
        WS[_WM, j] = m
    for j in range(W):
        if not (WS[_WM, j] < kernels.SHIFT_POLY_MAX):
            xo = _lane_state(WS, _WXO, j)
            s = (WS[_WS, j], WS[_WS + 1, j], WS[_WS + 2, j], WS[_WS + 3, j])
            if Fs is None:
                r = kernels.rk4_step3_t(
                    xo, WS[_WUA, j], WS[_WU2, j], WS[_WU4, j], _lane_params(WS, j), None, h, s[0], s[1], s[2], s[3]
                )
            else:
                r = kernels.rk4_step3_t(
                    xo,
                    WS[_WUA, j],
                    WS[_WU2, j],
                    WS[_WU4, j],
                    _lane_params(WS, j),
                    _lane_fric(WS, j),
                    h,
                    s[0],
                    s[1],
                    s[2],
                    s[3],
                )
            for i in range(6):
                WS[_WX + i, j] = r[i]
    # the force the next substep starts from (actuator lanes) and the held one (the others)
    for j in range(W):
        if rps is not None and WS[_WRP + kernels.RL_ACT, j] != 0.0:
            WS[_WUA, j] = WS[_WUS, j] + WS[_WDIST, j]


@jit()
def lanes_queue_real(
    lo,
    hi,
    W,
    kind,
    kinds,
    cps,
    x0s,
    Ps,
    Fs,
    rps,
    dmax,
    n,
    dt,
    substeps,
    ds,
    dps,
    seeds,
    u_maxs,
    track_limits,
    bands,
    summ,
):
    """:func:`dipc.engine.lanes.lanes_queue` with friction and realism (see the module docstring)."""
    W = min(W, hi - lo)
    h = dt / substeps
    WS = np.zeros((_WRING + kernels.SLOT * (dmax + 1), W))
    SS = np.zeros(W, dtype=np.uint64)
    has_d = ds.shape[1] > 0
    L = min(cps.shape[1], kernels.CP_MAX)
    b0, b1, b2 = bands[0], bands[1], bands[2]
    nxt = lo
    for j in range(W):
        _lane_load(WS, j, nxt, kinds, cps, x0s, Ps, u_maxs, track_limits, n, L)
        _load_real(WS, SS, j, nxt, x0s, Fs, rps, seeds)
        nxt += 1
    while True:
        for j in range(W):
            _lane_measure(WS, j, n, b0, b1, b2)
        for j in range(W):
            while WS[_WEND, j] != 0.0:
                WS[_WEND, j] = 0.0
                write_summary(
                    np.int64(WS[_WCODE, j]),
                    np.int64(WS[_WKLAST, j]),
                    _lane_state(WS, _WX, j),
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
                    _lane_load(WS, j, nxt, kinds, cps, x0s, Ps, u_maxs, track_limits, n, L)
                    _load_real(WS, SS, j, nxt, x0s, Fs, rps, seeds)
                    nxt += 1
                    _lane_measure(WS, j, n, b0, b1, b2)
                else:
                    WS[_WRUN, j] = -1.0
        live = 0
        for j in range(W):
            live += WS[_WLIVE, j] != 0.0
        if live == 0:
            break
        _lanes_trig(WS, W)
        _sense_and_law(kind, WS, SS, W, dt, rps)
        _forces(WS, W, ds, dps, seeds, dt, has_d, rps)
        for j in range(W):
            o = _WUM
            ua = WS[_WUA, j]
            old = (WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j])
            r = u_update(WS[_WK, j], ua, old[0], old[1], old[2], old[3], dt)
            if WS[_WLIVE, j] == 0.0:
                r = old
            for q in range(4):
                WS[o + q, j] = r[q]
        _rk4_real(WS, h, W, Fs, rps)
        for _ in range(substeps - 1):
            _lanes_trig(WS, W)
            _rk4_real(WS, h, W, Fs, rps)
        for j in range(W):
            WS[_WK, j] += WS[_WLIVE, j]
    return hi - lo


@jit(parallel=True)
def batch_lanes_real(
    count,
    lanes,
    queue,
    kinds,
    cps,
    x0s,
    Ps,
    Fs,
    rps,
    dmax,
    n,
    dt,
    substeps,
    ds,
    dps,
    seeds,
    u_maxs,
    track_limits,
    bands,
    summ,
):
    """:func:`dipc.engine.lanes.batch_lanes` with friction and realism."""
    nq = (count + queue - 1) // queue
    for b in prange(nq):
        lo = np.int64(b) * queue
        hi = min(count, lo + queue)
        kind = np.int64(kinds[0]) if kinds.shape[0] == 1 else np.int64(kinds[lo])
        if kinds.shape[0] > 1:
            for i in range(lo + 1, hi):
                if kinds[i] != kind:
                    kind = np.int64(-1)
        lanes_queue_real(
            lo,
            hi,
            lanes,
            kind,
            kinds,
            cps,
            x0s,
            Ps,
            Fs,
            rps,
            dmax,
            n,
            dt,
            substeps,
            ds,
            dps,
            seeds,
            u_maxs,
            track_limits,
            bands,
            summ,
        )
    return count
