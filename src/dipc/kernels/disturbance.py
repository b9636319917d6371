"""The actuator-disturbance profiles' formulas, defined once: scalars in the compiled engine, arrays
in :mod:`dipc.disturbances` (the same expressions: ``np.sin`` is libm's ``sin`` under numba, and
the comparisons work on both).  The edge tolerances make a profile that switches on at a control
instant do so at that instant whatever the rounding of ``k dt``."""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

__all__ = ["BIAS_EDGE", "PULSE_EDGE", "sinusoid_at", "bias_on", "pulse_on"]

#: A bias switches on at ``t >= t_on - BIAS_EDGE`` [s].
BIAS_EDGE = 1e-12
#: A pulse is on over ``[t_on - PULSE_EDGE, t_on + width - PULSE_EDGE)`` [s].
PULSE_EDGE = 1e-9


@register_jitable
def sinusoid_at(t, amplitude, freq, phase):
    """``amplitude sin(2 pi freq t + phase)``."""
    return amplitude * np.sin(2.0 * np.pi * freq * t + phase)


@register_jitable
def bias_on(t, t_on):
    """Whether a bias switched on at ``t_on`` acts at ``t``."""
    return t >= t_on - BIAS_EDGE


@register_jitable
def pulse_on(t, t_on, width):
    """Whether a pulse over ``[t_on, t_on + width)`` acts at ``t``."""
    return (t >= t_on - PULSE_EDGE) & (t < t_on + width - PULSE_EDGE)
