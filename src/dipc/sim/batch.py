"""Many closed-loop runs at once on the compiled engine, in parallel over the cores.

:func:`simulate_batch` runs ``N`` trajectories that may differ in initial state, plant
parameters, controller (gains, design model, even kind), disturbance and saturation; each run has
exactly the semantics of :func:`dipc.simulate` (zero-order hold, RK4, failure as data) and the same
numbers as ``dipc.simulate(..., backend="compiled")`` (the same compiled function runs both).

Every run is summarised on the fly -- status, failure time, final state and every metric of
``docs/metrics.md`` (as :func:`dipc.analysis.metrics.run_metrics` with the default signals) --
so memory is ``O(N)`` for any horizon.  Full trajectories are kept only with
``summaries_only=False`` (optionally every ``record_every``-th sample).

The forms of each per-run argument are listed in :mod:`dipc.sim.batch_inputs`.  Disturbances:
``None``; one array of ``n = round(t_final/dt)`` samples shared by all runs; an ``(N, n)`` array
(small ``N``); or in-kernel profiles (:class:`KernelDisturbance`: the ``sinusoid``, ``bias`` and
``pulse`` of :mod:`dipc.disturbances` and seeded white Gaussian noise), one for all runs or one
per run, generated inside the kernel (``O(1)`` memory per run).  The noise
of run ``i`` depends only on its 64-bit seed ``seeds[i]`` and the sample index (a counter-based
generator, see :mod:`dipc.engine.noise`), never on threads; with ``seed=S`` the per-run seeds are
``numpy.random.SeedSequence(S).generate_state(N, numpy.uint64)``.

Example
-------
>>> import numpy as np, dipc
>>> from dipc.sim import simulate_batch
>>> x0s = np.zeros((3, 6)); x0s[:, 2] = [0.1, 0.2, 0.3]
>>> res = simulate_batch(dipc.DBSMC(), x0s, t_final=1.0)
>>> res.status.tolist()
['ok', 'ok', 'ok']
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Callable, Sequence

import numpy as np

from .. import engine
from ..deprecation import renamed_keywords
from ..tables import STATE_NAMES, STATUS_NAMES
from ..tasks import DEFAULT_TASK, check_task, fall_angle
from .arguments import Note, check_count, check_horizon, check_storage
from .batch_inputs import KernelDisturbance, PackedControllers, derive_seeds, stack_controllers
from .batch_numpy import numpy_runs
from .batch_result import BatchResult, collect
from .batch_runs import BatchRuns, check_bands, gather_runs

__all__ = [
    "simulate_batch",
    "BatchResult",
    "KernelDisturbance",
    "PackedControllers",
    "derive_seeds",
    "stack_controllers",
    "STATUS_NAMES",
]


@renamed_keywords(decimate="record_every", chunk="chunk_size")
def simulate_batch(
    controllers,
    x0s,
    *,
    params=None,
    t_final: float = 10.0,
    dt: float = 1e-3,
    substeps: int = 1,
    disturbance=None,
    u_max=None,
    track_limit=None,
    task: str = DEFAULT_TASK,
    seed: int | None = None,
    seeds=None,
    n_runs: int | None = None,
    summaries_only: bool = True,
    record_every: int = 1,
    bands: Sequence[float] | None = None,
    progress: bool | Callable[[int, int], None] = False,
    chunk_size: int | None = None,
    lanes: int | None = None,
    realism=None,
) -> BatchResult:
    """Run ``N`` closed loops on the compiled engine, in parallel.

    Every per-run argument is either shared (one value) or has one row per run; ``N`` is the
    common number of rows (or ``n_runs`` when everything is shared).

    Parameters
    ----------
    controllers : controller, Law, sequence of N of them, or PackedControllers(laws, packed, kinds)
        dipc's own controllers, a user's :class:`~dipc.Law` (its defaults) or
        :class:`~dipc.LawController`; ``None`` is no control.  A sequence may mix laws (each group
        runs through its law's compiled engine); :class:`PackedControllers` takes a law (or a
        tuple of laws with ``kinds``, each run's index) and parameter vectors ``(L,)`` or
        ``(N, L)`` (``controller.packed()`` layouts), for gain sweeps without building objects.
    x0s : array_like, (6,) or (N, 6)
        Initial states (paper order).
    params : DIPCParams, sequence of N, or array (10,) / (N, 10) of ``DIPCParams.as_array()``
        Plants (default Table 1).  Each controller keeps its own design model.
    t_final, dt, substeps :
        As :func:`dipc.simulate`.
    disturbance : None, array (n,) or (N, n), KernelDisturbance, or a sequence of N of them
        Additive actuator force (see the module docstring).
    u_max, track_limit : None, float or (N,) array
        As :func:`dipc.simulate`.
    task : {"balance", "swingup"}
        As :func:`dipc.simulate`, for every run of the batch (``settings["task"]``).
    seed : int, optional
        Base seed of the per-run noise seeds (:func:`derive_seeds`); required when any run has
        noise (a ``KernelDisturbance`` or a ``realism`` with ``noise_std > 0``) unless ``seeds`` is
        given, the rule of :func:`dipc.simulate` (``ValueError`` naming ``seed``).  The same meaning
        as in :func:`dipc.simulate`: run 0 of a batch and ``dipc.simulate(..., seed=seed)`` get the
        same noise.
    seeds : array of N (or 1) uint64, optional
        Explicit per-run seeds.
    n_runs : int, optional
        N when every input is shared (N identical runs, e.g. for benchmarks); otherwise it must
        equal the inputs' N.
    summaries_only : bool
        True (default): no trajectories, ``O(N)`` memory.  False: also ``t, x, u``; refused above
        :data:`dipc.sim.arguments.MAX_STORED_FLOATS` stored floats (the message says how much it needs).
    record_every : int
        Keep every ``record_every``-th sample of the trajectories (``n`` must be a multiple; the
        name of :func:`dipc.simulate`'s argument).  ``decimate=`` is its deprecated name (one
        release, with a ``DeprecationWarning``).
    bands : 3 floats, optional
        Settling bands of x0, phi1, phi2 (default :data:`dipc.tables.DEFAULT_BANDS`).
    progress : bool or callable ``(done, total)``
        A progress bar on stderr (True) or a callback, updated per chunk of runs.
    chunk_size : int, optional
        Runs per call into the parallel kernel, and per progress update (default: about 1/100 of N,
        at least 1024; the name of the sweeps' argument).  ``chunk=`` is its deprecated name.
    lanes : int, optional
        Summaries only: runs advanced together in lock step, so that the step vectorises across
        runs; a lane whose run ends takes the next run (default :data:`dipc.engine.LANES` = 16);
        1 runs each trajectory on its own (the single-run engine).  The summaries are the same bit for bit; trajectories
        (``summaries_only=False``) always run one by one, and so do runs with friction or realism
        (their branches do not vectorise; a batch that mixes them with ideal runs is split).
    realism : Realism or sequence of N of them, optional
        Actuator lag, delay, sensor noise, quantisation and velocity estimation of each run
        (:class:`dipc.Realism`; shared or per run), exactly as in :func:`dipc.simulate`: run ``i``
        equals ``dipc.simulate(..., realism=..., seed=seeds[i])``.  The metrics use the true state.

    Returns
    -------
    BatchResult
        The conventions of a run's result (``docs/run-results.md``): a failure is data, per run.

    Raises
    ------
    ValueError
        On bad arguments (the message names the argument).
    """
    n = check_horizon(t_final, dt)
    substeps = check_count("substeps", substeps)
    decimate = check_count("record_every", record_every)
    if n % decimate:
        raise ValueError(f"record_every ({decimate}) must divide the number of control periods ({n})")
    lanes = engine.LANES if lanes is None else check_count("lanes", lanes)
    runs = gather_runs(
        controllers, x0s, params, disturbance, u_max, track_limit, seed, seeds, n_runs, n, realism, dt, substeps
    )
    runs.bands = check_bands(bands)
    runs.task = check_task(task)
    summ, xs, us = _allocate(runs.N, n, decimate, summaries_only)
    chunk = max(1024, -(-runs.N // 100)) if chunk_size is None else check_count("chunk_size", chunk_size)
    _run_chunks(runs, n, dt, substeps, decimate, summ, xs, us, chunk, lanes, progress)
    return collect(runs, summ, xs, us, n, dt, substeps, decimate, u_max, track_limit, lanes, summaries_only)


def _allocate(N: int, n: int, decimate: int, summaries_only: bool):
    """Step 2: the summary rows and (unless ``summaries_only``) the trajectories, bounded."""
    m = n // decimate + 1
    if not summaries_only:
        check_storage(
            float(N) * m * (len(STATE_NAMES) + 1),
            "use summaries_only=True (per-run summaries at any horizon), a larger record_every, or fewer runs",
        )
    check_storage(float(N) * engine.NSUMMARY, "run fewer runs per call")
    summ = np.empty((N, engine.NSUMMARY))
    if summaries_only:
        return summ, np.empty((1, 0, 6)), np.empty((1, 0))
    return summ, np.empty((N, m, 6)), np.empty((N, m))


def _run_chunks(runs: BatchRuns, n, dt, substeps, decimate, summ, xs, us, chunk, lanes, progress) -> None:
    """Step 3: the runs in chunks of ``chunk`` through the parallel kernel, with progress."""
    r, fallback = runs, _numpy_fallback()
    callback, bar = _progress(progress, r.N)
    try:
        for lo in range(0, r.N, chunk):
            hi = min(r.N, lo + chunk)
            engine.run_batch(
                hi - lo, r.laws, _rows(r.kinds, lo, hi), _rows(r.cps, lo, hi), _rows(r.x0, lo, hi),
                _rows(r.P, lo, hi), n, float(dt), int(substeps), _rows(r.ds, lo, hi), _rows(r.dps, lo, hi),
                _rows(r.seeds, lo, hi), _rows(r.u_maxs, lo, hi), _rows(r.track_limits, lo, hi), r.bands,
                int(decimate), _rows(xs, lo, hi), _rows(us, lo, hi), summ[lo:hi], lanes=int(lanes),
                Fs=None if r.Fs is None else _rows(r.Fs, lo, hi), rps=None if r.rps is None else _rows(r.rps, lo, hi),
                fallback=fallback, fall_angle=fall_angle(r.task),
            )  # fmt: skip
            if bar is not None:
                bar.update(hi - lo)
            if callback is not None:
                callback(hi, r.N)
    finally:
        if bar is not None:
            bar.close()


def _rows(a, lo: int, hi: int):
    """Rows ``lo:hi`` of a per-run input, or its one row when it is shared."""
    return a if a.shape[0] == 1 else a[lo:hi]


def _progress(progress, total: int):
    """``(callback, bar)``: the callback ``(done, total)`` that ``progress`` is, or a progress bar on
    stderr (``progress=True``), or neither."""
    if callable(progress):
        return progress, None
    if not progress:
        return None, None
    from tqdm import tqdm

    return None, tqdm(total=total, desc="batch", unit="run", file=sys.stderr, leave=False, dynamic_ncols=True)


def _numpy_fallback():
    """The engine's ``fallback`` for a law numba cannot compile: the numpy loop, with one note per
    law (none for a Python callable)."""
    noted: set = set()

    def fallback(law, *args):
        if law.jit and law.key not in noted:
            noted.add(law.key)
            why = engine.for_law_failure(law)
            warnings.warn(
                f"law {law.name!r} does not compile with numba ({why}); its runs go through the numpy loop, "
                "hundreds of times slower per step (dipc bench: the rows numpy and compiled)",
                Note,
                stacklevel=4,  # fallback, engine.run_batch, _run_chunks, simulate_batch
            )
        return numpy_runs(law, *args)

    return fallback
