"""The simulator's checks of a state and the actuator's saturation, as scalar kernels."""

from __future__ import annotations

import math

from numba.extending import register_jitable

__all__ = ["FALL_ANGLE", "failure_code", "saturate"]


#: A pendulum beyond this angle from upright [rad] counts as fallen.
FALL_ANGLE = math.pi / 2


@register_jitable
def failure_code(x, track_limit):
    """The simulator's failure check of a state: 0 ok, 1 a pendulum beyond ``FALL_ANGLE``,
    2 the cart beyond ``track_limit`` (``<= 0``: no track limit), 3 non-finite."""
    # a sum of finite doubles of this size is finite; any NaN or inf makes it non-finite
    if not math.isfinite(x[0] + x[1] + x[2] + x[3] + x[4] + x[5]):
        return 3
    if abs(x[2]) > FALL_ANGLE or abs(x[4]) > FALL_ANGLE:
        return 1
    if track_limit > 0.0 and abs(x[0]) > track_limit:
        return 2
    return 0


@register_jitable
def saturate(u, u_max):
    """``u`` clipped to ``[-u_max, u_max]``; ``u_max <= 0`` means no saturation."""
    if u_max > 0.0:
        if u > u_max:
            return u_max
        if u < -u_max:
            return -u_max
    return u
