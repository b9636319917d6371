"""What the controller sees: sensor noise, encoder quantisation, differenced velocities and delay.

Scalar kernels (``register_jitable``) shared by the numpy loop and the compiled engine, driven by the
packed vector of :meth:`dipc.Realism.packed` (layout ``RL_*`` below).  At sample ``k`` the sensor
measures the true state ``x_k``:

* positions ``p = quantize(x_pos + n_pos, q)`` (noise, then the encoder's rounding to a multiple of
  ``q``: ``floor(v / q + 0.5) q``; ``q = 0``: exact);
* velocities: ``"true"``: ``x_vel + n_vel``; ``"diff"``: ``(p_k - p_{k-1}) / dt`` through the
  first-order low-pass ``v_k = v_{k-1} + a (raw - v_{k-1})``, ``a = 1 - exp(-2 pi f_c dt)``
  (``a = 1``: unfiltered); at ``k = 0`` the estimate starts at the initial state's velocities.

The noise ``n`` of sample ``k`` is Gaussian, one independent draw per component with the
component's standard deviation, from the counter-based generator of :mod:`dipc.kernels.noise` on the
stream :func:`sensor_seed` of the run's seed: the normals ``z_0 .. z_5`` of pairs ``3k, 3k+1, 3k+2``
(Box-Muller, both outputs) go to the components ``x0, phi1, phi2, x0_dot, phi1_dot, phi2_dot`` in
that order, so the positions take pairs ``3k`` and ``3k + 1`` only.  The controller sees the
measurement of sample ``max(k - d, 0)`` (a delay of ``d`` periods; the first ``d`` samples see the
initial state's).
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from .noise import normal_pair, splitmix64

__all__ = [
    "RL_TAU",
    "RL_DUMAX",
    "RL_EH",
    "RL_EF",
    "RL_DELAY",
    "RL_NOISE",
    "RL_QX",
    "RL_QPHI",
    "RL_DIFF",
    "RL_ALPHA",
    "RL_ACT",
    "RL_SENSE",
    "RL_LEN",
    "SENSOR_STREAM",
    "quantize",
    "sensor_seed",
    "sensor_noise",
    "sense",
    "sense_init",
]

# packed layout of dipc.Realism.packed(dt, substeps)
RL_TAU = 0  # actuator lag tau_u [s] (0: none)
RL_DUMAX = 1  # slew-rate limit [N/s] (0: none)
RL_EH = 2  # exp(-h / (2 tau_u)), h = dt / substeps
RL_EF = 3  # exp(-h / tau_u)
RL_DELAY = 4  # delay in periods (a whole number)
RL_NOISE = 5  # six standard deviations, state order (velocities 0 with velocity="diff")
RL_QX = 11  # quantisation of x0 [m] (0: exact)
RL_QPHI = 12  # quantisation of the angles [rad] (0: exact)
RL_DIFF = 13  # 1: differenced velocities
RL_ALPHA = 14  # low-pass coefficient a (1: unfiltered)
RL_ACT = 15  # 1: the actuator is not ideal
RL_SENSE = 16  # 1: the sensor is not ideal
RL_LEN = 17

#: Stream constant of the sensor noise (``sensor_seed``), so that it is independent of the
#: in-kernel disturbance noise drawn from the same run seed.
SENSOR_STREAM = np.uint64(0x5E450B5ED1CE5EED)


@register_jitable
def quantize(v, q):
    """``v`` rounded to the nearest multiple of ``q`` (``q <= 0``: ``v``)."""
    if q > 0.0:
        return np.floor(v / q + 0.5) * q
    return v


@register_jitable
def sensor_seed(seed):
    """The sensor noise's seed: output 0 of SplitMix64 seeded with ``seed ^ SENSOR_STREAM``."""
    return splitmix64(np.uint64(seed) ^ SENSOR_STREAM, 0)


@register_jitable
def sensor_noise(sseed, k, rp):
    """The noise ``(n_x0, n_x0_dot, n_phi1, n_phi1_dot, n_phi2, n_phi2_dot)`` of sample ``k``."""
    o = RL_NOISE
    n0 = n1 = n2 = n3 = n4 = n5 = 0.0
    if rp[o] > 0.0 or rp[o + 2] > 0.0:
        a, b = normal_pair(sseed, 3 * k)
        n0 = rp[o] * a
        n2 = rp[o + 2] * b
    if rp[o + 4] > 0.0 or rp[o + 1] > 0.0:
        a, b = normal_pair(sseed, 3 * k + 1)
        n4 = rp[o + 4] * a
        n1 = rp[o + 1] * b
    if rp[o + 3] > 0.0 or rp[o + 5] > 0.0:
        a, b = normal_pair(sseed, 3 * k + 2)
        n3 = rp[o + 3] * a
        n5 = rp[o + 5] * b
    return n0, n1, n2, n3, n4, n5


@register_jitable
def sense_init(x):
    """The sensor's memory before sample 0: ``(p_x0, p_phi1, p_phi2, v_x0, v_phi1, v_phi2)``."""
    return x[0], x[2], x[4], x[1], x[3], x[5]


@register_jitable
def sense(x, k, dt, rp, sseed, mem):
    """The measurement ``y`` (6-tuple, state order) of the true state ``x`` at sample ``k`` and the
    sensor's new memory (``mem``: that of sample ``k - 1``, or :func:`sense_init` at ``k = 0``)."""
    n = sensor_noise(sseed, k, rp)
    p0 = quantize(x[0] + n[0], rp[RL_QX])
    p1 = quantize(x[2] + n[2], rp[RL_QPHI])
    p2 = quantize(x[4] + n[4], rp[RL_QPHI])
    if rp[RL_DIFF] != 0.0:
        if k == 0:
            v0, v1, v2 = mem[3], mem[4], mem[5]
        else:
            a = rp[RL_ALPHA]
            v0 = mem[3] + a * ((p0 - mem[0]) / dt - mem[3])
            v1 = mem[4] + a * ((p1 - mem[1]) / dt - mem[4])
            v2 = mem[5] + a * ((p2 - mem[2]) / dt - mem[5])
    else:
        v0 = x[1] + n[1]
        v1 = x[3] + n[3]
        v2 = x[5] + n[5]
    return (p0, v0, p1, v1, p2, v2), (p0, p1, p2, v0, v1, v2)
