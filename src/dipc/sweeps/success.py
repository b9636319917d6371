"""When a run counts as a success.

Default (``upright``): the run did not fail (no pendulum beyond pi/2 in the balance task, no cart
off the track, no divergence) and, at ``t_final``, every state component lies within its band of
upright at rest, the angles taken modulo 2 pi (:func:`dipc.tasks.wrap_angles`; a swing-up may end
a turn away from where it started):

==========  =========  =====================================================================
component   band       why
==========  =========  =====================================================================
x0          1.0 m      the cart may rest away from 0 (a constant force moves its rest point)
x0_dot      0.1 m/s    at rest
phi1, phi2  0.05 rad   upright
phi*_dot    0.5 rad/s  at rest
==========  =========  =====================================================================

The sweeps run 20 s by default, not 10 s: the paper's DB-SMC has a slow cart mode
(``-0.206 +/- 0.223j``, a 2 % settling estimate of 19 s, docs/controllers.md), so after 10 s its
cart is still moving back from most starts it recovers from (docs/robustness.md compares the two
horizons).  The band and horizon are options (``--success-band NAME=VALUE``, ``--t-final``).

``kept-up``: every run that did not fail counts, wherever it ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..tables import STATE_NAMES, STATE_UNITS
from ..tasks import wrap_angles

__all__ = ["Success", "DEFAULT_SUCCESS_BAND", "SUCCESS_KINDS", "DEFAULT_SWEEP_T_FINAL"]

#: Default band of each state component at ``t_final`` (:data:`dipc.tables.STATE_NAMES` order).
DEFAULT_SUCCESS_BAND: dict[str, float] = {
    "x0": 1.0,
    "x0_dot": 0.1,
    "phi1": 0.05,
    "phi1_dot": 0.5,
    "phi2": 0.05,
    "phi2_dot": 0.5,
}
SUCCESS_KINDS = ("upright", "kept-up")
#: Default horizon of the sweep commands [s] (see the module docstring).
DEFAULT_SWEEP_T_FINAL = 20.0


@dataclass(frozen=True)
class Success:
    """A success criterion: ``kind`` ``"upright"`` (default) or ``"kept-up"``, and the bands."""

    kind: str = "upright"
    band: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_SUCCESS_BAND))

    def __post_init__(self) -> None:
        if self.kind not in SUCCESS_KINDS:
            raise ValueError(f"success: unknown criterion {self.kind!r}; choose from {', '.join(SUCCESS_KINDS)}")
        band = dict(DEFAULT_SUCCESS_BAND)
        for name, v in dict(self.band).items():
            if name not in band:
                raise ValueError(f"success band: unknown state component {name!r}; valid: {', '.join(STATE_NAMES)}")
            v = float(v)
            if math.isnan(v) or v <= 0:
                raise ValueError(f"success band: {name} must be a positive number (inf for no limit), got {v!r}")
            band[name] = v
        object.__setattr__(self, "band", band)

    def bands(self) -> NDArray[np.float64]:
        """The bands as an array in :data:`STATE_NAMES` order."""
        return np.array([self.band[name] for name in STATE_NAMES])

    def evaluate(self, code: NDArray, x_final: NDArray) -> NDArray[np.bool_]:
        """Success of each run from its status ``code`` (0 = completed) and final state ``(N, 6)``."""
        ok = np.asarray(code) == 0
        if self.kind == "kept-up":
            return ok
        # angles modulo 2 pi (a swing-up ends a turn away; a balance run that did not fail is unchanged)
        inside = np.all(np.abs(wrap_angles(x_final)) <= self.bands(), axis=1)
        return ok & inside

    def describe(self) -> str:
        """One sentence for reports."""
        if self.kind == "kept-up":
            return "success = the run did not fail (no pendulum beyond pi/2, no divergence)"
        parts = ", ".join(f"|{n}| <= {self.band[n]:g} {u}" for n, u in zip(STATE_NAMES, STATE_UNITS))
        return f"success = the run did not fail and at t_final {parts}"

    def to_dict(self) -> dict:
        return {"kind": self.kind, "band": {k: (None if math.isinf(v) else v) for k, v in self.band.items()}}
