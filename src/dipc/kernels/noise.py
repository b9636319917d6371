"""The counter-based Gaussian generators of the in-kernel disturbance and of the sensor noise.

``r_j`` is the ``j``-th output (0-based) of SplitMix64 seeded with ``seed``
(``r_j = mix64(seed + (j + 1) * 0x9E3779B97F4A7C15)``).  A draw depends only on the seed and its
index, never on threads or the order of runs.

:func:`normal` (the disturbance's white noise, ``z_k``): Box-Muller on the uniforms
``u1 = ((r_2k >> 11) + 0.5) / 2**53``, ``u2 = (r_{2k+1} >> 11) / 2**53``,
``z_k = sqrt(-2 ln u1) cos(2 pi u2)``.

:func:`gauss` (the sensor noise) is a second, faster counter-based normal: the ziggurat method of
Marsaglia and Tsang (2000, "The Ziggurat Method for Generating Random Variables", J. Stat. Softw.
5(8)) with 256 layers, driven by ``r = r_j``: bits 0-7 pick the layer ``i``, bit 8 the sign and
bits 11-63 the uniform ``u``; ``|z| = u X_i`` is accepted at once when ``|z| < X_{i+1}`` (98.5 %
of draws: no libm call), otherwise by the wedge or tail test of the paper with further uniforms
from SplitMix64 seeded with ``r`` itself (outputs 0, 1, 2, ...), so draw ``j`` still depends only
on ``(seed, j)``.  The layer table comes from the paper's construction (:func:`ziggurat_tables`).

Plain Python that numba compiles (``register_jitable``); called from Python the uint64 arithmetic
wraps as it must, with numpy's overflow warning, so Python callers wrap it in
``numpy.errstate(over="ignore")``.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

__all__ = ["splitmix64", "normal", "gauss", "ziggurat_tables", "ZIG_R", "ZIG_V"]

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
    """The in-kernel disturbance's ``z_k`` (Box-Muller on outputs ``2k, 2k + 1``)."""
    u1, u2 = _uniforms(seed, k)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


#: The ziggurat's base-strip edge ``r`` (Marsaglia and Tsang 2000, N = 256) and the common area of
#: its 256 layers under the unnormalised density ``f(x) = exp(-x^2 / 2)``:
#: ``v = r f(r) + sqrt(pi / 2) erfc(r / sqrt 2)`` (the paper's 0.00492867323399, to double precision;
#: with it the recursion of :func:`ziggurat_tables` closes at the top to 1e-14, tested).
ZIG_R = 3.6541528853610088
ZIG_V = ZIG_R * math.exp(-0.5 * ZIG_R * ZIG_R) + math.sqrt(0.5 * math.pi) * math.erfc(ZIG_R / math.sqrt(2.0))


def ziggurat_tables() -> tuple[np.ndarray, np.ndarray]:
    """``(X, Fx)``, 257 entries each: the layer edges ``X_0 = v / f(r) > X_1 = r > ... > X_255 >
    X_256 = 0`` from ``X_{i+1} = sqrt(-2 ln(v / X_i + f(X_i)))``, and ``Fx_i = f(X_i)``.  Layer ``i``
    is the rectangle ``[0, X_i] x [f(X_i), f(X_{i+1})]`` of area ``v`` (layer 0: the strip under
    ``f`` up to ``r`` plus the tail beyond it)."""
    X = np.empty(257)
    X[0] = ZIG_V / math.exp(-0.5 * ZIG_R * ZIG_R)
    X[1] = ZIG_R
    for i in range(1, 255):
        X[i + 1] = math.sqrt(-2.0 * math.log(ZIG_V / X[i] + math.exp(-0.5 * X[i] * X[i])))
    X[256] = 0.0
    return X, np.exp(-0.5 * X * X)


_ZX, _ZF = ziggurat_tables()
_ZX.setflags(write=False)
_ZF.setflags(write=False)
_M8 = np.uint64(0xFF)
_M9 = np.uint64(0x1FF)
#: The layer edges ``X_0 .. X_255`` and their negatives, times ``2^-53``, indexed by bits 0-8 of the
#: draw (the layer and the sign): ``u X_i`` with ``u = (r >> 11) 2^-53`` is ``(r >> 11) (2^-53 X_i)``
#: exactly (a power of two scales without rounding) and ``u (-X_i) = -(u X_i)``, so the signed draw
#: is one product and the accept test ``|z| < X_{i+1}``: the same bits as the uniform times the edge
#: with the sign applied afterwards (tested), in fewer instructions.
_ZXS = np.concatenate([_ZX[:256], -_ZX[:256]]) * _TWO53
_ZXS.setflags(write=False)
_B8 = np.uint64(256)


@register_jitable
def _unit(r):
    """A uniform in [0, 1) from the top 53 bits of ``r``."""
    return float(r >> np.uint64(11)) * _TWO53


@register_jitable
def gauss(seed, j):
    """The ``j``-th standard normal of stream ``seed`` by the 256-layer ziggurat (module docstring)."""
    r = splitmix64(seed, j)
    z = float(r >> np.uint64(11)) * _ZXS[np.int64(r & _M9)]  # _unit(r) times the signed edge
    if abs(z) < _ZX[np.int64(r & _M8) + 1]:  # inside the layer's rectangle under f: the common case
        return z
    return _gauss_edge(r)


@register_jitable
def _gauss_edge(r):
    """The ziggurat's rare cases for the draw ``r`` (the wedge, the tail, a rejection): further
    uniforms from SplitMix64 seeded with ``r``."""
    key = r
    m = 0
    while True:
        i = np.int64(r & _M8)
        z = _unit(r) * _ZX[i]
        neg = (r & _B8) != np.uint64(0)
        if z < _ZX[i + 1]:
            return -z if neg else z
        if i == 0:  # the tail beyond r: Marsaglia's exponential rejection
            while True:
                a = -math.log(1.0 - _unit(splitmix64(key, m))) / ZIG_R
                b = -math.log(1.0 - _unit(splitmix64(key, m + 1)))
                m += 2
                if b + b > a * a:
                    z = ZIG_R + a
                    return -z if neg else z
        y = _ZF[i] + _unit(splitmix64(key, m)) * (_ZF[i + 1] - _ZF[i])
        m += 1
        if y < math.exp(-0.5 * z * z):  # the wedge between the rectangle and f
            return -z if neg else z
        r = splitmix64(key, m)  # rejected: a fresh draw
        m += 1
