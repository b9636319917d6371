"""The compiled batch of runs one by one: :func:`run_one` of each run, in parallel.

The lock-step lanes (:mod:`.lanes`) serve the ideal runs; :func:`dipc.engine.calls.run_batch` decides
which runs go where.  Compiled per law, as :mod:`.single` (:func:`dipc.engine.for_law`).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .cache import jit
from .lanes import run_row
from .single import run_one

__all__ = ["batch_runs"]


@jit(inline="always")
def _row_or_none(a, i):
    """Row ``i`` of a per-run input (:func:`dipc.engine.lanes.run_row`), or ``None`` for an absent
    one (``a is None`` is decided when numba compiles, so each case is its own code)."""
    if a is None:
        return None
    return run_row(a, i)


@jit(parallel=True)
def batch_runs(
    count, cps, x0s, Ps, Fs, rps, qps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits,
    fall_angle, bands, dec, xs, us, summ,
):  # fmt: skip
    """Runs ``0 .. count-1`` in parallel; every per-run input has ``count`` rows or 1 (shared).

    ``Fs``: the plants' friction ``(R, 6)`` or ``None``; ``rps``: the packed realism ``(R, RL_LEN)``
    or ``None``; ``qps``: ``rps`` when some run quantises, else ``None`` (:func:`dipc.kernels.quantizing`;
    numba prunes the ``None`` cases when it compiles)."""
    for ii in prange(count):
        i = np.int64(ii)
        run_one(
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
            fall_angle,
            bands,
            dec,
            run_row(xs, i),
            run_row(us, i),
            np.empty(0),
            np.empty((0, 6)),
            summ[i],
        )
    return count
