"""Stability margins of a linearized loop broken at the plant input.

For a controller with linear part ``u = K_u x`` at upright on the plant ``x_dot = A x + B u``, the
loop broken at the plant input is ``L(s) = -K_u (sI - A)^{-1} B`` in the negative-feedback
convention (the closed loop ``A + B K_u`` is ``1 + L = 0``).  With the matrix determinant lemma
``L = N / D`` with ``D(s) = det(sI - A)`` and ``N(s) = det(sI - A - B K_u) - D(s)``, and a gain
``k`` in the loop gives the characteristic polynomial ``D + k N``.

* **Gain margins** ``(gain_lower, gain_upper)``: the closed loop with ``u = k K_u x`` is stable for
  every ``k`` strictly between them (``1`` inside).  They are the boundary gains next to 1 among the
  ``k = -D(jw)/N(jw)`` where that is real (an eigenvalue on the imaginary axis, ``w = 0``
  included).  The open loop of the DIPC is unstable, so ``gain_lower > 0``: too little gain
  destabilises as surely as too much.  ``gain_upper = inf`` when no larger gain destabilises.
* **Phase margin** ``phase_deg``: at every gain crossover ``|L(jw_c)| = 1`` the phase change that
  puts ``L(jw_c)`` on ``-1`` is ``180 deg + arg L(jw_c)`` (wrapped to ``(-180, 180]``); the margin
  is the one of smallest magnitude (negative: a phase *lead* of that size destabilises).
* **Delay margin** ``delay_s``: an input delay ``tau`` multiplies ``L`` by ``exp(-j w tau)``; roots
  reach the imaginary axis only at a crossover ``w_c``, first when ``w_c tau`` equals the phase lag
  ``phi = (180 deg + arg L(jw_c)) mod 360 deg``.  The delay margin is the smallest ``phi / w_c``
  over all crossovers (the loop has several); ``inf`` without a crossover.

None of this uses the Nyquist plot's encirclement count: the closed loop's stability at ``k = 1``
and ``tau = 0`` is checked on its eigenvalues, and the margins are where roots cross the axis
as ``k`` or ``tau`` moves away from there (``docs/animation-gym-interop.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as P

from ..model import linearize
from ..params import DIPCParams

__all__ = ["Margins", "loop_polynomials", "margins", "controller_margins", "MARGIN_KEYS"]

#: The keys of :meth:`Margins.to_dict` (the ``margins`` object of ``dipc analyze --json``).
MARGIN_KEYS: tuple[str, ...] = ("gain_lower", "gain_upper", "phase_deg", "delay_s")


@dataclass(frozen=True)
class Margins:
    """Margins of one loop (see the module text); all ``nan`` when the closed loop is unstable."""

    gain_lower: float
    gain_upper: float
    phase_deg: float
    delay_s: float
    crossover_rad_s: tuple[float, ...]
    phase_crossover_rad_s: tuple[float, ...]
    stable: bool

    def to_dict(self) -> dict[str, float | None | bool | list[float]]:
        """JSON-ready: ``gain_lower``, ``gain_upper``, ``phase_deg``, ``delay_s`` (``None`` for an
        infinite margin or an unstable loop), the crossover frequencies and ``stable``."""

        def num(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        out: dict = {k: num(getattr(self, k)) for k in MARGIN_KEYS}
        out["crossover_rad_s"] = list(self.crossover_rad_s)
        out["phase_crossover_rad_s"] = list(self.phase_crossover_rad_s)
        out["stable"] = self.stable
        return out


def loop_polynomials(A, b, c) -> tuple[np.ndarray, np.ndarray]:
    """``(N, D)``, coefficients in increasing powers of ``s``, of ``L(s) = c (sI - A)^{-1} b``."""
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64).reshape(-1)
    c = np.asarray(c, dtype=np.float64).reshape(-1)
    D = np.poly(A)[::-1].real
    N = np.poly(A - np.outer(b, c))[::-1].real - D
    N[-1] = 0.0  # strictly proper: the s^n terms cancel exactly
    # drop the rounding residue of the cancellation, judged at the frequency scale of A
    ws = max(float(np.max(np.abs(np.linalg.eigvals(A)))), 1e-300) if A.size else 1.0
    weighted = np.abs(N) * ws ** np.arange(N.size)
    N[weighted < 1e-9 * weighted.max()] = 0.0
    return N, D


def _at_jw(coef: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real and imaginary parts of ``p(jw)`` as polynomials in ``w`` (increasing powers)."""
    re, im = np.zeros(coef.size), np.zeros(coef.size)
    for i, a in enumerate(coef):
        unit = (1, 1j, -1, -1j)[i % 4]
        if unit.real:
            re[i] = a * unit.real
        else:
            im[i] = a * unit.imag
    return re, im


def _positive_real_roots(poly: np.ndarray, scale: float, include_zero: bool) -> list[float]:
    poly = np.trim_zeros(poly, "b")
    if poly.size < 2:
        return []
    roots = P.polyroots(poly)
    out = []
    for r in roots:
        if abs(r.imag) <= 1e-7 * max(1.0, abs(r)) and (r.real > 1e-9 * scale or (include_zero and abs(r) <= 1e-9)):
            out.append(max(float(r.real), 0.0))
    if include_zero and abs(poly[0]) <= 1e-12 * np.max(np.abs(poly)):
        out.append(0.0)
    return sorted(set(round(w, 12) for w in out))


def _stable(A, b, c, k: float) -> bool:
    return bool(np.all(np.linalg.eigvals(A - k * np.outer(b, c)).real < 0))


def margins(A, b, c) -> Margins:
    """Margins of ``L(s) = c (sI - A)^{-1} b`` under unit negative feedback (closed loop ``A - b c``)."""
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64).reshape(-1)
    c = np.asarray(c, dtype=np.float64).reshape(-1)
    if not _stable(A, b, c, 1.0):
        nan = float("nan")
        return Margins(nan, nan, nan, nan, (), (), False)
    N, D = loop_polynomials(A, b, c)
    n = max(N.size, D.size)
    N, D = np.pad(N, (0, n - N.size)), np.pad(D, (0, n - D.size))
    Nr, Ni = _at_jw(N)
    Dr, Di = _at_jw(D)
    scale = float(np.max(np.abs(np.linalg.eigvals(A)))) or 1.0

    # gain margins: k = -D/N real  <=>  Im(D conj(N)) = Di Nr - Dr Ni = 0
    phase_x = _positive_real_roots(P.polysub(P.polymul(Di, Nr), P.polymul(Dr, Ni)), scale, include_zero=True)
    ks = []
    for w in phase_x:
        Nw, Dw = P.polyval(1j * w, N), P.polyval(1j * w, D)
        if abs(Nw) > 1e-12 * max(1.0, abs(Dw)):
            ks.append(float((-Dw / Nw).real))
    below = [k for k in ks if k < 1.0]
    above = [k for k in ks if k > 1.0]
    gain_lower = max(below) if below else -math.inf
    gain_upper = min(above) if above else math.inf

    # gain crossovers: |N(jw)|^2 = |D(jw)|^2
    mag = P.polysub(P.polyadd(P.polymul(Nr, Nr), P.polymul(Ni, Ni)), P.polyadd(P.polymul(Dr, Dr), P.polymul(Di, Di)))
    cross = [w for w in _positive_real_roots(mag, scale, include_zero=False) if w > 0]
    pm, tau = math.inf, math.inf
    for w in cross:
        L = P.polyval(1j * w, N) / P.polyval(1j * w, D)
        lag = (math.pi + math.atan2(L.imag, L.real)) % (2 * math.pi)  # [0, 2 pi)
        wrapped = lag if lag <= math.pi else lag - 2 * math.pi  # (-pi, pi]
        if abs(wrapped) < abs(pm):
            pm = wrapped
        tau = min(tau, lag / w)
    return Margins(
        gain_lower=gain_lower,
        gain_upper=gain_upper,
        phase_deg=math.degrees(pm) if math.isfinite(pm) else math.inf,
        delay_s=tau,
        crossover_rad_s=tuple(cross),
        phase_crossover_rad_s=tuple(phase_x),
        stable=True,
    )


def controller_margins(controller, params: DIPCParams | None = None) -> Margins:
    """Margins of a dipc controller's linearized loop broken at the plant input, on the plant
    ``params`` (default: the controller's own model): ``L(s) = -K_u (sI - A)^{-1} B``."""
    params = controller.model if params is None else params
    A, B = linearize(params)
    K_u = np.asarray(controller.gain_at_upright(), dtype=np.float64)
    return margins(A, B[:, 0], -K_u)
