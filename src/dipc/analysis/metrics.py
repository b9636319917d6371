"""Performance metrics of a closed-loop run: the one numpy implementation of ``docs/metrics.md``.

Conventions (``docs/metrics.md`` is the authoritative definition, this module implements it):
samples ``t_k``, ``k = 0..N`` (both ends included), signal ``y_k`` with reference 0, force
``u_k`` held over ``[t_k, t_k+1)`` for ``k = 0..N-1`` (the last entry of ``SimResult.u`` is not
applied and is ignored).  Interval widths are ``dt_k = t_{k+1} - t_k`` (``dt`` for dipc's uniform
grid).

Undefined values are ``None`` (a signal that never settles) or ``nan`` (the normalisation of a
constant non-zero signal); the reproduction writes both as empty CSV cells.

Functions on arrays: :func:`nmae`, :func:`nrmse`, :func:`iae`, :func:`ise`, :func:`itae`,
:func:`peak`, :func:`overshoot`, :func:`undershoot`, :func:`settling_time`,
:func:`signal_metrics`, :func:`force_metrics`; on a :class:`dipc.SimResult`: :func:`run_metrics`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..tables import DEFAULT_BANDS, FORCE_METRICS, SIGNAL_METRICS, SIGNALS, STATE_INDEX
from ..tables import metric_names as _table_metric_names

__all__ = [
    "DEFAULT_BANDS",
    "SIGNALS",
    "SIGNAL_METRICS",
    "FORCE_METRICS",
    "metric_names",
    "nmae",
    "nrmse",
    "iae",
    "ise",
    "itae",
    "peak",
    "overshoot",
    "undershoot",
    "settling_time",
    "signal_metrics",
    "force_metrics",
    "run_metrics",
    "truncate",
]


def _arr(y) -> np.ndarray:
    a = np.asarray(y, dtype=np.float64).reshape(-1)
    if a.size == 0:
        raise ValueError("metric of an empty signal")
    return a


def _range_normalised(value: float, y: np.ndarray) -> float:
    span = float(np.max(y) - np.min(y))
    if span > 0.0:
        return value / span
    return 0.0 if not np.any(y) else math.nan


def nmae(y) -> float:
    """Paper eq. (26), reference 0: ``mean_k |y_k| / (max y - min y)`` over all samples.

    0 for an identically zero signal, ``nan`` for a constant non-zero one.

    >>> nmae([0.0, 1.0, 0.0, -1.0])   # mean |y| = 0.5, range = 2
    0.25
    """
    y = _arr(y)
    return _range_normalised(float(np.mean(np.abs(y))), y)


def nrmse(y) -> float:
    """Paper eq. (27), reference 0: ``sqrt(mean_k y_k^2) / (max y - min y)`` over all samples.

    >>> nrmse([0.0, 1.0, 0.0, -1.0])  # rms = sqrt(0.5), range = 2
    0.3535533905932738
    """
    y = _arr(y)
    return _range_normalised(float(np.sqrt(np.mean(y * y))), y)


def _widths(t: np.ndarray, n: int) -> np.ndarray:
    t = _arr(t)
    if t.size != n:
        raise ValueError(f"t and y must have the same length, got {t.size} and {n}")
    return np.diff(t)


def iae(t, y) -> float:
    """``sum_{k<N} |y_k| dt_k`` (left rectangle rule, matching the zero-order hold)."""
    y = _arr(y)
    return float(np.sum(np.abs(y[:-1]) * _widths(t, y.size)))


def ise(t, y) -> float:
    """``sum_{k<N} y_k^2 dt_k``."""
    y = _arr(y)
    return float(np.sum(y[:-1] ** 2 * _widths(t, y.size)))


def itae(t, y) -> float:
    """``sum_{k<N} t_k |y_k| dt_k``."""
    y = _arr(y)
    tt = _arr(t)
    return float(np.sum(tt[:-1] * np.abs(y[:-1]) * _widths(tt, y.size)))


def peak(y) -> float:
    """``max_k |y_k|``."""
    return float(np.max(np.abs(_arr(y))))


def _start_sign(y: np.ndarray) -> float:
    nz = np.flatnonzero(y)
    return 0.0 if nz.size == 0 else float(np.sign(y[nz[0]]))


def overshoot(y) -> float:
    """Excursion past the reference 0 on the side opposite the start.

    ``sigma = sign(y_0)`` (or the sign of the first non-zero sample when ``y_0 = 0``);
    ``max(0, max_k(-sigma y_k))``; 0 for an identically zero signal.

    >>> overshoot([1.0, 0.2, -0.3, 0.1])
    0.3
    """
    y = _arr(y)
    sigma = _start_sign(y)
    if sigma == 0.0:
        return 0.0
    return float(max(0.0, np.max(-sigma * y)))


def undershoot(y) -> float:
    """Excursion *away* from the reference beyond the start (a wrong-way response).

    With ``sigma`` as in :func:`overshoot`: ``max(0, max_k(sigma y_k) - sigma y_0)``.  For a
    signal starting at 0 (the cart) this is its first swing; 0 for an identically zero signal.
    (An addition to ``docs/metrics.md``, defined in ``docs/reproduction.md``.)

    >>> undershoot([0.1, 0.3, -0.2, 0.0])
    0.19999999999999998
    """
    y = _arr(y)
    sigma = _start_sign(y)
    if sigma == 0.0:
        return 0.0
    return float(max(0.0, np.max(sigma * y) - sigma * y[0]))


def settling_time(t, y, band: float) -> float | None:
    """``t_{j+1}`` for the last index ``j`` with ``|y_j| > band``.

    0 if no sample is outside the band; ``None`` (*not settled*) if the last sample is outside.

    >>> settling_time([0.0, 1.0, 2.0, 3.0], [1.0, 0.5, 0.001, 0.0], 0.01)
    2.0
    """
    y = _arr(y)
    tt = _arr(t)
    if tt.size != y.size:
        raise ValueError(f"t and y must have the same length, got {tt.size} and {y.size}")
    if not (math.isfinite(band) and band >= 0):
        raise ValueError(f"band must be a non-negative finite number, got {band!r}")
    out = np.flatnonzero(np.abs(y) > band)
    if out.size == 0:
        return 0.0
    j = int(out[-1])
    if j == y.size - 1:
        return None
    return float(tt[j + 1])


def signal_metrics(t, y, band: float) -> dict[str, float | None]:
    """Every per-signal metric of :data:`SIGNAL_METRICS` (unsuffixed keys)."""
    return {
        "nmae": nmae(y),
        "nrmse": nrmse(y),
        "iae": iae(t, y),
        "ise": ise(t, y),
        "itae": itae(t, y),
        "peak": peak(y),
        "overshoot": overshoot(y),
        "undershoot": undershoot(y),
        "settling": settling_time(t, y, band),
    }


def force_metrics(t, u) -> dict[str, float]:
    """``peak_u = max_{k<N} |u_k|``, ``effort = sum_{k<N} u_k^2 dt_k`` and
    ``chattering = sum_{k=1}^{N-1} |u_k - u_{k-1}| / (t_N - t_0)`` [N/s].

    ``u`` has one entry per sample (``u[N]`` is ignored).  A run of a single sample has no
    applied force: all three are 0.
    """
    u = _arr(u)
    tt = _arr(t)
    if tt.size != u.size:
        raise ValueError(f"t and u must have the same length, got {tt.size} and {u.size}")
    if u.size < 2:
        return {"peak_u": 0.0, "effort": 0.0, "chattering": 0.0}
    ua = u[:-1]
    duration = float(tt[-1] - tt[0])
    tv = float(np.sum(np.abs(np.diff(ua)))) if ua.size > 1 else 0.0
    return {
        "peak_u": float(np.max(np.abs(ua))),
        "effort": float(np.sum(ua * ua * np.diff(tt))),
        "chattering": tv / duration if duration > 0 else 0.0,
    }


def metric_names(signals=SIGNALS, settling_only=()) -> list[str]:
    """Column names of :func:`run_metrics`, in order (:func:`dipc.tables.metric_names`, with the
    settling-only states inserted before the force metrics)."""
    names = _table_metric_names(tuple(signals))
    k = len(names) - len(FORCE_METRICS)
    return names[:k] + [f"settling_{s}" for s in settling_only] + names[k:]


def truncate(result, t_end: float):
    """The run restricted to ``t <= t_end`` (same states as a run simulated to ``t_end``)."""
    import dataclasses

    k = int(np.searchsorted(result.t, t_end + 1e-9 * max(1.0, t_end), side="right"))
    k = max(1, k)
    return dataclasses.replace(result, t=result.t[:k], x=result.x[:k], u=result.u[:k], u_cmd=result.u_cmd[:k])


def run_metrics(
    result, bands: Mapping[str, float] = DEFAULT_BANDS, settling_bands: Mapping[str, float] | None = None
) -> dict[str, Any]:
    """All metrics of a :class:`dipc.SimResult`, keyed ``metric_signal`` plus the force metrics.

    ``bands``: the signals given the full metric set (default ``x0, phi1, phi2``) and their
    settling bands.  ``settling_bands``: further states (e.g. ``x0_dot``) given only a settling
    time.  A failed run is measured over the samples up to the failure (the caller reports its
    status beside the numbers).
    """
    out: dict[str, Any] = {}
    t = result.t
    for s, band in bands.items():
        for m, v in signal_metrics(t, result.x[:, STATE_INDEX[s]], band).items():
            out[f"{m}_{s}"] = v
    for s, band in (settling_bands or {}).items():
        out[f"settling_{s}"] = settling_time(t, result.x[:, STATE_INDEX[s]], band)
    out.update(force_metrics(t, result.u))
    return out
