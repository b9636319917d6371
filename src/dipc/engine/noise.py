"""Disturbance inside the kernel: the profiles of :mod:`dipc.disturbances` and counter-based noise.

A per-run vector of :data:`DIST_FIELDS` gives ``d(t_k)`` as the sum of the profiles of
:mod:`dipc.disturbances` (same formulas: ``sinusoid``, ``bias``, ``pulse``) plus white Gaussian
noise ``noise_std * z_k``.  ``z_k`` is counter-based, so it depends only on the run's 64-bit
seed and on ``k`` (never on threads or on the order of runs): with ``r_j`` the ``j``-th output
(0-based) of SplitMix64 seeded with ``seed`` (``r_j = mix64(seed + (j + 1) * 0x9E3779B97F4A7C15)``),
``u1 = ((r_2k >> 11) + 0.5) / 2**53``, ``u2 = (r_{2k+1} >> 11) / 2**53`` and
``z_k = sqrt(-2 ln u1) cos(2 pi u2)`` (Box-Muller).
"""

from __future__ import annotations

import math

import numpy as np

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

_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TWO53 = 1.0 / 9007199254740992.0


@jit(inline="always")
def splitmix64(seed, j):
    """The ``j``-th (0-based) output of SplitMix64 seeded with ``seed`` (uint64)."""
    z = np.uint64(seed) + (np.uint64(j) + np.uint64(1)) * _GAMMA
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@jit(inline="always")
def normal(seed, k):
    r1 = splitmix64(seed, 2 * k)
    r2 = splitmix64(seed, 2 * k + 1)
    u1 = (float(r1 >> np.uint64(11)) + 0.5) * _TWO53
    u2 = float(r2 >> np.uint64(11)) * _TWO53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@jit(inline="always")
def disturbance(dp, seed, k, dt):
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
        d += dp[8] * normal(seed, k)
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
