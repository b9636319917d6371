"""The sensor's generator and trigonometry: the ziggurat normals (tables, distribution, the same
numbers from Python and compiled code), the noise blocks of the compiled loop, and the sines and
cosines of the measured angles against libm."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy import stats

from dipc import Realism, kernels
from dipc.kernels import noise

SEED = np.uint64(0x1234_5678_9ABC_DEF0)


@njit(cache=False)
def _draws(seed, j0, n):
    out = np.empty(n)
    for j in range(n):
        out[j] = noise.gauss(seed, j0 + j)
    return out


def test_ziggurat_tables_have_equal_layers():
    X, F = noise.ziggurat_tables()
    assert X[1] == noise.ZIG_R and X[256] == 0.0 and np.all(np.diff(X) < 0)
    areas = X[1:256] * (F[2:257] - F[1:256])  # layers 1..255: rectangles [0, X_i] x [f(X_i), f(X_i+1)]
    np.testing.assert_allclose(areas, noise.ZIG_V, rtol=1e-12)
    base = noise.ZIG_R * F[1] + math.sqrt(math.pi / 2) * math.erfc(noise.ZIG_R / math.sqrt(2))
    assert abs(base - noise.ZIG_V) < 1e-17  # layer 0: the strip up to r plus the tail
    assert abs(noise.ZIG_V / X[255] + F[255] - 1.0) < 1e-13  # the recursion closes at the top


def test_ziggurat_draws_are_standard_normal():
    z = _draws(SEED, 0, 2_000_000)
    assert stats.kstest(z, "norm").pvalue > 1e-3
    assert abs(z.mean()) < 4 / math.sqrt(z.size) and abs(z.std() - 1) < 4 / math.sqrt(2 * z.size)
    for a in (2.0, 3.0, 3.6541528853610088, 4.0):  # the tail beyond r is Marsaglia's exponential rejection
        p = 2 * stats.norm.sf(a)
        k = int(np.sum(np.abs(z) > a))
        assert abs(k - p * z.size) < 5 * math.sqrt(p * z.size) + 3, (a, k, p * z.size)
    assert abs(np.mean(z > 0) - 0.5) < 4 * 0.5 / math.sqrt(z.size)


def test_ziggurat_python_equals_compiled_edge_cases_included():
    n = 20_000
    compiled = _draws(SEED, 10**12, n)
    with np.errstate(over="ignore"):
        py = np.array([noise.gauss(SEED, np.uint64(10**12 + j)) for j in range(n)])
        X, _ = noise.ziggurat_tables()
        r = [noise.splitmix64(SEED, np.uint64(10**12 + j)) for j in range(n)]
    fast = np.array(
        [float(v >> np.uint64(11)) * 2.0**-53 * X[int(v & np.uint64(255))] < X[int(v & np.uint64(255)) + 1] for v in r]
    )
    p = np.mean(X[1:257] / X[:256])  # the fast path's probability, 98.5 % (documented)
    assert abs(p - 0.985) < 5e-4 and abs(fast.mean() - p) < 4 * math.sqrt(p * (1 - p) / n)
    assert (~fast).sum() > 50  # the wedge/tail path is exercised
    assert py.tobytes() == compiled.tobytes()


def test_ziggurat_fast_path_is_the_documented_draw_bit_for_bit():
    """The common case is ``(-1)^bit8 u X_i`` (module docstring); the sign comes from a table of
    the 256 edges and their negatives (index: bits 0-8), which gives the same bits: ``u (-X) =
    -(u X)`` exactly, and the accept test ``|z| < X_{i+1}`` is the test of ``u X_i``."""
    n = 200_000
    z = _draws(SEED, 7, n)
    j = np.arange(7, 7 + n, dtype=np.uint64)
    with np.errstate(over="ignore"):  # SplitMix64 of the module docstring, vectorised
        v = SEED + (j + np.uint64(1)) * np.uint64(0x9E3779B97F4A7C15)
        v = (v ^ (v >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        v = (v ^ (v >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        r = v ^ (v >> np.uint64(31))
    X, _ = noise.ziggurat_tables()
    i = (r & np.uint64(255)).astype(np.int64)
    a = (r >> np.uint64(11)).astype(np.float64) * 2.0**-53 * X[i]
    fast = a < X[i + 1]
    ref = np.where((r & np.uint64(256)) != 0, -a, a)
    assert fast.mean() > 0.98 and (~fast).sum() > 1000
    assert z[fast].tobytes() == ref[fast].tobytes()


def test_noise_block_rows_are_the_samples():
    rp = Realism(noise_std=[1e-3, 0.0, 2e-3, 3e-3, 0.0, 4e-3]).packed(1e-3)
    with np.errstate(over="ignore"):
        ss = kernels.sensor_seed(np.uint64(7))
        block = kernels.noise_block(ss, 128, rp, np.zeros((kernels.NOISE_BLOCK, 6)))
        for i in (0, 5, kernels.NOISE_BLOCK - 1):
            assert tuple(block[i]) == kernels.sensor_noise(ss, 128 + i, rp)
        refill = kernels.noise_block(ss, 192, rp, block.copy())  # the next block, over this one
        for i in (0, kernels.NOISE_BLOCK - 1):
            assert tuple(refill[i]) == kernels.sensor_noise(ss, 192 + i, rp)
    assert np.all(block[:, [1, 4]] == 0.0) and np.all(block[:, [0, 2, 3, 5]] != 0.0)


def test_measured_trig_equals_libm():
    rng = np.random.default_rng(3)
    for _ in range(2000):
        a1, a2 = rng.uniform(-1.5, 1.5, 2)
        x = (0.0, 0.0, a1, 0.0, a2, 0.0)
        big = rng.random() < 0.2
        d = rng.uniform(-0.3, 0.3, 2) if big else rng.uniform(-1, 1, 2) * kernels.MEASURED_OFFSET_MAX * 0.999
        p1, p2 = a1 + d[0], a2 + d[1]
        t = kernels.measured_trig(math.sin(a1), math.cos(a1), math.sin(a2), math.cos(a2), x, p1, p2)
        ref = (math.sin(p1), math.cos(p1), math.sin(p2), math.cos(p2))
        if big and max(abs(p1 - a1), abs(p2 - a2)) >= kernels.MEASURED_OFFSET_MAX:
            assert t == ref  # libm where an offset is large
        else:
            np.testing.assert_allclose(t, ref, rtol=0, atol=4e-16)
