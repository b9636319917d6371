"""Statistics of success counts: the Wilson score interval."""

from __future__ import annotations

import math

__all__ = ["wilson_interval", "Z95"]

#: Two-sided 95 % quantile of the standard normal distribution.
Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval ``(low, high)`` of a binomial proportion ``successes / n``.

    ``p = k/n``, centre ``(p + z^2/(2n)) / (1 + z^2/n)``, half-width
    ``z sqrt(p(1-p)/n + z^2/(4 n^2)) / (1 + z^2/n)``; unlike the normal approximation it stays
    inside ``[0, 1]`` and is not empty at ``k = 0`` or ``k = n``.
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    if int(successes) != successes or not 0 <= successes <= n:
        raise ValueError(f"successes must be an integer in [0, n], got {successes!r}")
    n = int(n)
    p = successes / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, min(p, centre - half))
    hi = 1.0 if successes == n else min(1.0, max(p, centre + half))
    return lo, hi
