"""Compiled simulation engine (numba): the same kernels as the numpy path, without Python overhead.

All physics and control laws come from :mod:`dipc.kernels` (``register_jitable``): this module
holds only compiled *drivers* -- the RK4 step, the zero-order-hold loop, the failure checks
(mirroring :func:`dipc.simulate._simulate_numpy` line for line), in-kernel disturbances, the
on-the-fly metrics of ``docs/metrics.md`` and the parallel batch loop used by
:mod:`dipc.batch`.  Nothing here re-states an equation of the model or of a control law.

Compile cache
-------------
Every function is ``numba.njit(cache=True)``.  numba validates a cache entry only against the
file that *defines* the function (``engine.py``), but these functions inline
:mod:`dipc.kernels`, so an edit to ``kernels.py`` alone would silently reuse stale machine code.
The cache therefore lives in a directory keyed by a SHA-256 of ``kernels.py`` + ``engine.py`` +
the numba version (:data:`SOURCE_KEY`, :data:`CACHE_DIR`): changing either file selects a fresh,
empty directory.  Base directory, in order: ``$DIPC_CACHE_DIR``; ``$NUMBA_CACHE_DIR/dipc``; the
package's ``__pycache__`` when writable; ``$XDG_CACHE_HOME/dipc`` (``~/.cache/dipc``).  Key
directories of other sources unused for a day are pruned when a new key is first used.

Inlining
--------
numba compiles each kernel as a function of its own, and at LLVM's default inlining threshold the
larger ones (the RK4 step, the laws) stay calls.  The engine's entry points are therefore compiled
through :func:`compile_inlined`, which raises the threshold (:data:`INLINE_THRESHOLD`) for that
compilation only: the loops become straight-line code.

Batch lanes
-----------
A summaries-only batch sends queues of runs through :data:`LANES` lanes in lock step
(:func:`_lanes_queue`): every per-lane quantity lives in one workspace array indexed
``[row, lane]``, and each phase of a step (measure and check; sin/cos; control law; force; RK4)
is a loop over the lanes that calls the same kernels as :func:`_run`.  Each lane keeps its own
sample index; a lane whose run ends writes the run's summary and takes the next run of the queue.  With the kernels inlined, LLVM vectorises the law
and RK4 loops across lanes (4 doubles per AVX2 instruction).  The RK4 lanes use the branch-free
polynomial stage shifts of :func:`dipc.kernels.rk4_stages`; a lane whose stage offsets reach
``SHIFT_POLY_MAX`` is redone by :func:`dipc.kernels.rk4_step_t`, which is exactly what the
single-run loop computes, so the summaries equal :func:`_run`'s bit for bit (tested).  Lanes
without a run (the end of a queue) are computed, not committed.

Numerics
--------
No ``fastmath`` (results equal the numpy path to rounding: tested <= 1e-12, in practice bitwise).
``error_model="numpy"``: a division by zero gives inf/nan (the run then ends as ``diverged``)
where the Python path would raise; dipc's controllers validate their divisors, so this only
matters for hand-made packed vectors.

Disturbance inside the kernel
-----------------------------
A per-run vector of :data:`DIST_FIELDS` gives ``d(t_k)`` as the sum of the profiles of
:mod:`dipc.disturbances` (same formulas: ``sinusoid``, ``bias``, ``pulse``) plus white Gaussian
noise ``noise_std * z_k``.  ``z_k`` is counter-based, so it depends only on the run's 64-bit
seed and on ``k`` (never on threads or on the order of runs): with ``r_j`` the ``j``-th output
(0-based) of SplitMix64 seeded with ``seed`` (``r_j = mix64(seed + (j + 1) * 0x9E3779B97F4A7C15)``),
``u1 = ((r_2k >> 11) + 0.5) / 2**53``, ``u2 = (r_{2k+1} >> 11) / 2**53`` and
``z_k = sqrt(-2 ln u1) cos(2 pi u2)`` (Box-Muller).
"""

from __future__ import annotations

import hashlib
import math
import os
import shutil
import time
import warnings
from pathlib import Path

import numba
import numpy as np
from numba import prange

from . import kernels
from .controllers.base import ControllerBase, NoControl

__all__ = [
    "supports",
    "simulate_one",
    "rk4_step",
    "controller_spec",
    "cache_info",
    "SOURCE_KEY",
    "CACHE_DIR",
    "DIST_FIELDS",
    "DIST_LEN",
    "SUMMARY_FIELDS",
    "SIGNAL_METRICS",
    "FORCE_METRICS",
    "metric_names",
    "disturbance_series",
    "splitmix64",
    "run_batch",
    "law_cost",
]

_HERE = Path(__file__).resolve().parent
#: Sources whose code is compiled into this module's functions (the cache key covers them).
CACHED_SOURCES = ("kernels.py", "engine.py")


# ------------------------------------------------------------------------------------------
# compile cache keyed by the sources
# ------------------------------------------------------------------------------------------


def source_key(directory: Path | str = _HERE) -> str:
    """16 hex digits of SHA-256 over :data:`CACHED_SOURCES` in ``directory`` and numba's version."""
    h = hashlib.sha256()
    for name in CACHED_SOURCES:
        h.update(name.encode())
        h.update(Path(directory, name).read_bytes())
    h.update(numba.__version__.encode())
    return h.hexdigest()[:16]


def _cache_base() -> Path:
    env = os.environ.get("DIPC_CACHE_DIR")
    if env:
        return Path(env)
    if numba.config.CACHE_DIR:
        return Path(numba.config.CACHE_DIR) / "dipc"
    pyc = _HERE / "__pycache__"
    try:
        pyc.mkdir(exist_ok=True)
        if os.access(pyc, os.W_OK):
            return pyc
    except OSError:
        pass
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dipc"


def _prepare_cache_dir(base: Path, key: str) -> Path:
    path = base / f"numba-{key}"
    if not path.is_dir():
        try:
            now = time.time()
            for old in base.glob("numba-*"):
                if old != path and old.is_dir() and now - old.stat().st_mtime > 86400:
                    shutil.rmtree(old, ignore_errors=True)
            path.mkdir(parents=True, exist_ok=True)
        except OSError:
            pass
    return path


SOURCE_KEY = source_key()
CACHE_DIR = _prepare_cache_dir(_cache_base(), SOURCE_KEY)
_COMPILED = {}


def _jit(parallel: bool = False, **kw):
    """``numba.njit(cache=True)`` with the cache in :data:`CACHE_DIR` (numba reads
    ``config.CACHE_DIR`` when the decorator builds the cache locator, so it is set only then)."""

    def deco(fn):
        old = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = str(CACHE_DIR)
        try:
            disp = numba.njit(cache=True, parallel=parallel, fastmath=False, error_model="numpy", **kw)(fn)
        finally:
            numba.config.CACHE_DIR = old
        _COMPILED[fn.__name__] = disp
        return disp

    return deco


#: LLVM's inlining threshold while the engine's entry points compile.  numba compiles every kernel
#: as a function of its own and LLVM's default threshold (250) leaves the larger ones (the RK4 step,
#: the laws) as calls; inlined, the loops become straight-line code that the loop vectoriser can turn
#: into SIMD across the lanes of a batch, and the single-run loop drops the call overhead.
INLINE_THRESHOLD = 5000


def _default_inline_threshold() -> int:
    # LLVM's threshold for numba's optimisation level (what holds when the option is not set)
    return 250 if int(numba.config.OPT) > 2 else 225


def compile_inlined(dispatcher, args):
    """Compile (or load from the cache) ``dispatcher`` for the types of ``args`` with LLVM's
    inlining threshold raised to :data:`INLINE_THRESHOLD`; returns the signature.

    The option is process-wide, so it is set only for this compilation, under numba's compiler
    lock, and reset to LLVM's default for numba's optimisation level after.
    """
    if not hasattr(dispatcher, "overloads"):  # NUMBA_DISABLE_JIT=1: a plain Python function
        return None
    sig = tuple(numba.typeof(a) for a in args)
    if sig in dispatcher.overloads:
        return sig
    import llvmlite.binding as llvm
    from numba.core.compiler_lock import global_compiler_lock

    with global_compiler_lock:
        llvm.set_option("dipc", f"-inline-threshold={INLINE_THRESHOLD}")
        try:
            dispatcher.compile(sig)
        finally:
            llvm.set_option("dipc", f"-inline-threshold={_default_inline_threshold()}")
    return sig


def cache_info() -> dict:
    """Where each compiled function caches: ``{"key", "dir", "functions": {name: path}}``."""
    funcs = {}
    for name, disp in _COMPILED.items():
        cache = getattr(disp, "_cache", None)
        funcs[name] = getattr(cache, "_cache_path", None)
    return {"key": SOURCE_KEY, "dir": str(CACHE_DIR), "functions": funcs}


# ------------------------------------------------------------------------------------------
# controllers
# ------------------------------------------------------------------------------------------


def supports(controller) -> bool:
    """True for ``None`` and dipc's own controllers (whose law is a kernel)."""
    return controller is None or isinstance(controller, ControllerBase)


def controller_spec(controller) -> tuple[int, np.ndarray]:
    """``(kind, packed parameters)`` of a dipc controller (``None`` -> no control)."""
    if controller is None:
        controller = NoControl()
    return controller.kind, np.ascontiguousarray(controller.packed(), dtype=np.float64)


# ------------------------------------------------------------------------------------------
# integrator and checks
# ------------------------------------------------------------------------------------------


@_jit(inline="always")
def _rk4(x, u, P, h):
    """One RK4 step on a 6-tuple state (kept in registers): :func:`dipc.kernels.rk4_step`."""
    return kernels.rk4_step(x, u, P, h)


@_jit()
def rk4_step(x, u, P, h, out):
    """Array interface of one RK4 step: writes ``x(t + h)`` into ``out`` (and returns it)."""
    r = _rk4((x[0], x[1], x[2], x[3], x[4], x[5]), u, P, h)
    for i in range(6):
        out[i] = r[i]
    return out


@_jit()
def failure_code(x, track_limit):
    """:func:`dipc.kernels.failure_code` of an array state."""
    return kernels.failure_code((x[0], x[1], x[2], x[3], x[4], x[5]), track_limit)


# ------------------------------------------------------------------------------------------
# disturbance
# ------------------------------------------------------------------------------------------

#: Layout of the in-kernel disturbance vector (see the module docstring).
DIST_FIELDS = (
    "sin_amp",
    "sin_freq",
    "sin_phase",
    "bias",
    "bias_t_on",
    "pulse_height",
    "pulse_t_on",
    "pulse_width",
    "noise_std",
)
DIST_LEN = len(DIST_FIELDS)

_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TWO53 = 1.0 / 9007199254740992.0


@_jit(inline="always")
def splitmix64(seed, j):
    """The ``j``-th (0-based) output of SplitMix64 seeded with ``seed`` (uint64)."""
    z = np.uint64(seed) + (np.uint64(j) + np.uint64(1)) * _GAMMA
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@_jit(inline="always")
def _normal(seed, k):
    r1 = splitmix64(seed, 2 * k)
    r2 = splitmix64(seed, 2 * k + 1)
    u1 = (float(r1 >> np.uint64(11)) + 0.5) * _TWO53
    u2 = float(r2 >> np.uint64(11)) * _TWO53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@_jit(inline="always")
def _disturbance(dp, seed, k, dt):
    """``d(t_k)`` of the disturbance vector ``dp`` (length 0: none)."""
    if dp.shape[0] == 0:
        return 0.0
    t = k * dt
    d = 0.0
    if dp[0] != 0.0:  # dipc.disturbances.sinusoid
        d += dp[0] * math.sin(2.0 * math.pi * dp[1] * t + dp[2])
    if dp[3] != 0.0 and t >= dp[4] - 1e-12:  # dipc.disturbances.bias
        d += dp[3]
    if dp[5] != 0.0 and t >= dp[6] - 1e-9 and t < dp[6] + dp[7] - 1e-9:  # dipc.disturbances.pulse
        d += dp[5]
    if dp[8] != 0.0:
        d += dp[8] * _normal(seed, k)
    return d


@_jit()
def _disturbance_series(dp, seed, n, dt, out):
    for k in range(n):
        out[k] = _disturbance(dp, seed, k, dt)
    return out


def disturbance_series(dp, seed: int, n: int, dt: float) -> np.ndarray:
    """The ``n`` samples ``d(t_k)`` that the batch kernel applies for disturbance vector ``dp``
    and seed ``seed`` (for ``dipc.simulate(..., disturbance=...)``)."""
    dp = np.ascontiguousarray(dp, dtype=np.float64).reshape(-1)
    if dp.size != DIST_LEN:
        raise ValueError(f"disturbance vector must have {DIST_LEN} entries {DIST_FIELDS}, got {dp.size}")
    return _disturbance_series(dp, np.uint64(seed), int(n), float(dt), np.empty(int(n)))


# ------------------------------------------------------------------------------------------
# the closed loop and its on-the-fly metrics
# ------------------------------------------------------------------------------------------

#: Per-signal metrics (``dipc.analysis.metrics.SIGNAL_METRICS``) and force metrics, in order.
SIGNAL_METRICS = ("nmae", "nrmse", "iae", "ise", "itae", "peak", "overshoot", "undershoot", "settling")
FORCE_METRICS = ("peak_u", "effort", "chattering")
_SIGNALS = ("x0", "phi1", "phi2")
_NSIG = len(SIGNAL_METRICS)


def metric_names() -> list[str]:
    """``metric_signal`` for x0, phi1, phi2, then the force metrics (as ``run_metrics``)."""
    return [f"{m}_{s}" for s in _SIGNALS for m in SIGNAL_METRICS] + list(FORCE_METRICS)


#: Columns of a summary row: status code, k_last, t_end, final state, then :func:`metric_names`.
SUMMARY_FIELDS = ("code", "k_last", "t_end", "x0", "x0_dot", "phi1", "phi1_dot", "phi2", "phi2_dot", *metric_names())
NSUMMARY = len(SUMMARY_FIELDS)
_M0 = 9  # first metric column


@_jit(inline="always")
def _acc_init(y0):
    """Accumulators ``(sum|y|, sum y^2, sum k|y|, max y, min y, sigma, last k outside the band, y_0)``."""
    return 0.0, 0.0, 0.0, -np.inf, np.inf, 0.0, -1, y0


@_jit(inline="always")
def _acc_update(A, y, k, band):
    """Fold sample ``k`` of a signal into its accumulators (NaN propagates into max/min)."""
    s_abs, s_sq, s_kabs, y_max, y_min, sigma, last_out, y0 = A
    a = abs(y)
    if y > y_max or y != y:
        y_max = y
    if y < y_min or y != y:
        y_min = y
    if sigma == 0.0 and y != 0.0:
        sigma = kernels.sign(y)
    if a > band:
        last_out = k
    return s_abs + a, s_sq + y * y, s_kabs + k * a, y_max, y_min, sigma, last_out, y0


@_jit(inline="always")
def _acc_write(A, y_last, K, dt, summ, o):
    """The metrics of docs/metrics.md from the accumulators of samples ``0 .. K``.

    IAE, ISE and ITAE sum ``k = 0 .. K-1`` with widths ``dt``; the peak, overshoot and undershoot
    follow from the extremes and ``sigma`` (the sign of the first non-zero sample).
    """
    s_abs, s_sq, s_kabs, y_max, y_min, sigma, last_out, y0 = A
    span = y_max - y_min
    if span > 0.0:
        summ[o] = (s_abs / (K + 1)) / span
        summ[o + 1] = math.sqrt(s_sq / (K + 1)) / span
    elif y_max == 0.0 and y_min == 0.0:
        summ[o] = 0.0
        summ[o + 1] = 0.0
    else:
        summ[o] = np.nan
        summ[o + 1] = np.nan
    a_last = abs(y_last)
    summ[o + 2] = (s_abs - a_last) * dt
    summ[o + 3] = (s_sq - y_last * y_last) * dt
    summ[o + 4] = (s_kabs - K * a_last) * dt * dt
    peak = max(y_max, -y_min)
    if y_max != y_max or y_min != y_min:
        peak = np.nan
    summ[o + 5] = peak
    if sigma > 0.0:
        summ[o + 6] = max(0.0, -y_min)
        summ[o + 7] = max(0.0, y_max - y0)
    elif sigma < 0.0:
        summ[o + 6] = max(0.0, y_max)
        summ[o + 7] = max(0.0, y0 - y_min)
    else:
        summ[o + 6] = 0.0
        summ[o + 7] = 0.0
    if last_out < 0:
        summ[o + 8] = 0.0
    elif last_out == K:
        summ[o + 8] = np.nan
    else:
        summ[o + 8] = (last_out + 1) * dt


@_jit(inline="always")
def _u_update(k, ua, u_peak, u_eff, u_tv, u_prev, dt):
    """Fold the applied force ``ua`` of period ``k`` into ``(peak |u|, sum u^2 dt, sum |du|, u_prev)``."""
    if k > 0:
        u_tv += abs(ua - u_prev)
    a = abs(ua)
    if a > u_peak or a != a:
        u_peak = a
    return u_peak, u_eff + ua * ua * dt, u_tv, ua


@_jit(inline="always")
def _write_summary(code, K, x, A0, A1, A2, u_peak, u_eff, u_tv, dt, summ):
    """A summary row (:data:`SUMMARY_FIELDS`) of a run that ended at sample ``K`` in state ``x``."""
    summ[0] = code
    summ[1] = K
    summ[2] = K * dt
    for i in range(6):
        summ[3 + i] = x[i]
    _acc_write(A0, x[0], K, dt, summ, _M0)
    _acc_write(A1, x[2], K, dt, summ, _M0 + 9)
    _acc_write(A2, x[4], K, dt, summ, _M0 + 18)
    o = _M0 + 27
    if K == 0:
        summ[o] = 0.0
        summ[o + 1] = 0.0
        summ[o + 2] = 0.0
    else:
        summ[o] = u_peak
        summ[o + 1] = u_eff
        summ[o + 2] = u_tv / (K * dt)


@_jit()
def _run(kind, cp, x0, P, n, dt, substeps, d_row, dp, seed, u_max, track_limit, bands, dec, xs, us, ucs, summ):
    """The ZOH closed loop of one run (semantics of ``dipc.simulate._simulate_numpy``).

    ``d_row``: explicit disturbance samples (length n, or 0 for none), added to the in-kernel
    disturbance ``dp``.  Records every ``dec``-th sample into ``xs`` (rows, 6) / ``us`` / ``ucs``
    where they have rows; fills ``summ`` (length :data:`NSUMMARY`, or 0 to skip the metrics).
    Returns ``(code, k_last)``.
    """
    h = dt / substeps
    x = (x0[0], x0[1], x0[2], x0[3], x0[4], x0[5])
    rec_x = xs.shape[0] > 0
    rec_u = us.shape[0] > 0
    rec_uc = ucs.shape[0] > 0
    do_sum = summ.shape[0] > 0
    has_d = d_row.shape[0] > 0
    # metric accumulators of the signals x0, phi1, phi2 (states 0, 2, 4), see _acc_update
    A0 = _acc_init(x[0])
    A1 = _acc_init(x[2])
    A2 = _acc_init(x[4])
    u_peak = 0.0
    u_eff = 0.0
    u_tv = 0.0
    u_prev = 0.0

    code = 0
    k_last = n
    uc = 0.0
    ua = 0.0
    for k in range(n + 1):
        # ---- sample k: record and measure the state x_k
        if rec_x and k % dec == 0:
            r = k // dec
            for i in range(6):
                xs[r, i] = x[i]
        if do_sum:
            A0 = _acc_update(A0, x[0], k, bands[0])
            A1 = _acc_update(A1, x[2], k, bands[1])
            A2 = _acc_update(A2, x[4], k, bands[2])
        # ---- failure check of x_k (x_0 included)
        code = kernels.failure_code(x, track_limit)
        if code != 0:
            k_last = k
            if k == 0:
                uc = 0.0
                ua = 0.0
            break
        if k == n:
            break
        # ---- control over [t_k, t_k+1)
        # sin/cos of the angles at x_k, shared by the control law and the first RK4 step
        s1 = math.sin(x[2])
        c1 = math.cos(x[2])
        s2 = math.sin(x[4])
        c2 = math.cos(x[4])
        uc = kernels.control_law_t(kind, cp, x, s1, c1, s2, c2)
        ua = kernels.saturate(uc, u_max)
        if has_d:
            ua += d_row[k]
        ua += _disturbance(dp, seed, k, dt)
        if rec_u and k % dec == 0:
            us[k // dec] = ua
        if rec_uc and k % dec == 0:
            ucs[k // dec] = uc
        if do_sum:
            u_peak, u_eff, u_tv, u_prev = _u_update(k, ua, u_peak, u_eff, u_tv, u_prev, dt)
        if not math.isfinite(ua):
            x = (np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
            continue  # recorded and measured as sample k+1, then fails (code 3)
        x = kernels.rk4_step_t(x, ua, P, h, s1, c1, s2, c2)
        for _ in range(substeps - 1):
            x = _rk4(x, ua, P, h)

    # ---- the entry at k_last: the held force on failure, the final command otherwise
    if code == 0:
        uc = kernels.control_law(kind, cp, x)
        ua = kernels.saturate(uc, u_max)
        if n > 0:
            if has_d:
                ua += d_row[n - 1]
            ua += _disturbance(dp, seed, n - 1, dt)
    if k_last % dec == 0:
        if rec_u:
            us[k_last // dec] = ua
        if rec_uc:
            ucs[k_last // dec] = uc
    first_unset = k_last // dec + 1
    if rec_x:
        for r in range(first_unset, xs.shape[0]):
            for i in range(6):
                xs[r, i] = np.nan
    if rec_u:
        for r in range(first_unset, us.shape[0]):
            us[r] = np.nan
    if rec_uc:
        for r in range(first_unset, ucs.shape[0]):
            ucs[r] = np.nan

    if do_sum:
        _write_summary(code, k_last, x, A0, A1, A2, u_peak, u_eff, u_tv, dt, summ)
    return code, k_last


_EMPTY1 = np.empty(0)
_EMPTY2 = np.empty((0, 6))


def simulate_one(controller, x0, params, n, dt, substeps, d, u_max, track_limit):
    """Compiled counterpart of ``dipc.simulate._simulate_numpy`` (same arguments and returns)."""
    kind, cp = controller_spec(controller)
    xs = np.empty((n + 1, 6))
    us = np.empty(n + 1)
    ucs = np.empty(n + 1)
    args = (
        kind,
        cp,
        np.ascontiguousarray(x0, dtype=np.float64),
        params.as_array(),
        int(n),
        float(dt),
        int(substeps),
        np.ascontiguousarray(d, dtype=np.float64),
        _EMPTY1,
        np.uint64(0),
        -1.0 if u_max is None else float(u_max),
        -1.0 if track_limit is None else float(track_limit),
        np.zeros(3),
        1,
        xs,
        us,
        ucs,
        _EMPTY1,
    )
    compile_inlined(_run, args)
    code, k_last = _run(*args)
    return xs, us, ucs, int(code), int(k_last)


@_jit(parallel=True)
def _batch(count, kinds, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, bands, dec, xs, us, summ):
    """Runs ``0 .. count-1`` in parallel; every per-run input has ``count`` rows or 1 (shared)."""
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
        _run(
            kinds[ik],
            cps[ic],
            x0s[ix],
            Ps[ip],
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
            summ[i],
        )
    return count


# ------------------------------------------------------------------------------------------
# lock-step lanes: W runs advanced together so that LLVM vectorises the step across runs
# ------------------------------------------------------------------------------------------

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
_WCP = 30  # packed controller (kernels.CP_MAX = 27)
_WACC = 57  # metric accumulators of x0, phi1, phi2 (3 x 8, see _acc_init)
_WUM = 81  # u_peak, u_eff, u_tv, u_prev
_WCODE = 85  # status code (as a float)
_WKLAST = 86  # last sample (as a float)
_WUMAX = 87  # saturation limit
_WTRACK = 88  # track limit
_WRUN = 89  # index of the lane's run (-1: the lane is idle)
_WK = 90  # the lane's sample index k
_WKIND = 91  # the lane's controller kind
_WEND = 92  # 1 when the lane's run has just ended (failed, or reached its last sample)
_WROWS = 93
if kernels.CP_MAX != 27 or _WACC != _WCP + kernels.CP_MAX:  # _lane_packed reads 27 rows
    raise RuntimeError("dipc.engine: the lanes workspace layout does not match kernels.CP_MAX")


@_jit(inline="always")
def _row(a, i):
    """Row ``i`` of a per-run input, or its only row when shared."""
    return a[i] if a.shape[0] > 1 else a[0]


@_jit(inline="always")
def _lane_state(WS, o, j):
    return WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j], WS[o + 4, j], WS[o + 5, j]


@_jit(inline="always")
def _lane_params(WS, j):
    o = _WP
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


@_jit(inline="always")
def _lane_packed(WS, j):
    o = _WCP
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
        WS[o + 10, j],
        WS[o + 11, j],
        WS[o + 12, j],
        WS[o + 13, j],
        WS[o + 14, j],
        WS[o + 15, j],
        WS[o + 16, j],
        WS[o + 17, j],
        WS[o + 18, j],
        WS[o + 19, j],
        WS[o + 20, j],
        WS[o + 21, j],
        WS[o + 22, j],
        WS[o + 23, j],
        WS[o + 24, j],
        WS[o + 25, j],
        WS[o + 26, j],
    )


@_jit(inline="always")
def _acc_load(WS, o, j):
    """The accumulators of :func:`_acc_init` stored in rows ``o .. o+7`` of lane ``j``."""
    return (WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j], WS[o + 4, j], WS[o + 5, j], WS[o + 6, j], WS[o + 7, j])


@_jit(inline="always")
def _acc_store(WS, o, j, A):
    WS[o, j] = A[0]
    WS[o + 1, j] = A[1]
    WS[o + 2, j] = A[2]
    WS[o + 3, j] = A[3]
    WS[o + 4, j] = A[4]
    WS[o + 5, j] = A[5]
    WS[o + 6, j] = A[6]
    WS[o + 7, j] = A[7]


@_jit(inline="always")
def _lanes_law(kind, WS, W):
    """Commanded force of every lane; ``kind >= 0``: every lane has that kind (the loop then holds
    one law and vectorises), ``kind < 0``: each lane's own kind."""
    for j in range(W):
        kk = kind if kind >= 0 else np.int64(WS[_WKIND, j])
        WS[_WUC, j] = kernels.control_law_t(
            kk, _lane_packed(WS, j), _lane_state(WS, _WX, j), WS[_WS, j], WS[_WS + 1, j], WS[_WS + 2, j], WS[_WS + 3, j]
        )


@_jit(inline="always")
def _lanes_trig(WS, W):
    for j in range(W):
        WS[_WS, j] = math.sin(WS[_WX + 2, j])
        WS[_WS + 1, j] = math.cos(WS[_WX + 2, j])
        WS[_WS + 2, j] = math.sin(WS[_WX + 4, j])
        WS[_WS + 3, j] = math.cos(WS[_WX + 4, j])


@_jit(inline="always")
def _lanes_rk4(WS, h, W):
    """One RK4 step of every live lane: SIMD with polynomial stage shifts, then the lanes whose
    stage offsets reached ``SHIFT_POLY_MAX`` redone by :func:`dipc.kernels.rk4_step_t` (exactly the
    step of the single-run engine).  A non-finite force makes the state NaN (as ``_run``)."""
    for j in range(W):
        for i in range(6):
            WS[_WXO + i, j] = WS[_WX + i, j]
    for j in range(W):
        x = _lane_state(WS, _WX, j)
        ua = WS[_WUA, j]
        r, m = kernels.rk4_stages(
            x, ua, _lane_params(WS, j), h, WS[_WS, j], WS[_WS + 1, j], WS[_WS + 2, j], WS[_WS + 3, j], False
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
                _lane_state(WS, _WXO, j),
                WS[_WUA, j],
                _lane_params(WS, j),
                h,
                WS[_WS, j],
                WS[_WS + 1, j],
                WS[_WS + 2, j],
                WS[_WS + 3, j],
            )
            for i in range(6):
                WS[_WX + i, j] = r[i]


@_jit(inline="always")
def _lane_load(WS, j, i, kinds, cps, x0s, Ps, u_maxs, track_limits, n, L):
    """Put run ``i`` into lane ``j`` at its sample 0."""
    x0 = _row(x0s, i)
    P = _row(Ps, i)
    cp = _row(cps, i)
    for r in range(6):
        WS[_WX + r, j] = x0[r]
    for r in range(10):
        WS[_WP + r, j] = P[r]
    for r in range(L):
        WS[_WCP + r, j] = cp[r]
    WS[_WLIVE, j] = 1.0
    WS[_WRUN, j] = i
    WS[_WK, j] = 0.0
    WS[_WKIND, j] = _row(kinds, i)
    WS[_WEND, j] = 0.0
    WS[_WCODE, j] = 0.0
    WS[_WKLAST, j] = n
    WS[_WUMAX, j] = _row(u_maxs, i)
    WS[_WTRACK, j] = _row(track_limits, i)
    _acc_store(WS, _WACC, j, _acc_init(x0[0]))
    _acc_store(WS, _WACC + 8, j, _acc_init(x0[2]))
    _acc_store(WS, _WACC + 16, j, _acc_init(x0[4]))
    for r in range(4):
        WS[_WUM + r, j] = 0.0


@_jit(inline="always")
def _lane_measure(WS, j, n, b0, b1, b2):
    """Sample ``k`` of lane ``j``: fold it into the metrics, then the failure check (as :func:`_run`).

    Branch-free (an ended or idle lane computes and keeps its values), so that the loop over the
    lanes vectorises.  Sets ``_WEND`` when the run ends at this sample (it failed, or ``k == n``).
    """
    k = WS[_WK, j]  # a float: exact, and the accumulators' arithmetic gives what _run's integer k gives
    x = _lane_state(WS, _WX, j)
    A0 = _acc_load(WS, _WACC, j)
    A1 = _acc_load(WS, _WACC + 8, j)
    A2 = _acc_load(WS, _WACC + 16, j)
    alive = WS[_WLIVE, j] != 0.0
    N0 = _acc_update(A0, x[0], k, b0)
    N1 = _acc_update(A1, x[2], k, b1)
    N2 = _acc_update(A2, x[4], k, b2)
    if alive:
        A0 = N0
        A1 = N1
        A2 = N2
    _acc_store(WS, _WACC, j, A0)
    _acc_store(WS, _WACC + 8, j, A1)
    _acc_store(WS, _WACC + 16, j, A2)
    c = kernels.failure_code(x, WS[_WTRACK, j])
    if alive and c != 0:
        WS[_WCODE, j] = c
        WS[_WKLAST, j] = k
    if alive and (c != 0 or k == n):
        WS[_WLIVE, j] = 0.0
        WS[_WEND, j] = 1.0


@_jit()
def _lanes_queue(
    lo, hi, W, kind, kinds, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, bands, summ
):
    """Runs ``lo .. hi-1`` through ``W`` lanes in lock step, summaries only (the semantics of
    :func:`_run`, which the tests check bit for bit).  A lane whose run ends writes the run's
    summary and takes the next run of the queue, so runs that end early leave no lane idle until
    the queue runs out.  ``kind``: the runs' common controller kind, or -1 when mixed."""
    W = min(W, hi - lo)
    h = dt / substeps
    WS = np.zeros((_WROWS, W))
    has_d = ds.shape[1] > 0
    has_dp = dps.shape[1] > 0
    L = min(cps.shape[1], kernels.CP_MAX)
    b0, b1, b2 = bands[0], bands[1], bands[2]
    nxt = lo
    for j in range(W):
        _lane_load(WS, j, nxt, kinds, cps, x0s, Ps, u_maxs, track_limits, n, L)
        nxt += 1
    while True:
        # ---- each lane's current sample: measure, then the failure check
        for j in range(W):
            _lane_measure(WS, j, n, b0, b1, b2)
        # ---- ended runs: write the summary, refill the lane (its sample 0 is measured at once)
        for j in range(W):
            while WS[_WEND, j] != 0.0:
                WS[_WEND, j] = 0.0
                _write_summary(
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
                    nxt += 1
                    _lane_measure(WS, j, n, b0, b1, b2)
                else:
                    WS[_WRUN, j] = -1.0
        live = 0
        for j in range(W):
            live += WS[_WLIVE, j] != 0.0
        if live == 0:
            break
        # ---- control over [t_k, t_k+1) of every lane
        _lanes_trig(WS, W)
        if kind == kernels.KIND_DBSMC:
            _lanes_law(kernels.KIND_DBSMC, WS, W)
        elif kind == kernels.KIND_LQR:
            _lanes_law(kernels.KIND_LQR, WS, W)
        elif kind == kernels.KIND_SMC:
            _lanes_law(kernels.KIND_SMC, WS, W)
        elif kind == kernels.KIND_NONE:
            _lanes_law(kernels.KIND_NONE, WS, W)
        else:
            _lanes_law(-1, WS, W)
        if has_d or has_dp:
            for j in range(W):
                ua = kernels.saturate(WS[_WUC, j], WS[_WUMAX, j])
                if WS[_WLIVE, j] != 0.0:
                    i = np.int64(WS[_WRUN, j])
                    k = np.int64(WS[_WK, j])
                    if has_d:
                        ua += ds[i if ds.shape[0] > 1 else 0, k]
                    ua += _disturbance(_row(dps, i), _row(seeds, i), k, dt)
                WS[_WUA, j] = ua
        else:
            for j in range(W):
                WS[_WUA, j] = kernels.saturate(WS[_WUC, j], WS[_WUMAX, j]) + 0.0  # + 0.0: as _run's zero disturbance
        for j in range(W):
            o = _WUM
            ua = WS[_WUA, j]
            old = (WS[o, j], WS[o + 1, j], WS[o + 2, j], WS[o + 3, j])
            r = _u_update(WS[_WK, j], ua, old[0], old[1], old[2], old[3], dt)
            if WS[_WLIVE, j] == 0.0:
                r = old
            WS[o, j] = r[0]
            WS[o + 1, j] = r[1]
            WS[o + 2, j] = r[2]
            WS[o + 3, j] = r[3]
        _lanes_rk4(WS, h, W)
        for _ in range(substeps - 1):
            _lanes_trig(WS, W)
            _lanes_rk4(WS, h, W)
        for j in range(W):
            WS[_WK, j] += WS[_WLIVE, j]
    return hi - lo


@_jit(parallel=True)
def _batch_lanes(
    count, lanes, queue, kinds, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, bands, summ
):
    """Summaries of runs ``0 .. count-1``: queues of ``queue`` runs, each through ``lanes`` lanes in
    lock step (:func:`_lanes_queue`), queues in parallel."""
    nq = (count + queue - 1) // queue
    for b in prange(nq):
        lo = np.int64(b) * queue
        hi = min(count, lo + queue)
        kind = np.int64(kinds[0]) if kinds.shape[0] == 1 else np.int64(kinds[lo])
        if kinds.shape[0] > 1:
            for i in range(lo + 1, hi):
                if kinds[i] != kind:
                    kind = np.int64(-1)
        _lanes_queue(
            lo, hi, lanes, kind, kinds, cps, x0s, Ps, n, dt, substeps, ds, dps, seeds, u_maxs, track_limits, bands, summ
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
):
    """Low-level parallel batch (validated, C-contiguous inputs; see :func:`dipc.batch.simulate_batch`).

    Summaries only (``xs`` and ``us`` without samples) and ``lanes >= 2``: queues of ``queue`` runs
    (default: a quarter of the runs per thread, between ``lanes`` and ``64 lanes``) go through
    ``lanes`` lanes in lock step (:func:`_lanes_queue`, SIMD across runs), one queue per thread
    at a time.
    Otherwise each run is :func:`_run`, ``chunksize`` runs handed to a thread at a time (dynamic
    scheduling balances runs that fail early against runs that go to the end).  Both give the
    same summaries bit for bit.
    """
    if lanes >= 2 and xs.shape[1] == 0 and us.shape[1] == 0:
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
        compile_inlined(_batch_lanes, args)
        old = numba.get_parallel_chunksize()
        numba.set_parallel_chunksize(1)
        try:
            return _batch_lanes(*args)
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
        compile_inlined(_batch, args)
        return _batch(*args)
    finally:
        numba.set_parallel_chunksize(old)


# ------------------------------------------------------------------------------------------
# controller cost
# ------------------------------------------------------------------------------------------


@_jit()
def _law_loop(kind, cp, states, reps):
    acc = 0.0
    m = states.shape[0]
    j = 0
    for _ in range(reps):
        acc += kernels.control_law(
            kind, cp, (states[j, 0], states[j, 1], states[j, 2], states[j, 3], states[j, 4], states[j, 5])
        )
        j += 1
        if j == m:
            j = 0
    return acc


def law_cost(controller, states, reps: int = 1_000_000) -> float:
    """Seconds per compiled evaluation of ``controller``'s law (one timed loop of ``reps`` calls
    cycling through ``states``, shape (m, 6); includes ~1 ns of loop overhead)."""
    kind, cp = controller_spec(controller)
    states = np.ascontiguousarray(states, dtype=np.float64)
    compile_inlined(_law_loop, (kind, cp, states, 10))
    _law_loop(kind, cp, states, 10)
    t0 = time.perf_counter()
    _law_loop(kind, cp, states, int(reps))
    return (time.perf_counter() - t0) / int(reps)


def _check_cache_locations() -> None:
    for name, path in cache_info()["functions"].items():
        if path is not None and not str(path).startswith(str(CACHE_DIR)):
            warnings.warn(
                f"dipc.engine: numba caches {name} in {path}, not in {CACHE_DIR}; a change to "
                "kernels.py may not invalidate it (run with DIPC_CACHE_DIR set to a writable directory)",
                RuntimeWarning,
                stacklevel=2,
            )
            return


_check_cache_locations()
