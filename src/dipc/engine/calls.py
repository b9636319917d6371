"""The Python entry points of the compiled loops: pick the law's engine (:func:`for_law`), lay out
the arrays, call.

* :func:`simulate_one` -- one run (what ``dipc.simulate`` calls);
* :func:`run_batch` -- many runs in parallel, the ideal runs in lock-step lanes, the others one by
  one, each group of runs with the same law through that law's engine;
* :func:`law_cost` -- the cost of one compiled evaluation of a law (``dipc bench``).
"""

from __future__ import annotations

import time

import numba
import numpy as np

from .. import kernels
from ..controllers.base import NoControl
from ..tables import FALL_ANGLE
from .cache import compile_inlined
from .lanes import LANES
from .specialise import LawCompileError, for_law

__all__ = ["supports", "controller_spec", "engine_of", "simulate_one", "run_batch", "realistic_runs", "law_cost"]


def supports(controller) -> bool:
    """True for ``None`` and every controller with a :class:`dipc.Law` (``controller.law``) and a
    parameter vector (``controller.packed()``): dipc's own and a user's law with its values.  Whether
    numba compiles a user's law is known when its engine is built (:func:`engine_of`)."""
    return controller is None or (hasattr(controller, "law") and hasattr(controller, "packed"))


def controller_spec(controller):
    """``(law, parameter vector)`` of a controller (``None`` -> no control)."""
    if controller is None:
        controller = NoControl()
    law, cp = controller.law, np.ascontiguousarray(controller.packed(), dtype=np.float64)
    if cp.ndim != 1 or cp.size < law.size:
        raise ValueError(
            f"controller {law.name!r}: its parameter vector has {cp.size} entries, the law reads {law.size}"
        )
    return law, cp


def engine_of(controller):
    """The compiled modules of ``controller``'s law (:func:`for_law`); :class:`LawCompileError`
    when numba cannot compile it."""
    law, cp = controller_spec(controller)
    return for_law(law, cp.size)


_EMPTY1 = np.empty(0)
_EMPTY2 = np.empty((0, 6))


def _outputs(rows, measured):
    """The run's records ``(xs, us, ucs, ys)`` (``ys`` empty unless ``measured``), views of one block.

    One allocation, not four: glibc returns the top of its heap to the system when more than its trim
    threshold (twice the largest block it has freed from a mapping) is free there, and the four arrays
    of a realistic run (1.1 MB at 10^4 samples) freed together crossed it: every run of a loop faulted
    its pages in afresh (about 200 faults per run, tested).  One block raises the threshold to its own
    size (``docs/performance.md``); a record kept alone keeps it alive (<= 14 floats per sample)."""
    blk = np.empty(rows * (14 if measured else 8))
    xs = blk[: 6 * rows].reshape(rows, 6)
    us = blk[6 * rows : 7 * rows]
    ucs = blk[7 * rows : 8 * rows]
    ys = blk[8 * rows :].reshape(rows, 6) if measured else _EMPTY2
    return xs, us, ucs, ys


def simulate_one(
    controller, x0, params, n, dt, substeps, d, u_max, track_limit, realism=None, seed=0, record_every=1, measured=True,
    fall_angle=FALL_ANGLE,
):  # fmt: skip
    """Compiled counterpart of the numpy loop of :func:`dipc.simulate` (same arguments and returns).

    ``d``: the disturbance samples (``n``, or 0 for none).  Stores every ``record_every``-th sample
    and the last one (:func:`dipc.sim.arguments.recorded_samples`): returns ``(xs, us, ucs, code, k_last,
    ys)`` with one row per stored sample; ``ys``: the measured states when ``realism`` has a sensor
    effect and ``measured`` (default), else ``None`` (the same run, without that record).
    ``fall_angle``: the fall check's angle [rad] (:func:`dipc.tasks.fall_angle`; ``inf``: none).
    """
    law, cp = controller_spec(controller)
    run_one = for_law(law, cp.size).single.run_one
    rows = n // record_every + 2  # the grid and a tail row for an off-grid last sample
    rp = None if realism is None or realism.is_ideal else realism.packed(dt, substeps, n)
    xs, us, ucs, ys = _outputs(rows, measured and rp is not None and realism.has_sensor)
    args = (
        cp,
        np.ascontiguousarray(x0, dtype=np.float64),
        params.as_array(),
        params.friction() if params.has_friction else None,
        rp,
        kernels.quantizing(rp),
        int(n),
        float(dt),
        int(substeps),
        np.ascontiguousarray(d, dtype=np.float64),
        _EMPTY1,
        np.uint64(seed),
        -1.0 if u_max is None else float(u_max),
        -1.0 if track_limit is None else float(track_limit),
        float(fall_angle),
        np.zeros(3),
        int(record_every),
        xs,
        us,
        ucs,
        ys,
        _EMPTY1,
    )
    code, k_last = run_one(*args)
    k_last = int(k_last)
    m = k_last // record_every + 1 + (k_last % record_every != 0)
    return xs[:m], us[:m], ucs[:m], int(code), k_last, (ys[:m] if ys.shape[0] else None)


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
    count, laws, kinds, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, bands, dec, xs, us, summ,
    chunksize: int = 4, lanes: int = LANES, queue: int | None = None, Fs=None, rps=None, fallback=None,
    fall_angle: float = FALL_ANGLE,
):  # fmt: skip
    """Low-level parallel batch (validated, C-contiguous inputs; see :func:`dipc.simulate_batch`).

    ``laws``: the batch's laws, pairs ``(law, length)`` of a :class:`dipc.Law` and the length of its
    parameter vector; ``kinds`` ((R,) int): each run's index into them; ``cps`` ((R, L)): each run's
    parameter vector, zero-padded to ``L`` (:func:`dipc.sim.stack_controllers`).
    The runs of each law go through that law's engine.  Summaries only (``xs`` and ``us`` without
    samples) and ``lanes >= 2``: the ideal runs go in queues of ``queue`` runs (default: a quarter
    of the runs per thread, between ``lanes`` and ``64 lanes``) through ``lanes`` lanes in lock step
    (:func:`dipc.engine.lanes.lanes_queue`, SIMD across runs), one queue per thread at a time.
    Every other run is :func:`dipc.engine.single.run_one`, ``chunksize`` runs handed to a thread at a
    time.  Both give the same summaries bit for bit.  ``Fs``: the plants' friction ``(R, 6)`` or
    ``None``; ``rps``: the packed realism ``(R, RL_LEN)`` or ``None``.  A law that numba cannot
    compile goes to ``fallback(law, count, per_run, n, dt, substeps, judge, dec, xs, us, summ, Fs, rps)``
    (the numpy loop, :func:`dipc.sim.batch_numpy.numpy_runs`); without one, :class:`LawCompileError`.
    ``fall_angle``: every run's fall check [rad] (:func:`dipc.tasks.fall_angle`; ``inf``: none);
    ``judge = (fall_angle, bands)`` is how the loops below get both.
    """
    kinds = np.asarray(kinds, dtype=np.int64)
    groups = [np.arange(count)] if len(laws) == 1 else [np.flatnonzero(np.broadcast_to(kinds, (count,)) == i)
                                                       for i in range(len(laws))]  # fmt: skip
    per_run = (cps, x0s, Ps, ds, dps, seeds, u_maxs, track_limits)
    judge = (float(fall_angle), bands)  # how a run is judged: its fall check, its settling bands
    for (law, plen), idx in zip(laws, groups):
        if idx.size == 0:
            continue
        whole = idx.size == count
        part = per_run if whole else tuple(_take(a, idx) for a in per_run)
        try:
            eng = for_law(law, int(plen))
        except LawCompileError:
            if fallback is None:
                raise
            eng = None
        cp = np.ascontiguousarray(part[0][:, :plen])
        part = (cp,) + part[1:]
        sub = [summ, xs, us] if whole else [np.empty((idx.size, summ.shape[1])), _take(xs, idx), _take(us, idx)]
        fr = Fs if whole or Fs is None else _take(Fs, idx)
        rr = rps if whole or rps is None else _take(rps, idx)
        if eng is None:
            fallback(law, idx.size, part, n, dt, substeps, judge, dec, *sub[1:], sub[0], fr, rr)
        else:
            _by_realism(eng, idx.size, part, n, dt, substeps, judge, dec, *sub, chunksize, lanes, queue, fr, rr)
        if not whole:
            summ[idx] = sub[0]
            if xs.shape[1]:
                xs[idx] = sub[1]
                us[idx] = sub[2]
    return count


def _by_realism(eng, count, per_run, n, dt, substeps, judge, dec, summ, xs, us, chunksize, lanes, queue, Fs, rps):
    """The runs of one law: the ideal ones in lanes (summaries only), the others one by one."""
    if lanes < 2 or xs.shape[1] != 0 or us.shape[1] != 0 or not eng.lanes_ok:
        return _one_by_one(eng, count, per_run, n, dt, substeps, judge, dec, xs, us, summ, chunksize, Fs, rps)
    real = realistic_runs(count, Fs, rps)
    for mask, lane in ((~real, True), (real, False)):
        idx = np.flatnonzero(mask)
        if idx.size == 0:
            continue
        whole = idx.size == count
        part = per_run if whole else tuple(_take(a, idx) for a in per_run)
        sub = summ if whole else np.empty((idx.size, summ.shape[1]))
        if lane:
            _lanes(eng, idx.size, part, n, dt, substeps, judge, sub, lanes, queue)
        else:
            fr = None if Fs is None else _take(Fs, idx)
            fr = None if fr is None or not np.any(fr) else fr
            rr = None if rps is None else _take(rps, idx)
            _one_by_one(eng, idx.size, part, n, dt, substeps, judge, dec, xs, us, sub, chunksize, fr, rr)
        if not whole:
            summ[idx] = sub
    return count


def _lanes(eng, count, per_run, n, dt, substeps, judge, summ, lanes, queue):
    """The ideal runs in lock-step lanes (:func:`dipc.engine.lanes.batch_lanes`)."""
    cps, x0s, Ps, ds, dps, seeds, u_maxs, track_limits = per_run
    if queue is None:
        queue = max(lanes, min(64 * lanes, -(-count // (4 * numba.get_num_threads()))))
    args = (count, int(lanes), int(queue), cps, x0s, Ps, n, dt, substeps)
    fall, bands = judge
    args = args + (ds, dps, seeds, u_maxs, track_limits, fall, bands, summ)
    return _with_chunksize(1, eng.lanes.batch_lanes, args)


def _one_by_one(eng, count, per_run, n, dt, substeps, judge, dec, xs, us, summ, chunksize, Fs, rps):
    """Each run by :func:`dipc.engine.single.run_one` (:func:`dipc.engine.driver.batch_runs`)."""
    cps, x0s, Ps, ds, dps, seeds, u_maxs, track_limits = per_run
    args = (count, cps, x0s, Ps, Fs, rps, kernels.quantizing(rps), n, dt, substeps, ds, dps, seeds)
    fall, bands = judge
    args = args + (u_maxs, track_limits, fall, bands, dec, xs, us, summ)
    return _with_chunksize(chunksize, eng.driver.batch_runs, args)


def law_cost(controller, states, reps: int = 1_000_000) -> float:
    """Seconds per compiled evaluation of ``controller``'s law (one timed loop of ``reps`` calls
    cycling through ``states``, shape (m, 6); includes ~1 ns of loop overhead)."""
    law, cp = controller_spec(controller)
    loop = for_law(law, cp.size).cost.law_loop
    states = np.ascontiguousarray(states, dtype=np.float64)
    compile_inlined(loop, (cp, states, 10))
    loop(cp, states, 10)
    t0 = time.perf_counter()
    loop(cp, states, int(reps))
    return (time.perf_counter() - t0) / int(reps)
