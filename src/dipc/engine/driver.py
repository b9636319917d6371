"""The batch driver: many runs in parallel, per run (:func:`run_one`) or in lanes (:mod:`.lanes`).

The lock-step lanes serve the ideal runs (no friction, ideal realism), whose step vectorises across
runs; runs with friction or realism go one by one through :func:`run_one` (their branches do not
vectorise, and lock-stepping them was measured slower: ``docs/performance.md``).  A batch that
mixes both is split, and each run's summary is the same bit for bit whichever way it goes.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from .. import kernels
from .cache import compile_inlined, jit
from .lanes import LANES, batch_lanes, run_row
from .single import run_one

__all__ = ["batch_runs", "run_batch", "realistic_runs"]


@jit(inline="always")
def _row_or_none(a, i):
    """Row ``i`` of a per-run input (:func:`dipc.engine.lanes.run_row`), or ``None`` for an absent
    one (``a is None`` is decided when numba compiles, so each case is its own code)."""
    if a is None:
        return None
    return run_row(a, i)


@jit(parallel=True)
def batch_runs(
    count, kinds, cps, x0s, Ps, Fs, rps, qps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits,
    bands, dec, xs, us, summ,
):  # fmt: skip
    """Runs ``0 .. count-1`` in parallel; every per-run input has ``count`` rows or 1 (shared).

    ``Fs``: the plants' friction ``(R, 6)`` or ``None``; ``rps``: the packed realism ``(R, RL_LEN)``
    or ``None``; ``qps``: ``rps`` when some run quantises, else ``None`` (:func:`dipc.kernels.quantizing`;
    numba prunes the ``None`` cases when it compiles)."""
    for ii in prange(count):
        i = np.int64(ii)
        run_one(
            run_row(kinds, i),
            run_row(cps, i),
            run_row(x0s, i),
            run_row(Ps, i),
            _row_or_none(Fs, i),
            _row_or_none(rps, i),
            _row_or_none(qps, i),
            n,
            dt,
            substeps,
            run_row(ds, i),
            run_row(dps, i),
            run_row(seeds, i),
            run_row(u_maxs, i),
            run_row(track_limits, i),
            bands,
            dec,
            run_row(xs, i),
            run_row(us, i),
            np.empty(0),
            np.empty((0, 6)),
            summ[i],
        )
    return count


def realistic_runs(count, Fs, rps) -> np.ndarray:
    """``(count,)`` bool: the runs whose plant has friction or whose realism is not ideal."""
    real = np.zeros(count, dtype=bool)
    if Fs is not None:
        real |= np.broadcast_to(np.any(Fs != 0.0, axis=1), (count,))
    if rps is not None:
        flags = (rps[:, kernels.RL_ACT] != 0.0) | (rps[:, kernels.RL_SENSE] != 0.0)
        real |= np.broadcast_to(flags, (count,))
    return real


def _take(a, idx):
    """Rows ``idx`` of a per-run input (a shared one, with one row, as it is)."""
    return a if a.shape[0] == 1 else np.ascontiguousarray(a[idx])


def _with_chunksize(chunksize, fn, args):
    compile_inlined(fn, args)
    old = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(int(chunksize))
    try:
        return fn(*args)
    finally:
        numba.set_parallel_chunksize(old)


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

    Summaries only (``xs`` and ``us`` without samples) and ``lanes >= 2``: the ideal runs go in queues
    of ``queue`` runs (default: a quarter of the runs per thread, between ``lanes`` and ``64 lanes``)
    through ``lanes`` lanes in lock step (:func:`lanes_queue`, SIMD across runs), one queue per
    thread at a time.  Every other run is :func:`run_one`, ``chunksize`` runs handed to a thread at a
    time (dynamic scheduling balances runs that fail early against runs that go to the end).  Both
    give the same summaries bit for bit.  ``Fs``: the plants' friction ``(R, 6)`` or ``None``;
    ``rps``: the packed realism ``(R, RL_LEN)`` or ``None``.
    """
    per_run = (kinds, cps, x0s, Ps, ds, dps, seeds, u_maxs, track_limits)
    if lanes < 2 or xs.shape[1] != 0 or us.shape[1] != 0:
        return _one_by_one(count, per_run, n, dt, substeps, bands, dec, xs, us, summ, chunksize, Fs, rps)
    real = realistic_runs(count, Fs, rps)
    for mask, lane in ((~real, True), (real, False)):
        idx = np.flatnonzero(mask)
        if idx.size == 0:
            continue
        whole = idx.size == count
        part = per_run if whole else tuple(_take(a, idx) for a in per_run)
        sub = summ if whole else np.empty((idx.size, summ.shape[1]))
        if lane:
            _lanes(idx.size, part, n, dt, substeps, bands, sub, lanes, queue)
        else:
            fr = None if Fs is None else _take(Fs, idx)
            fr = None if fr is None or not np.any(fr) else fr
            rr = None if rps is None else _take(rps, idx)
            _one_by_one(idx.size, part, n, dt, substeps, bands, dec, xs, us, sub, chunksize, fr, rr)
        if not whole:
            summ[idx] = sub
    return count


def _lanes(count, per_run, n, dt, substeps, bands, summ, lanes, queue):
    """The ideal runs in lock-step lanes (:func:`batch_lanes`)."""
    kinds, cps, x0s, Ps, ds, dps, seeds, u_maxs, track_limits = per_run
    if queue is None:
        queue = max(lanes, min(64 * lanes, -(-count // (4 * numba.get_num_threads()))))
    args = (count, int(lanes), int(queue), kinds, cps, x0s, Ps, n, dt, substeps)
    args = args + (ds, dps, seeds, u_maxs, track_limits, bands, summ)
    return _with_chunksize(1, batch_lanes, args)


def _one_by_one(count, per_run, n, dt, substeps, bands, dec, xs, us, summ, chunksize, Fs, rps):
    """Each run by :func:`run_one` (:func:`batch_runs`)."""
    kinds, cps, x0s, Ps, ds, dps, seeds, u_maxs, track_limits = per_run
    args = (count, kinds, cps, x0s, Ps, Fs, rps, kernels.quantizing(rps), n, dt, substeps, ds, dps, seeds)
    args = args + (u_maxs, track_limits, bands, dec, xs, us, summ)
    return _with_chunksize(chunksize, batch_runs, args)
