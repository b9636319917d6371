"""The batch driver: many runs in parallel, per run (:func:`run_one`) or in lanes (:mod:`.lanes`)."""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from .cache import compile_inlined, jit
from .lanes import LANES, batch_lanes
from .lanes_real import batch_lanes_real
from .single import run_one

__all__ = ["batch_runs", "run_batch"]


@jit(inline="always")
def _row(a, i):
    return a[i] if a.shape[0] > 1 else a[0]


@jit(parallel=True)
def batch_runs(
    count, kinds, cps, x0s, Ps, Fs, rps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, bands, dec, xs, us, summ
):
    """Runs ``0 .. count-1`` in parallel; every per-run input has ``count`` rows or 1 (shared).

    ``Fs``: the plants' friction ``(R, 6)`` or ``None``; ``rps``: the packed realism ``(R, RL_LEN)``
    or ``None`` (numba prunes the ``None`` cases when it compiles)."""
    for ii in prange(count):
        i = np.int64(ii)
        z = np.int64(0)
        ik = i if kinds.shape[0] > 1 else z
        ic = i if cps.shape[0] > 1 else z
        ix = i if x0s.shape[0] > 1 else z
        ip = i if Ps.shape[0] > 1 else z
        idd = i if ds.shape[0] > 1 else z
        idp = i if dps.shape[0] > 1 else z
        ise = i if seeds.shape[0] > 1 else z
        ium = i if u_maxs.shape[0] > 1 else z
        itl = i if track_limits.shape[0] > 1 else z
        ixs = i if xs.shape[0] > 1 else z
        ius = i if us.shape[0] > 1 else z
        if Fs is None:
            if rps is None:
                run_one(
                    kinds[ik],
                    cps[ic],
                    x0s[ix],
                    Ps[ip],
                    None,
                    None,
                    n,
                    dt,
                    substeps,
                    ds[idd],
                    dps[idp],
                    seeds[ise],
                    u_maxs[ium],
                    track_limits[itl],
                    bands,
                    dec,
                    xs[ixs],
                    us[ius],
                    np.empty(0),
                    np.empty((0, 6)),
                    summ[i],
                )
            else:
                run_one(
                    kinds[ik],
                    cps[ic],
                    x0s[ix],
                    Ps[ip],
                    None,
                    _row(rps, i),
                    n,
                    dt,
                    substeps,
                    ds[idd],
                    dps[idp],
                    seeds[ise],
                    u_maxs[ium],
                    track_limits[itl],
                    bands,
                    dec,
                    xs[ixs],
                    us[ius],
                    np.empty(0),
                    np.empty((0, 6)),
                    summ[i],
                )
        else:
            if rps is None:
                run_one(
                    kinds[ik],
                    cps[ic],
                    x0s[ix],
                    Ps[ip],
                    _row(Fs, i),
                    None,
                    n,
                    dt,
                    substeps,
                    ds[idd],
                    dps[idp],
                    seeds[ise],
                    u_maxs[ium],
                    track_limits[itl],
                    bands,
                    dec,
                    xs[ixs],
                    us[ius],
                    np.empty(0),
                    np.empty((0, 6)),
                    summ[i],
                )
            else:
                run_one(
                    kinds[ik],
                    cps[ic],
                    x0s[ix],
                    Ps[ip],
                    _row(Fs, i),
                    _row(rps, i),
                    n,
                    dt,
                    substeps,
                    ds[idd],
                    dps[idp],
                    seeds[ise],
                    u_maxs[ium],
                    track_limits[itl],
                    bands,
                    dec,
                    xs[ixs],
                    us[ius],
                    np.empty(0),
                    np.empty((0, 6)),
                    summ[i],
                )
    return count


def run_batch(
    count,
    kinds,
    cps,
    x0s,
    Ps,
    n,
    dt,
    substeps,
    ds,
    dps,
    seeds,
    u_maxs,
    track_limits,
    bands,
    dec,
    xs,
    us,
    summ,
    chunksize: int = 4,
    lanes: int = LANES,
    queue: int | None = None,
    Fs=None,
    rps=None,
):
    """Low-level parallel batch (validated, C-contiguous inputs; see :func:`dipc.batch.simulate_batch`).

    Summaries only (``xs`` and ``us`` without samples) and ``lanes >= 2``: queues of ``queue`` runs
    (default: a quarter of the runs per thread, between ``lanes`` and ``64 lanes``) go through
    ``lanes`` lanes in lock step (:func:`lanes_queue`, SIMD across runs), one queue per thread
    at a time.
    Otherwise each run is :func:`run_one`, ``chunksize`` runs handed to a thread at a time (dynamic
    scheduling balances runs that fail early against runs that go to the end).  Both give the
    same summaries bit for bit.  ``Fs`` (friction, ``(R, 6)``) and ``rps`` (packed realism,
    ``(R, RL_LEN)``) go through the lanes of :mod:`.lanes_real` (or one by one with ``lanes=1``).
    """
    if lanes >= 2 and xs.shape[1] == 0 and us.shape[1] == 0 and (Fs is not None or rps is not None):
        from .. import kernels

        if queue is None:
            queue = max(lanes, min(64 * lanes, -(-count // (4 * numba.get_num_threads()))))
        dmax = 0 if rps is None else int(np.max(rps[:, kernels.RL_DELAY]))
        args = (count, int(lanes), int(queue), kinds, cps, x0s, Ps, Fs, rps, dmax, n, dt, substeps)
        args = args + (ds, dps, seeds, u_maxs, track_limits, bands, summ)
        compile_inlined(batch_lanes_real, args)
        old = numba.get_parallel_chunksize()
        numba.set_parallel_chunksize(1)
        try:
            return batch_lanes_real(*args)
        finally:
            numba.set_parallel_chunksize(old)
    if lanes >= 2 and xs.shape[1] == 0 and us.shape[1] == 0 and Fs is None and rps is None:
        if queue is None:
            queue = max(lanes, min(64 * lanes, -(-count // (4 * numba.get_num_threads()))))
        args = (
            count,
            int(lanes),
            int(queue),
            kinds,
            cps,
            x0s,
            Ps,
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
        compile_inlined(batch_lanes, args)
        old = numba.get_parallel_chunksize()
        numba.set_parallel_chunksize(1)
        try:
            return batch_lanes(*args)
        finally:
            numba.set_parallel_chunksize(old)
    old = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(int(chunksize))
    try:
        args = (
            count,
            kinds,
            cps,
            x0s,
            Ps,
            Fs,
            rps,
            n,
            dt,
            substeps,
            ds,
            dps,
            seeds,
            u_maxs,
            track_limits,
            bands,
            dec,
            xs,
            us,
            summ,
        )
        compile_inlined(batch_runs, args)
        return batch_runs(*args)
    finally:
        numba.set_parallel_chunksize(old)
