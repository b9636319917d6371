"""The simulator's checks of a state, the actuator's saturation and the flush of tiny states."""

from __future__ import annotations

import math

from numba.extending import register_jitable

from ..tables import FALL_ANGLE, STATE_INDEX, Status

__all__ = [
    "FALL_ANGLE",
    "CODE_OK",
    "CODE_FELL",
    "CODE_LEFT_TRACK",
    "CODE_DIVERGED",
    "TINY_STATE",
    "FLUSH_EVERY",
    "flush_due",
    "failure_code",
    "saturate",
    "flush_tiny",
]

#: The codes of :class:`dipc.tables.Status` as plain integers (what the compiled code returns).
CODE_OK = int(Status.OK)
CODE_FELL = int(Status.FELL)
CODE_LEFT_TRACK = int(Status.LEFT_TRACK)
CODE_DIVERGED = int(Status.DIVERGED)

_X0 = STATE_INDEX["x0"]
_PHI1 = STATE_INDEX["phi1"]
_PHI2 = STATE_INDEX["phi2"]

#: A state component smaller than this in magnitude is set to zero once per control period
#: (:func:`flush_tiny`).  A run that decays for thousands of seconds would otherwise reach
#: subnormal numbers (below 2.2e-308), whose arithmetic is some 100 times slower.  The step forms
#: products of up to three state factors (the Coriolis terms) and a few O(1e-3 .. 1e4) constants:
#: from states of at least this size they stay above 1e-250, far from the subnormal range.
TINY_STATE = 1e-80
#: The flush runs after the step of every period ``k`` with ``k % FLUSH_EVERY == 0`` (a power of
#: two: one integer test per period).  In 64 ms even a mode of -100/s shrinks a state of 1e-80 only
#: to ~1e-83, so the products of three state factors stay normal between two flushes.
FLUSH_EVERY = 64


@register_jitable
def flush_due(k):
    """True after the step of period ``k`` where :func:`flush_tiny` runs (``k % FLUSH_EVERY == 0``)."""
    return (k & (FLUSH_EVERY - 1)) == 0


@register_jitable
def failure_code(x, track_limit, fall_angle):
    """The simulator's failure check of a state (a :class:`dipc.tables.Status` code): ``CODE_DIVERGED``
    non-finite, ``CODE_FELL`` a pendulum beyond ``fall_angle`` from upright (:func:`dipc.tasks.fall_angle`:
    ``FALL_ANGLE``, or ``inf`` for no fall check), ``CODE_LEFT_TRACK`` the cart beyond ``track_limit``
    (``<= 0``: no track limit), else ``CODE_OK``."""
    # a sum of finite doubles of this size is finite; any NaN or inf makes it non-finite
    if not math.isfinite(x[0] + x[1] + x[2] + x[3] + x[4] + x[5]):
        return CODE_DIVERGED
    if abs(x[_PHI1]) > fall_angle or abs(x[_PHI2]) > fall_angle:
        return CODE_FELL
    if track_limit > 0.0 and abs(x[_X0]) > track_limit:
        return CODE_LEFT_TRACK
    return CODE_OK


@register_jitable
def saturate(u, u_max):
    """``u`` clipped to ``[-u_max, u_max]``; ``u_max <= 0`` means no saturation."""
    if u_max > 0.0:
        if u > u_max:
            return u_max
        if u < -u_max:
            return -u_max
    return u


@register_jitable
def _flush(v):
    # v * 0.0 keeps the sign of zero; NaN and inf are kept
    return v * 0.0 if abs(v) < TINY_STATE else v


@register_jitable
def flush_tiny(x):
    """The 6-state ``x`` with every component below :data:`TINY_STATE` in magnitude set to (signed) zero.

    A state that never comes that close to zero (every run of the paper's horizons) is returned
    unchanged, bit for bit.
    """
    return _flush(x[0]), _flush(x[1]), _flush(x[2]), _flush(x[3]), _flush(x[4]), _flush(x[5])
