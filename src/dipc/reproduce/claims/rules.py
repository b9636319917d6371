"""The claims' verdicts and tolerance rules, the :class:`Claim` record, and the phrasing and
measures every claim family shares.

Tolerance rules (``docs/reproduction.md``):

* "after / around / approximately T s"  -> holds if the measured time is in ``[0.5 T, 1.5 T]``;
* "within T s" / "within a-b s"         -> holds if the measured time is ``<= 1.5 T`` (``1.5 b``);
* "around a-b s"                        -> holds if it is in ``[0.5 a, 1.5 b]``;
* "approximately V" (a magnitude)       -> holds if it is in ``[0.8 V, 1.2 V]``;
* a signal that has not settled by the end of the run, or a run that fell, does not satisfy a time
  claim; comparative claims compare the measured numbers directly;
* a claim whose conditions the paper does not give (the disturbance) cannot be checked; we still
  report what our documented profiles give and what the analysis predicts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...analysis.metrics import settling_time
from ...tables import STATE_INDEX
from ..formatting import fmt
from ..studies import Run

__all__ = [
    "Claim",
    "HOLDS",
    "FAILS",
    "UNCHECKABLE",
    "VERDICTS",
    "CLAIM_COLUMNS",
    "about",
    "within",
    "around",
    "approx",
    "verdict",
    "fmt_ev",
    "fmt_settling",
    "slowest_settling",
    "crest",
    "settle",
    "unique_ev",
]

HOLDS = "holds"
FAILS = "does not hold"
UNCHECKABLE = "cannot be checked"
VERDICTS = (HOLDS, FAILS, UNCHECKABLE)
CLAIM_COLUMNS = ["id", "section", "claim", "measured", "verdict", "reason"]


@dataclass(frozen=True)
class Claim:
    id: str
    section: str
    claim: str
    measured: str
    verdict: str
    reason: str

    def row(self) -> dict[str, str]:
        return {c: getattr(self, c) for c in CLAIM_COLUMNS}


# ---- tolerance rules -------------------------------------------------------------------------


def about(value: float | None, T: float) -> bool:
    return value is not None and 0.5 * T <= value <= 1.5 * T


def within(value: float | None, T: float) -> bool:
    return value is not None and value <= 1.5 * T


def around(value: float | None, a: float, b: float) -> bool:
    return value is not None and 0.5 * a <= value <= 1.5 * b


def approx(value: float | None, V: float) -> bool:
    return value is not None and 0.8 * V <= value <= 1.2 * V


def verdict(ok: bool) -> str:
    """The verdict of a checkable claim."""
    return HOLDS if ok else FAILS


def fmt_ev(z: complex) -> str:
    """An eigenvalue as ``re`` or ``re ± im j``."""
    z = complex(z)
    if abs(z.imag) < 1e-9:
        return f"{z.real:.3g}"
    return f"{z.real:.3g} ± {abs(z.imag):.3g}j"


def fmt_settling(v: float | None, t_end: float) -> str:
    """A settling time, or that it did not settle by ``t_end``."""
    return f"not settled by {fmt(t_end)} s" if v is None else f"{v:.2f} s"


def slowest_settling(values: list[float | None]) -> float | None:
    """Largest settling time; ``None`` (not settled) dominates."""
    if any(v is None for v in values):
        return None
    return max(values) if values else None


# ---- measures shared by several claim families -------------------------------------------


def crest(run: Run) -> tuple[float, float, float]:
    """``(t, x0, x0_dot)`` at the cart's largest excursion (the crest of its first, slow swing)."""
    k = int(np.argmax(np.abs(run.result.x[:, 0])))
    return float(run.result.t[k]), float(run.result.x[k, 0]), float(run.result.x[k, 1])


def settle(run: Run, sig: str, band: float) -> float | None:
    """Settling time of state ``sig`` of a run into ``band``."""
    return settling_time(run.result.t, run.result.x[:, STATE_INDEX[sig]], band)


def unique_ev(ev: np.ndarray) -> list[complex]:
    """Eigenvalues with conjugate pairs listed once (upper half)."""
    return [complex(z) for z in ev if z.imag >= -1e-12]
