"""The actuator: a first-order lag with an optional slew-rate limit between the command and the force.

``tau_u du/dt = u_c - u`` with ``|du/dt| <= du_max``, the (saturated) command ``u_c`` held over the
control period (ZOH).  The equation is linear with a held input, so it is solved exactly
(:func:`actuator_at`), and the plant's RK4 step takes the force at its stage times ``0, h/2, h``
(:func:`dipc.kernels.integrator.rk4_stages` with ``u1, u2, u4``): the applied force is part of the
simulated state, integrated exactly, and the plant sees it where RK4 samples its right-hand side.

Exact solution over ``t >= 0`` from ``u(0) = u0``, with ``e0 = u_c - u0``: without a slew limit
``u = u_c - e0 exp(-t / tau)``.  With one, the lag asks for ``|du/dt| = |e| / tau``, which exceeds
``du_max`` while ``|e| > b = tau du_max``: the force first ramps at ``du_max`` towards ``u_c`` for
``t* = (|e0| - b) / du_max``, then follows the exponential from ``|e| = b``
(``u = u_c - sign(e0) b exp(-(t - t*) / tau)``).  ``tau = 0`` with a slew limit is a pure rate
limiter (``u`` reaches ``u_c`` at ``t*`` and stays).
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

__all__ = ["actuator_at"]


@register_jitable
def actuator_at(u0, uc, t, tau, du_max, E):
    """The applied force ``t`` after ``u(0) = u0`` under the held command ``uc``.

    ``tau`` [s] (``0``: no lag), ``du_max`` [N/s] (``<= 0``: no slew limit) and ``E = exp(-t / tau)``
    (passed in: ``t`` is ``h/2`` or ``h`` in the RK4 step, so the engine computes it once per run).
    """
    e0 = uc - u0
    if du_max <= 0.0:
        if tau <= 0.0:
            return uc
        return uc - e0 * E
    a = abs(e0)
    s = 1.0 if e0 >= 0.0 else -1.0
    b = tau * du_max
    if a <= b:  # the lag never asks for more than du_max
        if tau <= 0.0:
            return uc
        return uc - e0 * E
    ts = (a - b) / du_max  # end of the ramp
    if t <= ts:
        return u0 + s * du_max * t
    if tau <= 0.0:
        return uc
    return uc - s * b * math.exp(-(t - ts) / tau)
