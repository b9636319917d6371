"""The analysis of one controller on one plant (``dipc analyze``): its linearized closed loop about
upright, the sliding dynamics, where ``g2`` changes sign, and optionally the run from the paper's
initial state with its settling times.  One JSON-ready dict, no printing."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..tables import DEFAULT_BANDS, PAPER_X0, paper_x0

__all__ = ["VELOCITY_BANDS", "NOMINAL_RUN_METRICS", "G2_PHI2", "nominal_run", "analyze_controller"]

#: Settling bands of the velocities [m/s, rad/s] (the paper's velocity claims and ``dipc analyze``).
VELOCITY_BANDS: dict[str, float] = {"x0_dot": 0.01, "phi1_dot": 0.01, "phi2_dot": 0.01}
#: The metrics of the nominal run that the analysis reports.
NOMINAL_RUN_METRICS: tuple[str, ...] = (
    "settling_x0",
    "settling_phi1",
    "settling_phi2",
    "settling_x0_dot",
    "settling_phi1_dot",
    "settling_phi2_dot",
    "peak_u",
    "peak_x0",
    "overshoot_phi1",
    "overshoot_phi2",
    "chattering",
)
#: The ``phi2`` values [rad] at which the sign change of ``g2`` in ``phi1`` is reported.
G2_PHI2: tuple[float, ...] = (0.0, 0.1, 0.15)


def nominal_run(controller, plant, t_final: float) -> dict[str, Any]:
    """The run from the paper's initial state: status, settling times (docs/metrics.md bands), peak force."""
    from ..sim import simulate
    from .metrics import run_metrics

    r = simulate(controller, paper_x0(), params=plant, t_final=t_final)
    m = run_metrics(r, settling_bands=VELOCITY_BANDS)
    out = {
        "x0": list(PAPER_X0),
        "t_final": t_final,
        "status": r.status,
        "t_fail": r.t_fail,
        "bands": dict(DEFAULT_BANDS),
        "final_state": r.x[-1].tolist(),
    }
    out.update({k: m[k] for k in NOMINAL_RUN_METRICS})
    return out


def _pairs(ev) -> list[list[float]]:
    return [[z.real, z.imag] for z in ev]


def analyze_controller(controller, plant, t_final: float | None = None) -> dict[str, Any]:
    """Everything ``dipc analyze`` reports, as a JSON-ready dict (complex numbers as ``[re, im]``).

    ``t_final``: horizon of the nominal run [s]; ``None`` or 0 skips it.
    """
    from .linear import closed_loop, g2_at, g2_zero_phi1, settling_estimate
    from .margins import controller_margins

    cl = closed_loop(controller, plant)
    out = {
        "controller": controller.name,
        "params": controller.params_dict(),
        "plant": plant.to_dict(),
        "gain_du_dx": cl.gain.tolist(),
        "eigenvalues": _pairs(cl.eigenvalues),
        "stable": cl.stable,
        "slowest": [cl.slowest.real, cl.slowest.imag],
        "settling_estimate_s": settling_estimate(cl.eigenvalues),
        "sliding_eigenvalues": None if cl.sliding is None else _pairs(cl.sliding),
        "sliding_stable": None if cl.sliding is None else bool(np.all(cl.sliding.real < 0)),
        "g2_upright_model": float(g2_at(0.0, 0.0, controller.model)),
        "g2_sign_change_phi1_at_phi2": {f"{p2:g}": g2_zero_phi1(p2, controller.model) for p2 in G2_PHI2},
        "margins": controller_margins(controller, plant).to_dict(),
    }
    if t_final:
        out["nominal_run"] = nominal_run(controller, plant, t_final)
    if getattr(controller, "name", "") == "dbsmc" and controller.Delta == 0:
        out["note"] = (
            "Delta = 0: sign(s_d2) has no linearization; eigenvalues are those of the equivalent "
            "control without the switching term"
        )
    return out
