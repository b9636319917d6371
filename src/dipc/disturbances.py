"""Actuator-disturbance profiles for the robustness study (paper section 5.3).

The paper adds a disturbance to the control force but never defines it.  dipc provides four
documented, seeded profiles; each returns the samples ``d(t_k)`` [N] at the control instants
``t_k = k dt``, ``k = 0 .. n-1`` (``n = round(t_final / dt)``), the array that
``dipc.simulate(..., disturbance=d)`` expects (it is added to the force: ``u_applied = u + d``).

===========  ==============================================================  =====================
name         definition                                                      defaults
===========  ==============================================================  =====================
sinusoid     ``A sin(2 pi f t)``                                             A = 1 N, f = 2 Hz
noise        white Gaussian noise (``numpy.random.default_rng(seed)``),      sigma = 1 N,
             4th-order Butterworth low-pass (``scipy.signal.butter`` +       cutoff = 5 Hz
             ``sosfilt``), rescaled to sample std ``sigma``
bias         constant ``b`` from ``t_on``                                    b = 1 N, t_on = 0
pulse        ``P`` for ``t_on <= t < t_on + width``                          P = 10 N, t_on = 5 s,
                                                                             width = 0.1 s
===========  ==============================================================  =====================

Why these sizes: the paper's DB-SMC needs ~25 N at the start (Fig. 6); 1 N (4 % of that peak)
is a small but visible actuator error, and the 10 N x 0.1 s pulse (an impulse of 1 N s, 40 %
of the peak force) is a short hit after the transient has died out.  The sinusoid's 2 Hz lies
above the slow closed-loop modes and below the fast ones.  Where the cart settles under a
constant bias is *not* a tuning target: a static equilibrium needs zero net force, so the
linear part of the control law must cancel the bias, ``K_x0 x0_eq = -b``; the reproduction
computes ``x0_eq`` from the controller's gain and compares it with the simulation.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .kernels.disturbance import bias_on, pulse_on, sinusoid_at

__all__ = [
    "DISTURBANCES",
    "DEFAULTS",
    "make_disturbance",
    "sample_times",
    "sinusoid",
    "noise",
    "bias",
    "pulse",
    "describe",
]


def sample_times(t_final: float, dt: float = 1e-3) -> np.ndarray:
    """The control instants ``t_k = k dt``, ``k = 0 .. round(t_final/dt) - 1`` (as dipc.simulate)."""
    if not (math.isfinite(t_final) and t_final > 0 and math.isfinite(dt) and dt > 0):
        raise ValueError(f"t_final and dt must be positive finite numbers, got {t_final!r}, {dt!r}")
    n = int(round(t_final / dt))
    if n < 1:
        raise ValueError(f"t_final ({t_final}) must be at least one control period dt ({dt})")
    return np.arange(n) * dt


def sinusoid(
    t, *, amplitude: float = 1.0, freq: float = 2.0, phase: float = 0.0, seed: int | None = None
) -> np.ndarray:
    """``amplitude * sin(2 pi freq t + phase)`` [N] (``seed`` unused, accepted for a uniform API)."""
    t = np.asarray(t, dtype=np.float64)
    return sinusoid_at(t, amplitude, freq, phase)


def noise(t, *, sigma: float = 1.0, cutoff: float = 5.0, order: int = 4, seed: int | None = 0) -> np.ndarray:
    """Band-limited Gaussian noise [N]: white noise from ``default_rng(seed)`` through a
    Butterworth low-pass of ``order`` at ``cutoff`` Hz, rescaled to sample std ``sigma``.

    Deterministic for a given ``seed`` and length.
    """
    from scipy.signal import butter, sosfilt

    t = np.asarray(t, dtype=np.float64)
    if t.size < 2:
        return np.zeros_like(t)
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    if not 0 < cutoff < fs / 2:
        raise ValueError(f"cutoff must lie in (0, {fs / 2:g}) Hz for dt = {dt:g} s, got {cutoff!r}")
    rng = np.random.default_rng(seed)
    w = rng.standard_normal(t.size)
    sos = butter(order, cutoff, btype="low", fs=fs, output="sos")
    y = sosfilt(sos, w)
    std = float(np.std(y))
    return y * (sigma / std) if std > 0 else y


def bias(t, *, value: float = 1.0, t_on: float = 0.0, seed: int | None = None) -> np.ndarray:
    """Constant ``value`` [N] for ``t >= t_on``, 0 before."""
    t = np.asarray(t, dtype=np.float64)
    return np.where(bias_on(t, t_on), value, 0.0)


def pulse(t, *, height: float = 10.0, t_on: float = 5.0, width: float = 0.1, seed: int | None = None) -> np.ndarray:
    """Rectangular pulse of ``height`` [N] over ``[t_on, t_on + width)``."""
    t = np.asarray(t, dtype=np.float64)
    return np.where(pulse_on(t, t_on, width), height, 0.0)


#: Registry: name -> profile function ``f(t, *, seed, **params)``.
DISTURBANCES: dict[str, Callable[..., np.ndarray]] = {
    "sinusoid": sinusoid,
    "noise": noise,
    "bias": bias,
    "pulse": pulse,
}

#: Default parameters of each profile (the values documented in the module table).
DEFAULTS: dict[str, dict[str, float]] = {
    "sinusoid": {"amplitude": 1.0, "freq": 2.0},
    "noise": {"sigma": 1.0, "cutoff": 5.0},
    "bias": {"value": 1.0, "t_on": 0.0},
    "pulse": {"height": 10.0, "t_on": 5.0, "width": 0.1},
}


def describe(name: str, **params) -> str:
    """One-line description of a profile with its parameters (for reports)."""
    p = {**DEFAULTS[name], **params}
    if name == "sinusoid":
        return f"sinusoid {p['amplitude']:g} N at {p['freq']:g} Hz"
    if name == "noise":
        return f"Gaussian noise, std {p['sigma']:g} N, Butterworth low-pass 4th order at {p['cutoff']:g} Hz (seeded)"
    if name == "bias":
        return f"constant bias {p['value']:g} N from t = {p['t_on']:g} s"
    return f"pulse {p['height']:g} N for {p['width']:g} s at t = {p['t_on']:g} s"


def make_disturbance(name: str, t_final: float, dt: float = 1e-3, seed: int | None = 0, **params) -> np.ndarray:
    """Samples of profile ``name`` at dipc.simulate's control instants.

    >>> d = make_disturbance("bias", 0.005, 1e-3)
    >>> d.tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0]
    """
    if name not in DISTURBANCES:
        raise ValueError(f"unknown disturbance {name!r}; choose from {', '.join(DISTURBANCES)}")
    t = sample_times(t_final, dt)
    return DISTURBANCES[name](t, seed=seed, **{**DEFAULTS[name], **params})
