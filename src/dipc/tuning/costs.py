"""Named tuning costs, built from the metrics the batch engine computes for every run.

The cost of a candidate is the mean over the scenario set of the per-run cost

    J_run = w_x0 M_x0 + w_phi1 M_phi1 + w_phi2 M_phi2 + w_effort * effort      (a run that completes)
    J_run = penalty * (2 - t_fail / t_final)                                  (a run that fails)

where ``M`` is the cost's metric of each coordinate (``itae``: integral of ``t |e| dt`` [m s^2 or
rad s^2]; ``iae``: integral of ``|e| dt``; ``ise``: integral of ``e^2 dt``) and ``effort`` the
integral of ``u^2 dt`` [N^2 s] (``docs/metrics.md``).  A failed run (a pendulum fell, the cart left the track,
the state diverged) costs between ``penalty`` and ``2 penalty``, more the earlier it fails, and
never less than a completed run with moderate metrics.  A rejected candidate (outside the bounds or
with an unstable linearized loop, :meth:`dipc.tuning.space.SearchSpace.violation`) is not
simulated and costs ``3 penalty * violation``, worse than any simulated one.

Defaults: all three coordinate weights 1, ``w_effort = 0.01``, ``penalty = 100``.  For the paper's
DB-SMC on the paper's initial state over 10 s the terms are about ITAE_x0 = 4.6, ITAE_phi = 0.45
and effort = 18 N^2 s: the weights give the cart and both angles comparable pull and the effort a
tenth of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..tables import SIGNALS

__all__ = ["Cost", "COSTS", "WEIGHT_NAMES"]

#: Cost name -> the metric it weights for each of x0, phi1, phi2.
COSTS: dict[str, str] = {"itae": "itae", "iae": "iae", "ise": "ise"}
WEIGHT_NAMES: tuple[str, ...] = ("x0", "phi1", "phi2", "effort", "penalty")


@dataclass(frozen=True)
class Cost:
    """A named cost with its weights (see the module docstring)."""

    name: str = "itae"
    x0: float = 1.0
    phi1: float = 1.0
    phi2: float = 1.0
    effort: float = 0.01
    penalty: float = 100.0

    def __post_init__(self) -> None:
        if self.name not in COSTS:
            raise ValueError(f"name: unknown cost {self.name!r}; choose from {', '.join(COSTS)}")
        for f in fields(self)[1:]:
            v = float(getattr(self, f.name))
            if not math.isfinite(v) or v < 0 or (f.name == "penalty" and v <= 0):
                raise ValueError(f"{f.name} must be a finite number >= 0 (penalty > 0), got {v!r}")
            object.__setattr__(self, f.name, v)

    def weights(self) -> dict[str, float]:
        return {n: getattr(self, n) for n in WEIGHT_NAMES}

    def per_run(
        self, code: np.ndarray, t_fail: np.ndarray, metrics: dict[str, np.ndarray], t_final: float
    ) -> np.ndarray:
        """Per-run cost ``J_run`` from a batch's ``code``, ``t_fail`` and ``metrics``."""
        m = COSTS[self.name]
        j = self.effort * metrics["effort"]
        for s in SIGNALS:
            j = j + getattr(self, s) * metrics[f"{m}_{s}"]
        failed = (code != 0) | ~np.isfinite(j)
        fail_cost = self.penalty * (2.0 - np.nan_to_num(t_fail, nan=t_final) / t_final)
        return np.where(failed, fail_cost, j)

    def rejected(self, violation: float) -> float:
        """Cost of a candidate rejected without simulation (``violation >= 1``)."""
        return 3.0 * self.penalty * float(violation)
