"""The counter-based Gaussian generator shared by the in-kernel disturbance and the sensor noise.

``r_j`` is the ``j``-th output (0-based) of SplitMix64 seeded with ``seed``
(``r_j = mix64(seed + (j + 1) * 0x9E3779B97F4A7C15)``); pair ``p`` of uniforms is
``u1 = ((r_2p >> 11) + 0.5) / 2**53``, ``u2 = (r_{2p+1} >> 11) / 2**53``, and Box-Muller gives
the two normals ``sqrt(-2 ln u1) cos(2 pi u2)`` and ``sqrt(-2 ln u1) sin(2 pi u2)``.  A draw depends
only on the seed and its index, never on threads or the order of runs.

Plain Python that numba compiles (``register_jitable``); called from Python the uint64 arithmetic
wraps as it must, with numpy's overflow warning, so Python callers wrap it in
``numpy.errstate(over="ignore")``.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

__all__ = ["splitmix64", "normal", "normal_pair"]

_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TWO53 = 1.0 / 9007199254740992.0


@register_jitable
def splitmix64(seed, j):
    """The ``j``-th (0-based) output of SplitMix64 seeded with ``seed`` (uint64)."""
    z = np.uint64(seed) + (np.uint64(j) + np.uint64(1)) * _GAMMA
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@register_jitable
def _uniforms(seed, p):
    r1 = splitmix64(seed, 2 * p)
    r2 = splitmix64(seed, 2 * p + 1)
    u1 = (float(r1 >> np.uint64(11)) + 0.5) * _TWO53
    u2 = float(r2 >> np.uint64(11)) * _TWO53
    return u1, u2


@register_jitable
def normal(seed, k):
    """The first normal of pair ``k`` (the in-kernel disturbance's ``z_k``)."""
    u1, u2 = _uniforms(seed, k)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@register_jitable
def normal_pair(seed, p):
    """Both normals of pair ``p``."""
    u1, u2 = _uniforms(seed, p)
    r = math.sqrt(-2.0 * math.log(u1))
    a = 2.0 * math.pi * u2
    return r * math.cos(a), r * math.sin(a)
