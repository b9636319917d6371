"""Many closed-loop runs at once on the compiled engine, in parallel over the cores.

:func:`simulate_batch` runs ``N`` trajectories that may differ in initial state, plant
parameters, controller (gains, design model, even kind), disturbance and saturation; each run has
exactly the semantics of :func:`dipc.simulate` (zero-order hold, RK4, failure as data) and the same
numbers as ``dipc.simulate(..., backend="compiled")`` (the same compiled function runs both).

Every run is summarised on the fly -- status, failure time, final state and every metric of
``docs/metrics.md`` (as :func:`dipc.analysis.metrics.run_metrics` with the default signals) --
so memory is ``O(N)`` for any horizon.  Full trajectories are kept only with
``summaries_only=False`` (optionally every ``decimate``-th sample).

The forms of each per-run argument are listed in :mod:`dipc.batch_inputs`.  Disturbances:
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
>>> from dipc.batch import simulate_batch
>>> x0s = np.zeros((3, 6)); x0s[:, 2] = [0.1, 0.2, 0.3]
>>> res = simulate_batch(dipc.DBSMC(), x0s, t_final=1.0)
>>> res.status.tolist()
['ok', 'ok', 'ok']
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import engine, kernels
from .batch_inputs import (
    KernelDisturbance,
    PackedControllers,
    controllers_arrays,
    derive_seeds,
    disturbance_arrays,
    limits_array,
    per_run,
    plants_array,
    realisms_array,
    seeds_array,
    stack_controllers,
)
from .runargs import check_count, check_horizon, check_seed, check_storage
from .tables import DEFAULT_BANDS, SIGNALS, STATE_NAMES, STATUS_NAMES, Status

__all__ = [
    "simulate_batch",
    "BatchResult",
    "KernelDisturbance",
    "PackedControllers",
    "derive_seeds",
    "stack_controllers",
    "STATUS_NAMES",
]


@dataclass(frozen=True)
class BatchResult:
    """Outcome of :func:`simulate_batch` (``N`` runs).

    Attributes
    ----------
    code : ndarray of int8, (N,)
        The :class:`dipc.tables.Status` of each run: 0 ok, 1 a pendulum fell beyond pi/2, 2 the
        cart left the track, 3 diverged.  ``status`` and ``reason`` give the labels.
    k_last : ndarray of int64, (N,)
        Index of the last sample (``n`` for a completed run, else the failing sample).
    t_fail : ndarray, (N,)
        Time of the failing sample; NaN for completed runs (the array form of
        ``SimResult.t_fail = None``; :meth:`summary` gives ``None``).
    x_final : ndarray, (N, 6)
        State at ``k_last``.
    metrics : dict of name -> ndarray (N,)
        :func:`dipc.tables.metric_names` (``nmae_x0``, ..., ``chattering``); a run that never
        settles has ``settling_* = NaN`` (the array form of ``None`` in ``run_metrics``;
        :meth:`summary` gives ``None``).
    t, x, u : ndarray or None
        With ``summaries_only=False``: sample times ``(m,)``, states ``(N, m, 6)`` and applied
        force ``(N, m)`` at every ``decimate``-th sample; NaN after a run's failure.
    seeds : ndarray of uint64 or None
        Per-run noise seeds.
    settings : dict
        ``t_final, dt, substeps, n, decimate, u_max, track_limit, bands, threads, runs, lanes``.
    """

    code: NDArray[np.int8]
    k_last: NDArray[np.int64]
    t_fail: NDArray[np.float64]
    x_final: NDArray[np.float64]
    metrics: dict[str, NDArray[np.float64]]
    t: NDArray[np.float64] | None
    x: NDArray[np.float64] | None
    u: NDArray[np.float64] | None
    seeds: NDArray[np.uint64] | None
    settings: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.code.shape[0])

    @property
    def status(self) -> NDArray[np.str_]:
        """``"ok"``, ``"fell"`` or ``"diverged"`` per run (``SimResult.status``)."""
        return np.asarray(STATUS_NAMES)[self.code]

    @property
    def status_names(self) -> NDArray[np.str_]:
        """The same as :attr:`status` (its name in earlier releases)."""
        return self.status

    @property
    def reason(self) -> NDArray[np.str_]:
        """``"completed"``, ``"pendulum_fell"``, ``"left_track"`` or ``"diverged"`` per run (``SimResult.reason``)."""
        return np.asarray([s.reason for s in Status])[self.code]

    @property
    def success(self) -> NDArray[np.bool_]:
        return self.code == 0

    def summary(self, i: int) -> dict[str, Any]:
        """Run ``i`` as a dict: status, reason, t_fail (None if ok), final state and metrics
        (``settling`` NaN -> None, as ``run_metrics``)."""
        code = Status(int(self.code[i]))
        out: dict[str, Any] = {
            "status": code.label,
            "reason": code.reason,
            "t_fail": None if self.code[i] == 0 else float(self.t_fail[i]),
            "x_final": self.x_final[i].tolist(),
        }
        for name, arr in self.metrics.items():
            v = float(arr[i])
            out[name] = None if (name.startswith("settling") and math.isnan(v)) else v
        return out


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
    seed: int | None = None,
    seeds=None,
    n_runs: int | None = None,
    summaries_only: bool = True,
    decimate: int = 1,
    bands: Sequence[float] | None = None,
    progress: bool | Callable[[int, int], None] = False,
    chunk: int | None = None,
    lanes: int | None = None,
    realism=None,
) -> BatchResult:
    """Run ``N`` closed loops on the compiled engine, in parallel.

    Every per-run argument is either shared (one value) or has one row per run; ``N`` is the
    common number of rows (or ``n_runs`` when everything is shared).

    Parameters
    ----------
    controllers : dipc controller, sequence of N of them, or PackedControllers(kinds, packed)
        ``None`` is no control.  A sequence may mix kinds; :class:`PackedControllers` (or a plain
        ``(kinds, packed)`` tuple of arrays) takes a kind (or ``(N,)`` kinds) and a packed vector
        ``(L,)`` or ``(N, L)`` (``Controller.packed()`` layouts, ``L`` at least each law's
        length), for gain sweeps without building objects.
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
    seed : int, optional
        Base seed of the per-run noise seeds (:func:`derive_seeds`); required when any
        ``KernelDisturbance`` has ``noise_std > 0`` unless ``seeds`` is given.  The same meaning
        as in :func:`dipc.simulate`: run 0 of a batch and ``dipc.simulate(..., seed=seed)`` get the
        same noise.
    seeds : array of N (or 1) uint64, optional
        Explicit per-run seeds.
    n_runs : int, optional
        N when every input is shared (N identical runs, e.g. for benchmarks); otherwise it must
        equal the inputs' N.
    summaries_only : bool
        True (default): no trajectories, ``O(N)`` memory.  False: also ``t, x, u``; refused above
        :data:`dipc.runargs.MAX_STORED_FLOATS` stored floats (the message says how much it needs).
    decimate : int
        Keep every ``decimate``-th sample of the trajectories (``n`` must be a multiple).
    bands : 3 floats, optional
        Settling bands of x0, phi1, phi2 (default :data:`dipc.tables.DEFAULT_BANDS`).
    progress : bool or callable ``(done, total)``
        A progress bar on stderr (True) or a callback, updated per chunk of runs.
    chunk : int, optional
        Runs per call into the parallel kernel, and per progress update (default: about 1/100 of N,
        at least 1024).
    lanes : int, optional
        Summaries only: runs advanced together in lock step, so that the step vectorises across
        runs; a lane whose run ends takes the next run (default :data:`dipc.engine.LANES` = 16);
        1 runs each trajectory on its own (the single-run engine).  The summaries are the same bit for bit; trajectories
        (``summaries_only=False``) always run one by one.  Runs with friction or realism go through
        the lanes of :mod:`dipc.engine.lanes_real`.
    realism : Realism or sequence of N of them, optional
        Actuator lag, delay, sensor noise, quantisation and velocity estimation of each run
        (:class:`dipc.Realism`; shared or per run), exactly as in :func:`dipc.simulate`: run ``i``
        equals ``dipc.simulate(..., realism=..., seed=seeds[i])``.  The metrics use the true state.

    Returns
    -------
    BatchResult

    Raises
    ------
    ValueError
        On bad arguments (the message names the argument).
    """
    n = check_horizon(t_final, dt)
    substeps = check_count("substeps", substeps)
    decimate = check_count("decimate", decimate)
    if n % decimate:
        raise ValueError(f"decimate ({decimate}) must divide the number of control periods ({n})")
    lanes = engine.LANES if lanes is None else check_count("lanes", lanes)
    runs = _runs(
        controllers, x0s, params, disturbance, u_max, track_limit, seed, seeds, n_runs, n, realism, dt, substeps
    )
    runs.bands = _bands(bands)
    summ, xs, us = _allocate(runs.N, n, decimate, summaries_only)
    chunk = max(1024, -(-runs.N // 100)) if chunk is None else check_count("chunk", chunk)
    _run_chunks(runs, n, dt, substeps, decimate, summ, xs, us, chunk, lanes, progress)
    return _collect(runs, summ, xs, us, n, dt, substeps, decimate, u_max, track_limit, lanes, summaries_only)


@dataclass
class _Runs:
    """The checked per-run inputs (each with 1 row when shared, else N) and N."""

    kinds: NDArray[np.int64]
    cps: NDArray[np.float64]
    x0: NDArray[np.float64]
    P: NDArray[np.float64]
    ds: NDArray[np.float64]
    dps: NDArray[np.float64]
    u_maxs: NDArray[np.float64]
    track_limits: NDArray[np.float64]
    seeds: NDArray[np.uint64]
    N: int
    seeded: bool
    Fs: NDArray[np.float64] | None = None
    rps: NDArray[np.float64] | None = None
    realism_record: Any = None
    bands: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))


def _runs(controllers, x0s, params, disturbance, u_max, track_limit, seed, seeds, n_runs, n, realism, dt, substeps):
    """Step 1: every per-run argument in its array form, and the common number of runs N."""
    kinds, cps = controllers_arrays(controllers)
    x0 = per_run(x0s, "x0s", (len(STATE_NAMES),))
    P, Fs = plants_array(params)
    rps, realism_record = realisms_array(realism, float(dt), int(substeps), n)
    ds, dps = disturbance_arrays(disturbance, n)
    u_maxs = limits_array(u_max, "u_max")
    track_limits = limits_array(track_limit, "track_limit")
    seed = check_seed(seed)
    seeds_a = None if seeds is None else seeds_array(seeds)
    rows = {
        "controllers": kinds.shape[0],
        "controllers (packed)": cps.shape[0],
        "x0s": x0.shape[0],
        "params": P.shape[0],
        "realism": 1 if rps is None else rps.shape[0],
        "disturbance": max(ds.shape[0], dps.shape[0]),
        "u_max": u_maxs.shape[0],
        "track_limit": track_limits.shape[0],
    }
    if seeds_a is not None:
        rows["seeds"] = seeds_a.shape[0]
    N = _common_n(rows, n_runs)
    if seeds_a is None:
        noisy = bool(np.any(dps[:, engine.DIST_FIELDS.index("noise_std")] != 0.0)) if dps.shape[1] else False
        sl_noise = slice(kernels.RL_NOISE, kernels.RL_NOISE + 6)
        noisy = noisy or (rps is not None and bool(np.any(rps[:, sl_noise] != 0.0)))
        if seed is not None:
            seeds_a = derive_seeds(seed, N)
        elif noisy:
            raise ValueError("seed (or seeds) is required for a disturbance or realism with noise_std > 0")
        else:
            seeds_a = np.zeros(1, dtype=np.uint64)
    if seeds_a.shape[0] not in (1, N):
        raise ValueError(f"seeds must have N = {N} entries, got {seeds_a.shape[0]}")
    seeded = seed is not None or seeds is not None
    return _Runs(kinds, cps, x0, P, ds, dps, u_maxs, track_limits, seeds_a, N, seeded, Fs, rps, realism_record)


def _common_n(rows: dict[str, int], n_runs) -> int:
    """N: the one row count other than 1 of the inputs (or ``n_runs`` when every input is shared)."""
    sizes = {v for v in rows.values() if v != 1}
    if len(sizes) > 1:
        raise ValueError("per-run inputs disagree on N: " + ", ".join(f"{k}={v}" for k, v in rows.items() if v != 1))
    N = sizes.pop() if sizes else 1
    if n_runs is not None:
        n_runs = check_count("n_runs", n_runs)
        if N not in (1, n_runs):
            raise ValueError(f"n_runs ({n_runs}) disagrees with the inputs' N ({N})")
        N = n_runs
    return N


def _bands(bands) -> NDArray[np.float64]:
    if bands is None:
        return np.array([DEFAULT_BANDS[s] for s in SIGNALS])
    try:
        a = np.asarray(bands, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        a = np.array([np.nan])
    if a.size != len(SIGNALS) or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"bands must be {len(SIGNALS)} non-negative finite numbers {SIGNALS}, got {bands!r}")
    return a


def _allocate(N: int, n: int, decimate: int, summaries_only: bool):
    """Step 2: the summary rows and (unless ``summaries_only``) the trajectories, bounded."""
    m = n // decimate + 1
    if not summaries_only:
        check_storage(
            float(N) * m * (len(STATE_NAMES) + 1),
            "use summaries_only=True (per-run summaries at any horizon), a larger decimate, or fewer runs",
        )
    check_storage(float(N) * engine.NSUMMARY, "run fewer runs per call")
    summ = np.empty((N, engine.NSUMMARY))
    if summaries_only:
        return summ, np.empty((1, 0, 6)), np.empty((1, 0))
    return summ, np.empty((N, m, 6)), np.empty((N, m))


def _run_chunks(runs: _Runs, n, dt, substeps, decimate, summ, xs, us, chunk, lanes, progress) -> None:
    """Step 3: the runs in chunks of ``chunk`` through the parallel kernel, with progress."""
    callback, bar = None, None
    if callable(progress):
        callback = progress
    elif progress:
        from tqdm import tqdm

        bar = tqdm(total=runs.N, desc="batch", unit="run", file=sys.stderr, leave=False, dynamic_ncols=True)

    def sl(a, lo, hi):
        return a if a.shape[0] == 1 else a[lo:hi]

    r = runs
    try:
        for lo in range(0, r.N, chunk):
            hi = min(r.N, lo + chunk)
            engine.run_batch(
                hi - lo,
                sl(r.kinds, lo, hi),
                sl(r.cps, lo, hi),
                sl(r.x0, lo, hi),
                sl(r.P, lo, hi),
                n,
                float(dt),
                int(substeps),
                sl(r.ds, lo, hi),
                sl(r.dps, lo, hi),
                sl(r.seeds, lo, hi),
                sl(r.u_maxs, lo, hi),
                sl(r.track_limits, lo, hi),
                r.bands,
                int(decimate),
                sl(xs, lo, hi),
                sl(us, lo, hi),
                summ[lo:hi],
                lanes=int(lanes),
                Fs=None if r.Fs is None else sl(r.Fs, lo, hi),
                rps=None if r.rps is None else sl(r.rps, lo, hi),
            )
            if bar is not None:
                bar.update(hi - lo)
            if callback is not None:
                callback(hi, r.N)
    finally:
        if bar is not None:
            bar.close()


def _collect(runs: _Runs, summ, xs, us, n, dt, substeps, decimate, u_max, track_limit, lanes, summaries_only):
    """Step 4: the summary rows as a :class:`BatchResult`."""
    code = summ[:, 0].astype(np.int8)
    k_last = summ[:, 1].astype(np.int64)
    t_fail = np.where(code == 0, np.nan, k_last * dt)
    metrics = {name: summ[:, engine.METRIC0 + i].copy() for i, name in enumerate(engine.metric_names())}
    settings = {
        "t_final": float(n * dt),
        "dt": float(dt),
        "substeps": int(substeps),
        "n": n,
        "decimate": int(decimate),
        "u_max": u_max if u_max is None or np.ndim(u_max) == 0 else "per-run",
        "track_limit": track_limit if track_limit is None or np.ndim(track_limit) == 0 else "per-run",
        "bands": runs.bands.tolist(),
        "threads": _threads(),
        "runs": runs.N,
        "lanes": int(lanes) if summaries_only else 1,
        "backend": "compiled",
    }
    if runs.realism_record is not None:
        settings["realism"] = runs.realism_record
    m = n // decimate + 1
    x0 = engine.X_FINAL0
    return BatchResult(
        code=code,
        k_last=k_last,
        t_fail=t_fail,
        x_final=summ[:, x0 : x0 + len(STATE_NAMES)].copy(),
        metrics=metrics,
        t=None if summaries_only else (np.arange(m) * decimate) * dt,
        x=None if summaries_only else xs,
        u=None if summaries_only else us,
        seeds=runs.seeds if runs.seeded else None,
        settings=settings,
    )


def _threads() -> int:
    import numba

    return int(numba.get_num_threads())
