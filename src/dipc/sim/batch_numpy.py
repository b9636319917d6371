"""The runs of a batch whose law numba cannot compile: the numpy loop, run by run, over processes.

A Python callable ``(t, y) -> u`` (a policy of a learning library, an MPC, a table lookup) or a
:class:`dipc.Law` that numba cannot compile runs through :func:`dipc.sim.loop.simulate_numpy`, the
reference loop of :func:`dipc.simulate`, on the batch's own per-run inputs; each run's summary row
is folded from its trajectory by :func:`dipc.engine.summaries.summary_of_run`, the accumulators of
the compiled engine, so a run's numbers are those of the same run through :func:`dipc.simulate`
with ``backend="numpy"``.  Runs spread over processes (``fork``) when there are enough of them (not inside a daemonic process, such
as a worker of a sweep's Dask cluster, which spreads the runs itself).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .. import engine, kernels
from .loop import simulate_numpy

__all__ = ["numpy_runs", "MIN_RUNS_PER_PROCESS"]

#: Below this many runs per process the runs stay in this process.
MIN_RUNS_PER_PROCESS = 4


class _Bound:
    """A law with one run's parameter vector, as the numpy loop calls a controller."""

    def __init__(self, law, cp):
        self.law = law
        self._cp = cp

    def packed(self):
        return self._cp

    def __call__(self, t, x):
        return self.law.py(t, x, self._cp)


class _Plant:
    """One run's packed plant, as the numpy loop reads a :class:`dipc.DIPCParams`."""

    def __init__(self, P, F):
        self._P, self._F = P, F
        self.has_friction = F is not None and bool(np.any(F != 0.0))

    def as_array(self):
        return self._P

    def friction(self):
        return tuple(float(v) for v in self._F)


class _Realism:
    """One run's packed realism, as the numpy loop reads a :class:`dipc.Realism`."""

    def __init__(self, rp):
        self._rp = rp
        self.is_ideal = rp is None or (rp[kernels.RL_ACT] == 0.0 and rp[kernels.RL_SENSE] == 0.0)

    def packed(self, dt, substeps=1, n=None):
        return self._rp


def _row(a, i):
    return a[i] if a.shape[0] > 1 else a[0]


def _one(args):
    law, cp, x0, P, F, rp, n, dt, substeps, d, dp, seed, u_max, track_limit, (fall, bands) = args
    if dp.size:
        series = engine.disturbance_series(dp, int(seed), n, dt)
        d = series if d.size == 0 else d + series
    xs, us, ucs, code, k_last, _ = simulate_numpy(
        _Bound(law, cp), x0, _Plant(P, F), n, dt, substeps, d, None if u_max < 0 else u_max,
        None if track_limit < 0 else track_limit, _Realism(rp), np.uint64(seed), 1, fall,
    )  # fmt: skip
    summ = np.empty(engine.NSUMMARY)
    engine.summary_of_run(xs, us, code, k_last, dt, bands, summ)
    return summ, xs, us


#: The jobs of the running :func:`numpy_runs` (read by the forked workers).
_JOBS: list = []


def _job(i: int):
    return _one(_JOBS[i])


def numpy_runs(law, count, per_run, n, dt, substeps, judge, dec, xs, us, summ, Fs, rps) -> None:
    """Runs ``0 .. count-1`` of ``law`` through the numpy loop: each run's summary into ``summ``
    (and its trajectory, every ``dec``-th sample, into ``xs`` / ``us`` where they have samples);
    ``judge``: the fall angle and the settling bands (:func:`dipc.engine.run_batch`)."""
    cps, x0s, Ps, ds, dps, seeds, u_maxs, track_limits = per_run
    jobs = [
        (law, _row(cps, i), _row(x0s, i), _row(Ps, i), None if Fs is None else _row(Fs, i),
         None if rps is None else _row(rps, i), n, dt, substeps,
         _row(ds, i) if ds.shape[1] else np.empty(0), _row(dps, i) if dps.shape[1] else np.empty(0),
         int(_row(seeds, i)), float(_row(u_maxs, i)), float(_row(track_limits, i)), judge)
        for i in range(count)
    ]  # fmt: skip
    procs = min(os.cpu_count() or 1, count // MIN_RUNS_PER_PROCESS)
    # a daemonic process (a worker of a sweep's Dask cluster, which spreads the runs itself) has no children
    if procs > 1 and "fork" in multiprocessing.get_all_start_methods() and not multiprocessing.current_process().daemon:
        # the forked workers inherit the jobs (a law or callable need not pickle): only indices travel
        _JOBS[:] = jobs
        try:
            with ProcessPoolExecutor(procs, mp_context=multiprocessing.get_context("fork")) as pool:
                results = list(pool.map(_job, range(count), chunksize=max(1, count // (4 * procs))))
        finally:
            _JOBS.clear()
    else:
        results = [_one(j) for j in jobs]
    for i, (row, x, u) in enumerate(results):
        summ[i] = row
        if xs.shape[1]:
            m = xs.shape[1]
            xs[i] = np.nan
            us[i] = np.nan
            rows = x[::dec][:m]
            xs[i, : rows.shape[0]] = rows
            us[i, : rows.shape[0]] = u[::dec][:m]
