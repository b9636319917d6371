"""The run arguments shared by :func:`dipc.simulate` and :func:`dipc.simulate_batch`, checked once.

Every check raises ``ValueError`` with a message that names the argument.  Booleans are not
numbers here (``substeps=True`` is an error), and neither are strings (``u_max='5'``).

Bounded runs: before it allocates, a run computes how many floats it will store
(:func:`check_storage`); above :data:`MAX_STORED_FLOATS` it is refused with a message that says
how much it would need and which option reduces it.
"""

from __future__ import annotations

import numbers

import numpy as np

from ..params import check_finite

__all__ = [
    "Note",
    "MAX_STORED_FLOATS",
    "MAX_STEPS",
    "check_number",
    "check_horizon",
    "check_count",
    "check_limit",
    "check_seed",
    "check_storage",
    "recorded_samples",
    "BACKENDS",
    "check_backend",
]


class Note(UserWarning):
    """Something a user should know that changes no number: the command line prints it as one
    ``note:`` line (a law that numba cannot compile, run on the numpy path, say)."""


#: The most float64 values one call may store (trajectories and per-sample inputs): 2e8 floats,
#: 1.6 GB.  A run that needs more is refused before it allocates (:func:`check_storage`).
MAX_STORED_FLOATS = 2e8
#: The most control periods of one run (``t_final / dt``): sample indices and times stay exact.
MAX_STEPS = 2**53
#: The values of ``backend``.
BACKENDS = ("auto", "compiled", "numpy")


def check_number(name: str, value) -> float:
    """``value`` as a finite float; bools, strings and other types are errors naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    return check_finite(name, value)


def check_horizon(t_final, dt) -> int:
    """The number of control periods ``n = round(t_final / dt)``: both positive and finite,
    ``n >= 1``, ``t_final`` a whole number of ``dt`` and ``n <= MAX_STEPS``."""
    for name, v in (("t_final", t_final), ("dt", dt)):
        if not check_number(name, v) > 0:
            raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    ratio = float(t_final) / float(dt)
    if not ratio <= MAX_STEPS:  # also catches an overflow to inf
        raise ValueError(
            f"t_final / dt = {ratio:.3g} control periods is more than one run can take ({MAX_STEPS:.3g}); "
            "shorten t_final or lengthen dt"
        )
    n = int(round(ratio))
    if n < 1:
        raise ValueError(f"t_final ({t_final}) must be at least one control period dt ({dt})")
    if abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise ValueError(f"t_final ({t_final}) must be a whole number of control periods dt ({dt})")
    return n


def check_count(name: str, value, minimum: int = 1) -> int:
    """An integer ``>= minimum`` (not a bool, not a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_limit(name: str, value) -> float | None:
    """``None`` (no limit) or a positive finite number (``u_max``, ``track_limit``)."""
    if value is None:
        return None
    v = check_number(name, value)
    if not v > 0:
        raise ValueError(f"{name} must be a positive finite number or None, got {value!r}")
    return v


def check_seed(value) -> int | None:
    """``None`` or a 64-bit unsigned integer (a run's noise seed)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= value < 2**64:
        raise ValueError(f"seed must be an integer in [0, 2**64), got {value!r}")
    return int(value)


def check_storage(floats: float, hint: str) -> None:
    """Refuse a run that would store more than :data:`MAX_STORED_FLOATS` floats; ``hint`` names
    the options that reduce it."""
    if floats > MAX_STORED_FLOATS:
        raise ValueError(
            f"this run would store {floats:.3g} floats ({floats * 8 / 1e9:.3g} GB), more than the limit of "
            f"{MAX_STORED_FLOATS:.3g} ({MAX_STORED_FLOATS * 8 / 1e9:.3g} GB, dipc.runargs.MAX_STORED_FLOATS); {hint}"
        )


def check_backend(backend, method=None) -> str:
    """The backend from ``backend`` and the deprecated keyword ``method`` (one release)."""
    if method is not None:
        import warnings

        warnings.warn(
            "the keyword method= of dipc.simulate is renamed backend= (method= goes in the next release)",
            DeprecationWarning,
            stacklevel=3,
        )
        if method not in BACKENDS:
            raise ValueError(f"method (now backend) must be 'auto', 'compiled' or 'numpy', got {method!r}")
        if backend not in ("auto", method):
            raise ValueError(f"backend={backend!r} and the deprecated method={method!r} disagree; give backend only")
        backend = method
    if backend not in BACKENDS:
        raise ValueError(f"backend must be 'auto', 'compiled' or 'numpy', got {backend!r}")
    return backend


def recorded_samples(k_last: int, every: int) -> np.ndarray:
    """Indices of the samples a run that ended at sample ``k_last`` stores with ``record_every =
    every``: ``0, every, 2 every, ...`` up to ``k_last``, and ``k_last`` itself (always the last)."""
    idx = np.arange(0, k_last + 1, every)
    return idx if k_last % every == 0 else np.append(idx, k_last)
