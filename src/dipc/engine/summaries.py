"""On-the-fly metrics of ``docs/metrics.md``: accumulators folded sample by sample, and the summary row.

The metric names come from :mod:`dipc.tables`; the values equal those of
:func:`dipc.analysis.metrics.run_metrics` for the default signals (tested).
"""

from __future__ import annotations

import math

import numpy as np

from .. import kernels
from ..tables import FORCE_METRICS, SIGNAL_METRICS, STATE_NAMES, metric_names
from .cache import jit

__all__ = [
    "SIGNAL_METRICS",
    "FORCE_METRICS",
    "metric_names",
    "SUMMARY_FIELDS",
    "NSUMMARY",
    "METRIC0",
    "X_FINAL0",
    "acc_init",
    "acc_update",
    "acc_write",
    "u_update",
    "write_summary",
    "summary_of_run",
]

#: Columns of a summary row: status code, k_last, t_end, final state, then :func:`metric_names`.
SUMMARY_FIELDS = ("code", "k_last", "t_end", *STATE_NAMES, *metric_names())
NSUMMARY = len(SUMMARY_FIELDS)
#: Column of the first metric.
METRIC0 = SUMMARY_FIELDS.index(metric_names()[0])
#: Column of the first final-state entry.
X_FINAL0 = SUMMARY_FIELDS.index(STATE_NAMES[0])


@jit(inline="always")
def acc_init(y0):
    """Accumulators ``(sum|y|, sum y^2, sum k|y|, max y, min y, sigma, last k outside the band, y_0)``."""
    return 0.0, 0.0, 0.0, -np.inf, np.inf, 0.0, -1, y0


@jit(inline="always")
def acc_update(A, y, k, band):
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


@jit(inline="always")
def acc_write(A, y_last, K, dt, summ, o):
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


@jit(inline="always")
def u_update(k, ua, u_peak, u_eff, u_tv, u_prev, dt):
    """Fold the applied force ``ua`` of period ``k`` into ``(peak |u|, sum u^2 dt, sum |du|, u_prev)``."""
    if k > 0:
        u_tv += abs(ua - u_prev)
    a = abs(ua)
    if a > u_peak or a != a:
        u_peak = a
    return u_peak, u_eff + ua * ua * dt, u_tv, ua


@jit(inline="always")
def write_summary(code, K, x, A0, A1, A2, u_peak, u_eff, u_tv, dt, summ):
    """A summary row (:data:`SUMMARY_FIELDS`) of a run that ended at sample ``K`` in state ``x``."""
    summ[0] = code
    summ[1] = K
    summ[2] = K * dt
    for i in range(6):
        summ[3 + i] = x[i]
    acc_write(A0, x[0], K, dt, summ, METRIC0)
    acc_write(A1, x[2], K, dt, summ, METRIC0 + 9)
    acc_write(A2, x[4], K, dt, summ, METRIC0 + 18)
    o = METRIC0 + 27
    if K == 0:
        summ[o] = 0.0
        summ[o + 1] = 0.0
        summ[o + 2] = 0.0
    else:
        summ[o] = u_peak
        summ[o + 1] = u_eff
        summ[o + 2] = u_tv / (K * dt)


@jit()
def summary_of_run(xs, us, code, K, dt, bands, summ):
    """The summary row of a recorded run (every sample: ``xs`` rows ``0 .. K``, ``us`` the applied
    force of the periods ``0 .. K-1``), folded in the order :func:`dipc.engine.single.run_one` folds
    it, so a run of the numpy loop gets the compiled run's summary (the runs of a batch whose law numba
    cannot compile, :mod:`dipc.sim.batch_numpy`)."""
    A0 = acc_init(xs[0, 0])
    A1 = acc_init(xs[0, 2])
    A2 = acc_init(xs[0, 4])
    for k in range(K + 1):
        A0 = acc_update(A0, xs[k, 0], k, bands[0])
        A1 = acc_update(A1, xs[k, 2], k, bands[1])
        A2 = acc_update(A2, xs[k, 4], k, bands[2])
    u_peak = 0.0
    u_eff = 0.0
    u_tv = 0.0
    u_prev = 0.0
    for k in range(K):
        u_peak, u_eff, u_tv, u_prev = u_update(k, us[k], u_peak, u_eff, u_tv, u_prev, dt)
    x = (xs[K, 0], xs[K, 1], xs[K, 2], xs[K, 3], xs[K, 4], xs[K, 5])
    write_summary(code, K, x, A0, A1, A2, u_peak, u_eff, u_tv, dt, summ)
