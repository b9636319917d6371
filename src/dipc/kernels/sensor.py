"""What the controller sees: sensor noise, encoder quantisation, differenced velocities and delay.

Scalar kernels (``register_jitable``) shared by the numpy loop and the compiled engine, driven by the
packed vector of :meth:`dipc.Realism.packed` (layout ``RL_*`` below).  At sample ``k`` the sensor
measures the true state ``x_k``:

* positions ``p = quantize(x_pos + n_pos, q)`` (noise, then the encoder's rounding to a multiple of
  ``q``: ``floor(v / q + 0.5) q``; ``q = 0``: exact);
* velocities: ``"true"``: ``x_vel + n_vel``; ``"diff"``: ``(p_k - p_{k-1}) / dt`` through the
  first-order low-pass ``v_k = v_{k-1} + a (raw - v_{k-1})``, ``a = 1 - exp(-2 pi f_c dt)``
  (``a = 1``: unfiltered); at ``k = 0`` the estimate starts at the initial state's velocities.
  The quotient is computed as ``(p_k - p_{k-1}) * (1 / dt)``, the reciprocal rounded once: within
  an ulp of the division, and three divisions fewer per sample in the compiled loop
  (``docs/performance.md``).

The noise ``n`` of sample ``k`` is Gaussian, one independent draw per component with the
component's standard deviation: component ``c`` (state order ``x0, x0_dot, phi1, phi1_dot, phi2,
phi2_dot``) takes normal ``6k + c`` of the ziggurat generator :func:`dipc.kernels.noise.gauss` on the
stream :func:`sensor_seed` of the run's seed (a component with zero deviation draws nothing).  The
controller sees the measurement of sample ``max(k - d, 0)`` (a delay of ``d`` periods; the first
``d`` samples see the initial state's).

Along with ``y`` the sensor gives the sines and cosines of the measured angles, which the
model-based laws need: from those of the true angles by a short series in the offset
(:func:`shift_sincos_small`; the measured angle is the true one plus noise and rounding), by libm
where the offset reaches :data:`MEASURED_OFFSET_MAX`.  They equal libm's to rounding, and
the numpy loop's delay buffer holds them with ``y`` (:data:`SLOT`; the compiled run evaluates the
law at once and holds the command), so a period calls no libm function for what the controller sees.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from .noise import gauss, splitmix64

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
    "quantizing",
    "sensor_seed",
    "sensor_noise",
    "noise_component",
    "NOISE_BLOCK",
    "noise_block",
    "SLOT",
    "sense",
    "sense_init",
    "MEASURED_OFFSET_MAX",
    "shift_sincos_small",
    "measured_trig",
    "delay_slots",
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

#: Entries of one sample in a delay buffer: the measurement ``y`` (6) and the sines and cosines of
#: its two angles (``sin y2, cos y2, sin y4, cos y4``).
SLOT = 10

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
def noise_component(sseed, k, c, sd):
    """The noise of component ``c`` (state order) at sample ``k``: normal ``6k + c`` of
    :func:`dipc.kernels.noise.gauss` times its deviation ``sd`` (``0`` without a draw when ``sd <= 0``)."""
    if sd > 0.0:
        return gauss(sseed, 6 * k + c) * sd
    return 0.0


@register_jitable
def sensor_noise(sseed, k, rp):
    """The noise ``(n_x0, n_x0_dot, n_phi1, n_phi1_dot, n_phi2, n_phi2_dot)`` of sample ``k``."""
    o = RL_NOISE
    return (
        noise_component(sseed, k, 0, rp[o]),
        noise_component(sseed, k, 1, rp[o + 1]),
        noise_component(sseed, k, 2, rp[o + 2]),
        noise_component(sseed, k, 3, rp[o + 3]),
        noise_component(sseed, k, 4, rp[o + 4]),
        noise_component(sseed, k, 5, rp[o + 5]),
    )


#: Samples of sensor noise a compiled run draws at a time (:func:`noise_block`).
NOISE_BLOCK = 64


@register_jitable
def noise_block(sseed, k0, rp, out):
    """Rows ``i`` of ``out`` (``(m, 6)``) := :func:`sensor_noise` of samples ``k0 + i`` in the noisy
    components: the compiled loops draw their noise a block at a time, apart from the step (the
    same numbers).  A component without noise is not written, so ``out`` must start as zeros
    (``np.zeros``): writing its zeros on every refill, even as a loop of its own, made the
    compiled loop's step 24 ns slower (LLVM's register allocation of the loop around it,
    ``docs/performance.md``), and a test per draw cost 3-6 ns."""
    for c in range(6):
        sd = rp[RL_NOISE + c]
        if sd > 0.0:
            for i in range(out.shape[0]):
                out[i, c] = noise_component(sseed, k0 + i, c, sd)
    return out


@register_jitable
def sense_init(x):
    """The sensor's memory before sample 0: ``(p_x0, p_phi1, p_phi2, v_x0, v_phi1, v_phi2)``."""
    return x[0], x[2], x[4], x[1], x[3], x[5]


#: Largest offset ``|p - phi|`` [rad] of a measured angle from the true one for which
#: :func:`measured_trig` uses its short series (noise and encoder rounding are far below it).
MEASURED_OFFSET_MAX = 2.0**-8


@register_jitable
def shift_sincos_small(s, c, d):
    """``(sin(a + d), cos(a + d))`` from ``s = sin a``, ``c = cos a`` for ``|d| < MEASURED_OFFSET_MAX``:
    the series of ``sin d`` to ``d^5`` and ``cos d`` to ``d^6`` (truncation below 3e-21)."""
    d2 = d * d
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)))
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)))
    return s * cd + c * sd, c * cd - s * sd


@register_jitable
def measured_trig(s1, c1, s2, c2, x, p1, p2):
    """``(sin p1, cos p1, sin p2, cos p2)`` of the measured angles ``p1, p2`` from ``s1, c1, s2, c2``
    of the true ones ``x[2], x[4]``: :func:`shift_sincos_small`, or libm where an offset reaches
    ``MEASURED_OFFSET_MAX`` (checked after the series, which keeps the common case branch-free)."""
    d1 = p1 - x[2]
    d2 = p2 - x[4]
    a1, b1 = shift_sincos_small(s1, c1, d1)
    a2, b2 = shift_sincos_small(s2, c2, d2)
    if not (max(abs(d1), abs(d2)) < MEASURED_OFFSET_MAX):
        a1, b1, a2, b2 = math.sin(p1), math.cos(p1), math.sin(p2), math.cos(p2)
    return a1, b1, a2, b2


def quantizing(rp):
    """``rp`` (a packed realism, or a stack of them) when some encoder quantises, else ``None``: the
    ``qp`` argument of :func:`sense` (plain Python, for the callers that build the arguments)."""
    if rp is None:
        return None
    if rp.ndim == 1:  # one run: two float tests (the numpy reduction cost 2 us of each call)
        return rp if rp[RL_QX] > 0.0 or rp[RL_QPHI] > 0.0 else None
    return rp if (rp[:, RL_QX : RL_QPHI + 1] > 0.0).any() else None


@register_jitable
def sense(x, k, dt, rp, qp, n, mem, s1, c1, s2, c2):
    """The measurement ``y`` (6-tuple, state order) of the true state ``x`` at sample ``k`` with the
    noise ``n`` (:func:`sensor_noise` of sample ``k``, or a row of :func:`noise_block`), the sines
    and cosines of its angles ``(sin y2, cos y2, sin y4, cos y4)`` (from ``s1, c1, s2, c2`` of the
    true angles, :func:`measured_trig`) and the sensor's new memory (``mem``: that of sample
    ``k - 1``, or :func:`sense_init` at ``k = 0``).

    ``qp``: ``rp`` itself when the encoders quantise (:func:`quantizing`), else ``None``.  numba
    decides ``qp is None`` when it compiles, so a run without quantisation has none of its code:
    LLVM would otherwise evaluate the three roundings, divisions included, on every sample and
    select the unrounded values (if-conversion), about 10 ns per period (``docs/performance.md``).
    """
    p0 = x[0] + n[0]
    p1 = x[2] + n[2]
    p2 = x[4] + n[4]
    if qp is not None:
        p0 = quantize(p0, qp[RL_QX])
        p1 = quantize(p1, qp[RL_QPHI])
        p2 = quantize(p2, qp[RL_QPHI])
    if rp[RL_DIFF] != 0.0:
        if k == 0:
            v0, v1, v2 = mem[3], mem[4], mem[5]
        else:
            a = rp[RL_ALPHA]
            idt = 1.0 / dt  # the same number every sample (one rounding, the documented arithmetic)
            v0 = mem[3] + a * ((p0 - mem[0]) * idt - mem[3])
            v1 = mem[4] + a * ((p1 - mem[1]) * idt - mem[4])
            v2 = mem[5] + a * ((p2 - mem[2]) * idt - mem[5])
    else:
        v0 = x[1] + n[1]
        v1 = x[3] + n[3]
        v2 = x[5] + n[5]
    t = measured_trig(s1, c1, s2, c2, x, p1, p2)
    return (p0, v0, p1, v1, p2, v2), t, (p0, p1, p2, v0, v1, v2)


@register_jitable
def delay_slots(k, nd):
    """``(w, r)`` in a ring of ``nd + 1`` slots: ``w`` takes sample ``k``'s measurement, ``r`` holds
    that of sample ``max(k - nd, 0)``, which the controller sees (written before it is read)."""
    return k % (nd + 1), max(k - nd, 0) % (nd + 1)
