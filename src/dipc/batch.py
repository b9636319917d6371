"""Many closed-loop runs at once on the compiled engine, in parallel over the cores.

:func:`simulate_batch` runs ``N`` trajectories that may differ in initial state, plant
parameters, controller (gains, design model, even kind), disturbance and saturation; each run has
exactly the semantics of :func:`dipc.simulate` (zero-order hold, RK4, failure as data) and the same
numbers as ``dipc.simulate(..., method="compiled")`` (the same compiled function runs both).

Every run is summarised on the fly -- status, failure time, final state and every metric of
``docs/metrics.md`` (as :func:`dipc.analysis.metrics.run_metrics` with the default signals) --
so memory is ``O(N)`` for any horizon.  Full trajectories are kept only with
``summaries_only=False`` (optionally every ``decimate``-th sample).

Disturbances: ``None``; one array of ``n = round(t_final/dt)`` samples shared by all runs; an
``(N, n)`` array (small ``N``); or in-kernel profiles (:class:`KernelDisturbance`: the
``sinusoid``, ``bias`` and ``pulse`` of :mod:`dipc.disturbances` and seeded white Gaussian noise),
one for all runs or one per run, generated inside the kernel (``O(1)`` memory per run).  The noise
of run ``i`` depends only on its 64-bit seed ``seeds[i]`` and the sample index (a counter-based
generator, see :mod:`dipc.engine`), never on threads; with ``seed=S`` the per-run seeds are
``numpy.random.SeedSequence(S).generate_state(N, numpy.uint64)``.

Example
-------
>>> import numpy as np, dipc
>>> from dipc.batch import simulate_batch
>>> x0s = np.zeros((3, 6)); x0s[:, 2] = [0.1, 0.2, 0.3]
>>> res = simulate_batch(dipc.DBSMC(), x0s, t_final=1.0)
>>> res.status_names.tolist()
['ok', 'ok', 'ok']
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import engine, kernels
from .controllers.base import ControllerBase
from .params import DIPCParams, check_finite, check_positive
from .realism import Realism
from .simulate import _check_settings

__all__ = ["simulate_batch", "BatchResult", "KernelDisturbance", "derive_seeds", "stack_controllers", "STATUS_NAMES"]

#: Status code -> name (1: a pendulum fell, 2: the cart left the track; both are "fell").
STATUS_NAMES = ("ok", "fell", "fell", "diverged")


@dataclass(frozen=True)
class KernelDisturbance:
    """A disturbance generated inside the kernel: the sum of the enabled terms [N].

    ``sin_amp sin(2 pi sin_freq t + sin_phase)`` (``disturbances.sinusoid``), ``bias`` from
    ``bias_t_on`` (``disturbances.bias``), ``pulse_height`` over ``[pulse_t_on, pulse_t_on +
    pulse_width)`` (``disturbances.pulse``) and white Gaussian noise of std ``noise_std``
    (seeded per run).  A zero amplitude disables a term.
    """

    sin_amp: float = 0.0
    sin_freq: float = 0.0
    sin_phase: float = 0.0
    bias: float = 0.0
    bias_t_on: float = 0.0
    pulse_height: float = 0.0
    pulse_t_on: float = 0.0
    pulse_width: float = 0.0
    noise_std: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            name = f"KernelDisturbance.{f.name}"
            v = getattr(self, f.name)
            if f.name in ("noise_std", "pulse_width"):
                object.__setattr__(self, f.name, check_positive(name, v, allow_zero=True))
            else:
                object.__setattr__(self, f.name, check_finite(name, v))

    @classmethod
    def from_profile(cls, name: str, **params) -> KernelDisturbance:
        """The in-kernel form of a :mod:`dipc.disturbances` profile (its defaults included).

        ``noise`` there is filtered and rescaled over the whole run, which cannot be generated
        sample by sample: use ``KernelDisturbance(noise_std=...)`` (white) or pass the arrays.
        """
        from .disturbances import DEFAULTS

        if name == "noise":
            raise ValueError(
                "disturbance 'noise' (filtered, rescaled) cannot be generated in the kernel; "
                "use KernelDisturbance(noise_std=...) for white noise or pass precomputed arrays"
            )
        if name not in DEFAULTS:
            raise ValueError(f"unknown disturbance {name!r}; choose from sinusoid, bias, pulse")
        p = {**DEFAULTS[name], **params}
        try:
            if name == "sinusoid":
                return cls(
                    sin_amp=p.pop("amplitude"),
                    sin_freq=p.pop("freq"),
                    sin_phase=p.pop("phase", 0.0),
                    **_no_more(p, name),
                )
            if name == "bias":
                return cls(bias=p.pop("value"), bias_t_on=p.pop("t_on"), **_no_more(p, name))
            return cls(
                pulse_height=p.pop("height"), pulse_t_on=p.pop("t_on"), pulse_width=p.pop("width"), **_no_more(p, name)
            )
        except KeyError as exc:
            raise ValueError(f"disturbance {name!r}: missing parameter {exc}") from None

    def packed(self) -> NDArray[np.float64]:
        """The vector of :data:`dipc.engine.DIST_FIELDS`."""
        return np.array([getattr(self, name) for name in engine.DIST_FIELDS], dtype=np.float64)

    def series(self, t_final: float, dt: float = 1e-3, seed: int = 0) -> NDArray[np.float64]:
        """The samples applied to a run with this seed (for ``dipc.simulate(disturbance=...)``)."""
        n = _check_settings(t_final, dt, 1, None, None)
        return engine.disturbance_series(self.packed(), int(seed), n, dt)


def _no_more(p: dict, name: str) -> dict:
    if p:
        raise ValueError(f"disturbance {name!r}: unknown parameter(s) {', '.join(sorted(p))}")
    return {}


def derive_seeds(seed: int, n: int) -> NDArray[np.uint64]:
    """Per-run 64-bit seeds: ``numpy.random.SeedSequence(seed).generate_state(n, numpy.uint64)``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(int(seed)).generate_state(int(n), np.uint64)


def stack_controllers(controllers) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """``(kinds (N,), packed (N, L))`` of a sequence of dipc controllers (``None`` = no control);
    shorter packed vectors are zero-padded (each law reads only its own layout)."""
    specs = [engine.controller_spec(c) for c in controllers]
    if not specs:
        raise ValueError("controllers must not be empty")
    width = max(cp.size for _, cp in specs)
    cps = np.zeros((len(specs), width))
    for i, (_, cp) in enumerate(specs):
        cps[i, : cp.size] = cp
    return np.array([k for k, _ in specs], dtype=np.int64), cps


@dataclass(frozen=True)
class BatchResult:
    """Outcome of :func:`simulate_batch` (``N`` runs).

    Attributes
    ----------
    code : ndarray of int8, (N,)
        0 ok, 1 a pendulum fell beyond pi/2, 2 the cart left the track, 3 diverged.
    k_last : ndarray of int64, (N,)
        Index of the last sample (``n`` for a completed run, else the failing sample).
    t_fail : ndarray, (N,)
        Time of the failing sample, NaN for completed runs.
    x_final : ndarray, (N, 6)
        State at ``k_last``.
    metrics : dict of name -> ndarray (N,)
        :func:`dipc.engine.metric_names` (``nmae_x0``, ..., ``chattering``); a run that never
        settles has ``settling_* = NaN`` (``None`` in ``run_metrics``).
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
    def status_names(self) -> NDArray[np.str_]:
        """``"ok"``, ``"fell"`` or ``"diverged"`` per run."""
        return np.asarray(STATUS_NAMES)[self.code]

    @property
    def success(self) -> NDArray[np.bool_]:
        return self.code == 0

    def summary(self, i: int) -> dict[str, Any]:
        """Run ``i`` as a dict: status, t_fail (None if ok), final state and metrics
        (``settling`` NaN -> None, as ``run_metrics``)."""
        out: dict[str, Any] = {
            "status": STATUS_NAMES[int(self.code[i])],
            "t_fail": None if self.code[i] == 0 else float(self.t_fail[i]),
            "x_final": self.x_final[i].tolist(),
        }
        for name, arr in self.metrics.items():
            v = float(arr[i])
            out[name] = None if (name.startswith("settling") and math.isnan(v)) else v
        return out


# ------------------------------------------------------------------------------------------


def _per_run(a: NDArray, name: str, inner: tuple[int, ...]) -> NDArray:
    """Validate ``a`` as shape ``inner`` (shared) or ``(N,) + inner``; returns 2-D-or-more with a
    leading run axis (1 when shared)."""
    a = np.asarray(a, dtype=np.float64)
    if a.shape == inner:
        a = a[None]
    elif a.ndim != len(inner) + 1 or a.shape[1:] != inner or a.shape[0] < 1:
        raise ValueError(f"{name} must have shape {inner} or (N, {', '.join(map(str, inner))}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return np.ascontiguousarray(a)


def _controllers(controllers) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    if controllers is None or isinstance(controllers, ControllerBase):
        kind, cp = engine.controller_spec(controllers)
        return np.array([kind], dtype=np.int64), cp[None].copy()
    if (
        isinstance(controllers, tuple)
        and len(controllers) == 2
        and not isinstance(controllers[0], ControllerBase)
        and controllers[0] is not None
    ):
        kinds = np.atleast_1d(np.asarray(controllers[0], dtype=np.int64))
        cps = np.asarray(controllers[1], dtype=np.float64)
        cps = cps[None] if cps.ndim == 1 else cps
        if kinds.ndim != 1 or cps.ndim != 2:
            raise ValueError("controllers as (kinds, packed) needs kinds of shape () or (N,) and packed (L,) or (N, L)")
        bad = set(kinds.tolist()) - {0, 1, 2, 3}
        if bad:
            raise ValueError(f"controllers: unknown controller kind(s) {sorted(bad)}")
        return np.ascontiguousarray(kinds), np.ascontiguousarray(cps)
    try:
        seq = list(controllers)
    except TypeError:
        raise ValueError(
            f"controllers must be a dipc controller, a sequence of them or (kinds, packed), "
            f"got {type(controllers).__name__}"
        ) from None
    for c in seq:
        if not engine.supports(c):
            raise ValueError(f"controllers: the batch engine needs dipc's controllers, got {type(c).__name__}")
    return stack_controllers(seq)


def _plants(params) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """-> (packed rigid bodies (R, 10), friction (R, 6) or None when no plant has friction)."""
    if params is None:
        params = DIPCParams()
    if isinstance(params, DIPCParams):
        params = [params]
    if isinstance(params, (list, tuple)) and params and all(isinstance(p, DIPCParams) for p in params):
        P = np.ascontiguousarray(np.stack([p.as_array() for p in params]))
        if not any(p.has_friction for p in params):
            return P, None
        return P, np.ascontiguousarray(np.array([p.friction() for p in params], dtype=np.float64))
    a = _per_run(params, "params", (10,))
    if np.any(a[:, :9] <= 0):
        raise ValueError("params: masses, lengths and inertias (columns 0-8 of DIPCParams.as_array) must be positive")
    return a, None


def _realisms(realism, dt: float, substeps: int, n: int) -> tuple[NDArray[np.float64] | None, Any]:
    """-> (packed realism (R, RL_LEN) or None when every run is ideal, what the settings record)."""
    if realism is None:
        return None, None
    seq = [realism] if isinstance(realism, Realism) else realism
    if not isinstance(seq, (list, tuple)) or not seq or not all(isinstance(r, Realism) for r in seq):
        raise ValueError("realism must be None, a dipc.Realism or a sequence of N of them")
    if all(r.is_ideal for r in seq):
        return None, None
    rps = np.ascontiguousarray(np.stack([r.packed(dt, substeps, n) for r in seq]))
    return rps, (seq[0].to_dict() if len(seq) == 1 else "per-run")


def _limit(v, name: str) -> NDArray[np.float64]:
    if v is None:
        return np.array([-1.0])
    a = np.atleast_1d(np.asarray(v, dtype=np.float64))
    if a.ndim != 1 or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"{name} must be None, a positive finite number or an (N,) array of them")
    return np.ascontiguousarray(a)


def _disturbances(disturbance, n: int):
    """-> (explicit (R, n) or (1, 0), in-kernel (R, DIST_LEN) or (1, 0))."""
    none_d = np.empty((1, 0))
    if disturbance is None:
        return none_d, none_d
    if isinstance(disturbance, KernelDisturbance):
        return none_d, disturbance.packed()[None]
    if (
        isinstance(disturbance, (list, tuple))
        and disturbance
        and all(isinstance(d, KernelDisturbance) for d in disturbance)
    ):
        return none_d, np.ascontiguousarray(np.stack([d.packed() for d in disturbance]))
    a = np.asarray(disturbance, dtype=np.float64)
    if a.ndim == 1:
        a = a[None]
    if a.ndim != 2 or a.shape[1] != n:
        raise ValueError(
            f"disturbance array must have shape ({n},) or (N, {n}) (one sample per control period), "
            f"got {np.shape(disturbance)}"
        )
    if not np.all(np.isfinite(a)):
        raise ValueError("disturbance must be finite at every sample")
    return np.ascontiguousarray(a), none_d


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
    controllers : dipc controller, sequence of N of them, or ``(kinds, packed)``
        ``None`` is no control.  A sequence may mix kinds; ``(kinds, packed)`` takes a kind (or
        ``(N,)`` kinds) and a packed vector ``(L,)`` or ``(N, L)`` (``Controller.packed()``
        layouts), for gain sweeps without building objects.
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
        ``KernelDisturbance`` has ``noise_std > 0`` unless ``seeds`` is given.
    seeds : array of N (or 1) uint64, optional
        Explicit per-run seeds.
    n_runs : int, optional
        N when every input is shared (N identical runs, e.g. for benchmarks); otherwise it must
        equal the inputs' N.
    summaries_only : bool
        True (default): no trajectories, ``O(N)`` memory.  False: also ``t, x, u``.
    decimate : int
        Keep every ``decimate``-th sample of the trajectories (``n`` must be a multiple).
    bands : 3 floats, optional
        Settling bands of x0, phi1, phi2 (default ``docs/metrics.md``: 0.01 m, 0.01 rad, 0.01 rad).
    progress : bool or callable ``(done, total)``
        A progress bar on stderr (True) or a callback, updated per chunk of runs.
    chunk : int, optional
        Runs per call into the parallel kernel, and per progress update (default: about 1/100 of N,
        at least 1024).
    lanes : int, optional
        Summaries only: runs advanced together in lock step, so that the step vectorises across
        runs; a lane whose run ends takes the next run (default :data:`dipc.engine.LANES` = 16);
        1 runs each trajectory on its own (the single-run engine).  The summaries are the same bit for bit; trajectories
        (``summaries_only=False``) always run one by one, and so do runs with friction or realism
        (the lanes do not hold them yet).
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
    n = _check_settings(t_final, dt, substeps, None, None)
    if isinstance(decimate, bool) or not isinstance(decimate, (int, np.integer)) or decimate < 1:
        raise ValueError(f"decimate must be an integer >= 1, got {decimate!r}")
    if n % decimate:
        raise ValueError(f"decimate ({decimate}) must divide the number of control periods ({n})")
    kinds, cps = _controllers(controllers)
    x0 = _per_run(x0s, "x0s", (6,))
    P, Fs = _plants(params)
    rps, realism_record = _realisms(realism, float(dt), int(substeps), n)
    ds, dps = _disturbances(disturbance, n)
    u_maxs = _limit(u_max, "u_max")
    track_limits = _limit(track_limit, "track_limit")
    if bands is None:
        bands_a = np.array([0.01, 0.01, 0.01])
    else:
        bands_a = np.asarray(bands, dtype=np.float64).reshape(-1)
        if bands_a.size != 3 or not np.all(np.isfinite(bands_a)) or np.any(bands_a < 0):
            raise ValueError(f"bands must be 3 non-negative finite numbers (x0, phi1, phi2), got {bands!r}")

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
    noisy = bool(np.any(dps[:, engine.DIST_FIELDS.index("noise_std")] != 0.0)) if dps.shape[1] else False
    sl_noise = slice(kernels.RL_NOISE, kernels.RL_NOISE + 6)
    noisy = noisy or (rps is not None and bool(np.any(rps[:, sl_noise] != 0.0)))
    seeds_a = None
    if seeds is not None:
        seeds_a = np.atleast_1d(np.asarray(seeds))
        if seeds_a.ndim != 1 or not (np.issubdtype(seeds_a.dtype, np.integer)) or np.any(seeds_a < 0):
            raise ValueError("seeds must be a 1-D array of non-negative integers")
        seeds_a = np.ascontiguousarray(seeds_a.astype(np.uint64))
        rows["seeds"] = seeds_a.shape[0]
    sizes = {v for v in rows.values() if v != 1}
    if len(sizes) > 1:
        raise ValueError("per-run inputs disagree on N: " + ", ".join(f"{k}={v}" for k, v in rows.items() if v != 1))
    N = sizes.pop() if sizes else 1
    if n_runs is not None:
        if isinstance(n_runs, bool) or not isinstance(n_runs, (int, np.integer)) or n_runs < 1:
            raise ValueError(f"n_runs must be a positive integer, got {n_runs!r}")
        if N not in (1, n_runs):
            raise ValueError(f"n_runs ({n_runs}) disagrees with the inputs' N ({N})")
        N = int(n_runs)
    if seeds_a is None:
        if seed is not None:
            seeds_a = derive_seeds(seed, N)
        elif noisy:
            raise ValueError("seed (or seeds) is required for a disturbance or realism with noise_std > 0")
        else:
            seeds_a = np.zeros(1, dtype=np.uint64)
    if seeds_a.shape[0] not in (1, N):
        raise ValueError(f"seeds must have N = {N} entries, got {seeds_a.shape[0]}")
    if cps.shape[0] != kinds.shape[0] and 1 not in (cps.shape[0], kinds.shape[0]):
        raise ValueError("controllers: kinds and packed disagree on N")

    m = n // decimate + 1
    summ = np.empty((N, engine.NSUMMARY))
    if summaries_only:
        xs = np.empty((1, 0, 6))
        us = np.empty((1, 0))
    else:
        xs = np.empty((N, m, 6))
        us = np.empty((N, m))

    if lanes is None:
        lanes = engine.LANES
    elif isinstance(lanes, bool) or not isinstance(lanes, (int, np.integer)) or lanes < 1:
        raise ValueError(f"lanes must be a positive integer, got {lanes!r}")
    if chunk is None:
        chunk = max(1024, -(-N // 100))
    elif isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ValueError(f"chunk must be a positive integer, got {chunk!r}")
    callback = None
    bar = None
    if callable(progress):
        callback = progress
    elif progress:
        import sys

        from tqdm import tqdm

        bar = tqdm(total=N, desc="batch", unit="run", file=sys.stderr, leave=False, dynamic_ncols=True)
    threads = _threads()

    def sl(a, lo, hi):
        return a if a.shape[0] == 1 else a[lo:hi]

    try:
        for lo in range(0, N, chunk):
            hi = min(N, lo + chunk)
            engine.run_batch(
                hi - lo,
                sl(kinds, lo, hi),
                sl(cps, lo, hi),
                sl(x0, lo, hi),
                sl(P, lo, hi),
                n,
                float(dt),
                int(substeps),
                sl(ds, lo, hi),
                sl(dps, lo, hi),
                sl(seeds_a, lo, hi),
                sl(u_maxs, lo, hi),
                sl(track_limits, lo, hi),
                bands_a,
                int(decimate),
                sl(xs, lo, hi),
                sl(us, lo, hi),
                summ[lo:hi],
                lanes=int(lanes),
                Fs=None if Fs is None else sl(Fs, lo, hi),
                rps=None if rps is None else sl(rps, lo, hi),
            )
            if bar is not None:
                bar.update(hi - lo)
            if callback is not None:
                callback(hi, N)
    finally:
        if bar is not None:
            bar.close()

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
        "bands": bands_a.tolist(),
        "threads": threads,
        "runs": N,
        "lanes": int(lanes) if summaries_only and Fs is None and rps is None else 1,
    }
    if realism_record is not None:
        settings["realism"] = realism_record
    return BatchResult(
        code=code,
        k_last=k_last,
        t_fail=t_fail,
        x_final=summ[:, 3:9].copy(),
        metrics=metrics,
        t=None if summaries_only else (np.arange(m) * decimate) * dt,
        x=None if summaries_only else xs,
        u=None if summaries_only else us,
        seeds=None if (seed is None and seeds is None) else seeds_a,
        settings=settings,
    )


def _threads() -> int:
    import numba

    return int(numba.get_num_threads())
