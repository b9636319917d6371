"""Disturbance inside the kernel: the profiles of :mod:`dipc.disturbances` and counter-based noise.

A per-run vector of :data:`DIST_FIELDS` gives ``d(t_k)`` as the sum of the profiles of
:mod:`dipc.disturbances` (the formulas of :mod:`dipc.kernels.disturbance`: ``sinusoid``, ``bias``, ``pulse``) plus white Gaussian
noise ``noise_std * z_k``.  ``z_k`` is counter-based, so it depends only on the run's 64-bit
seed and on ``k`` (never on threads or on the order of runs): the first normal of pair ``k`` of
:func:`dipc.kernels.noise.normal` (SplitMix64 outputs ``2k, 2k+1``, Box-Muller).
"""

from __future__ import annotations

import numpy as np

from ..kernels import noise as _noise
from ..kernels.disturbance import bias_on, pulse_on, sinusoid_at
from .cache import jit

__all__ = ["DIST_FIELDS", "DIST_LEN", "splitmix64", "normal", "disturbance", "disturbance_series"]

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

#: Compiled forms of the generator of :mod:`dipc.kernels.noise` (for Python callers).
splitmix64 = jit()(_noise.splitmix64)
normal = jit()(_noise.normal)


@jit(inline="always")
def disturbance(dp, seed, k, dt):
    """``d(t_k)`` of the disturbance vector ``dp`` (length 0: none)."""
    if dp.shape[0] == 0:
        return 0.0
    t = k * dt
    d = 0.0
    if dp[0] != 0.0:  # dipc.disturbances.sinusoid
        d += sinusoid_at(t, dp[0], dp[1], dp[2])
    if dp[3] != 0.0 and bias_on(t, dp[4]):  # dipc.disturbances.bias
        d += dp[3]
    if dp[5] != 0.0 and pulse_on(t, dp[6], dp[7]):  # dipc.disturbances.pulse
        d += dp[5]
    if dp[8] != 0.0:
        d += dp[8] * _noise.normal(seed, k)
    return d


@jit()
def _disturbance_series(dp, seed, n, dt, out):
    for k in range(n):
        out[k] = disturbance(dp, seed, k, dt)
    return out


def disturbance_series(dp, seed: int, n: int, dt: float) -> np.ndarray:
    """The ``n`` samples ``d(t_k)`` that the batch kernel applies for disturbance vector ``dp``
    and seed ``seed`` (for ``dipc.simulate(..., disturbance=...)``)."""
    dp = np.ascontiguousarray(dp, dtype=np.float64).reshape(-1)
    if dp.size != DIST_LEN:
        raise ValueError(f"disturbance vector must have {DIST_LEN} entries {DIST_FIELDS}, got {dp.size}")
    return _disturbance_series(dp, np.uint64(seed), int(n), float(dt), np.empty(int(n)))
