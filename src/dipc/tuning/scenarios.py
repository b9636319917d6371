"""The scenario set a tuning cost is evaluated on: initial states, plants and disturbances.

:func:`make_scenarios` draws ``n`` scenarios from ``numpy.random.default_rng(seed)``; the same
``(n, seed)`` always gives the same set, and every controller tuned with it sees the same runs.
Four groups, in this order (sizes ``round(0.2 n)``, ``round(0.2 n)``, ``round(0.3 n)``, rest):

=================  ==========================================================================
group              scenario
=================  ==========================================================================
``ic``             nominal plant, no disturbance; the first is the paper's initial state
                   (``x0 = 0, phi1 = pi/12, phi2 = 0.1``), the others random initial states
``mass``           random initial state; ``m_c``, ``m_p1``, ``m_p2`` each scaled by a factor
                   drawn from U(0.5, 1.5) (the range of the reproduction's mass study, sec. 5.1);
                   the controller keeps its nominal design model
``disturbance``    random initial state, nominal plant, one actuator disturbance (sec. 5.3),
                   in turn: sinusoid (amplitude U(0.5, 1.5) N, frequency U(0.5, 3) Hz, random
                   phase), bias (U(0.5, 1.5) N, random sign, from t = 0), pulse (+-10 N for
                   0.1 s from U(1, t_final - 2) s) and white noise (std U(0.5, 2) N per sample)
``combined``       random initial state, scaled masses and a disturbance, as above, plus the
                   effects of real hardware (``dipc.Realism``, friction): actuator lag
                   ``tau_u ~ U(0, 0.02)`` s, measurement delay of 0-3 control periods, sensor
                   noise (std ``U(0, 1e-4)`` m or rad on positions, ``U(0, 1e-3)`` on velocities),
                   encoders of 0.1 mm and 2 pi / 4096 rad, and friction ``b0 ~ U(0, 0.5)`` N s/m,
                   ``cf0 ~ U(0, 0.5)`` N on the cart, ``b1, b2 ~ U(0, 0.002)`` N m s/rad in the
                   joints
=================  ==========================================================================

Random initial states: ``x0 ~ U(-0.2, 0.2)`` m, ``|phi1| ~ U(0, pi/8)`` and ``|phi2| ~ U(0, 0.15)``
rad with one random sign for both (the paper's sec. 5.2 cases lean both links the same way, up to
``pi/8`` and ``0.15``), velocities 0.  Why the common sign: with opposite signs the DB-SMC's input
gain ``g2`` is already negative at the start for much smaller angles (docs/controllers.md, decision
2) and the DB-SMC falls from every such start whatever its gains (13 of 50 scenarios with
independent signs), which no tuning can change.  Noise seeds (force and sensor noise) are
per scenario (``numpy.random.SeedSequence(seed).generate_state(n, uint64)``), so the noise of a
scenario is the same for every candidate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import DIPCParams
from ..realism import Realism
from ..sim.batch import KernelDisturbance, derive_seeds
from ..tables import paper_x0

__all__ = ["ScenarioSet", "make_scenarios", "GROUPS"]

GROUPS: tuple[str, ...] = ("ic", "mass", "disturbance", "combined")
_PROFILES = ("sinusoid", "bias", "pulse", "noise")


@dataclass(frozen=True)
class ScenarioSet:
    """``n`` scenarios: initial states ``x0s (n, 6)``, plants ``params`` (n DIPCParams),
    ``disturbances`` (n KernelDisturbance), ``realisms`` (n Realism), noise ``seeds (n,)``, and
    each scenario's ``group`` and one-line ``label``; ``plant`` is the nominal plant they vary."""

    x0s: np.ndarray
    params: tuple[DIPCParams, ...]
    disturbances: tuple[KernelDisturbance, ...]
    realisms: tuple[Realism, ...]
    seeds: np.ndarray
    groups: tuple[str, ...]
    labels: tuple[str, ...]
    t_final: float
    seed: int
    plant: DIPCParams

    def __len__(self) -> int:
        return int(self.x0s.shape[0])


def _sizes(n: int) -> list[int]:
    a = max(1, round(0.2 * n))
    b = round(0.2 * n)
    c = round(0.3 * n)
    return [a, b, c, max(0, n - a - b - c)] if a + b + c <= n else [n, 0, 0, 0]


def _disturbance(rng: np.random.Generator, profile: str, t_final: float) -> tuple[KernelDisturbance, str]:
    if profile == "sinusoid":
        a, f, ph = rng.uniform(0.5, 1.5), rng.uniform(0.5, 3.0), rng.uniform(0, 2 * math.pi)
        return KernelDisturbance(sin_amp=a, sin_freq=f, sin_phase=ph), f"sin {a:.2f} N {f:.2f} Hz"
    if profile == "bias":
        b = rng.uniform(0.5, 1.5) * rng.choice((-1.0, 1.0))
        return KernelDisturbance(bias=b), f"bias {b:+.2f} N"
    if profile == "pulse":
        h = 10.0 * rng.choice((-1.0, 1.0))
        t_on = rng.uniform(1.0, max(1.0, t_final - 2.0))
        return KernelDisturbance(pulse_height=h, pulse_t_on=t_on, pulse_width=0.1), f"pulse {h:+.0f} N at {t_on:.2f} s"
    s = rng.uniform(0.5, 2.0)
    return KernelDisturbance(noise_std=s), f"noise {s:.2f} N"


def _hardware(rng: np.random.Generator, plant: DIPCParams) -> tuple[DIPCParams, Realism, str]:
    """Friction of the plant and a Realism, drawn as the module docstring says."""
    b0, cf0, b1, b2 = rng.uniform(0, 0.5), rng.uniform(0, 0.5), rng.uniform(0, 0.002), rng.uniform(0, 0.002)
    tau, delay = rng.uniform(0, 0.02), int(rng.integers(0, 4))
    npos, nvel = rng.uniform(0, 1e-4), rng.uniform(0, 1e-3)
    r = Realism(
        tau_u=tau,
        delay=delay * 1e-3,
        noise_std=(npos, nvel, npos, nvel, npos, nvel),
        quant_x0=1e-4,
        quant_phi=2 * math.pi / 4096,
    )
    text = f"lag {1e3 * tau:.1f} ms, delay {delay} ms, friction b0 {b0:.2f} cf0 {cf0:.2f}"
    return plant.replace(b0=b0, cf0=cf0, b1=b1, b2=b2), r, text


def make_scenarios(
    n: int = 50, seed: int = 0, *, plant: DIPCParams | None = None, t_final: float = 10.0
) -> ScenarioSet:
    """The documented scenario set (module docstring) around ``plant`` (default Table 1)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    plant = DIPCParams() if plant is None else plant
    rng = np.random.default_rng(int(seed))
    x0s, plants, dists, reals, groups, labels = [], [], [], [], [], []
    k = 0
    for group, size in zip(GROUPS, _sizes(int(n))):
        for j in range(size):
            if group == "ic" and j == 0:
                x = paper_x0()
            else:
                x = np.zeros(6)
                sign = rng.choice((-1.0, 1.0))
                x[0] = rng.uniform(-0.2, 0.2)
                x[2], x[4] = sign * rng.uniform(0.0, math.pi / 8), sign * rng.uniform(0.0, 0.15)
            p, d, r = plant, KernelDisturbance(), Realism()
            parts = [f"x0={x[0]:+.3f} phi1={x[2]:+.3f} phi2={x[4]:+.3f}"]
            if group in ("mass", "combined"):
                f = rng.uniform(0.5, 1.5, size=3)
                p = plant.replace(m_c=plant.m_c * f[0], m_p1=plant.m_p1 * f[1], m_p2=plant.m_p2 * f[2])
                parts.append(f"masses x{f[0]:.2f}/{f[1]:.2f}/{f[2]:.2f}")
            if group in ("disturbance", "combined"):
                d, text = _disturbance(rng, _PROFILES[k % len(_PROFILES)], float(t_final))
                k += 1
                parts.append(text)
            if group == "combined":
                p, r, text = _hardware(rng, p)
                parts.append(text)
            x0s.append(x)
            plants.append(p)
            dists.append(d)
            reals.append(r)
            groups.append(group)
            labels.append(", ".join(parts))
    return ScenarioSet(
        x0s=np.array(x0s),
        params=tuple(plants),
        disturbances=tuple(dists),
        realisms=tuple(reals),
        seeds=derive_seeds(int(seed), int(n)),
        groups=tuple(groups),
        labels=tuple(labels),
        t_final=float(t_final),
        seed=int(seed),
        plant=plant,
    )
