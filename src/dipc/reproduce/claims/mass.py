"""The claims of section 5.1 (mass variations, Figs. 7-9)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ...analysis.linear import closed_loop
from ..formatting import fmt, pct
from ..studies import SETTLING_BANDS, Config, Run, make_controller
from .rules import Claim, fmt_ev, fmt_settling, slowest_settling, verdict, within

__all__ = ["add_mass"]


def add_mass(add: Callable, mass: list[Run], cfg: Config) -> None:
    tend = float(cfg.t_sim)
    status = {r.case: r.result.status for r in mass}
    failed = sorted(c for c, s in status.items() if s != "ok")
    nominal = next(r for r in mass if r.case == "nominal")
    for cid, sig, text, T0 in (
        ("M1", "x0", "The cart position stabilises within 2-3 s for all mass configurations.", 3.0),
        (
            "M4",
            "phi1",
            "The first pendulum angle converges near 0 rad in about 2-3 s for all mass configurations.",
            3.0,
        ),
        ("M5", "phi2", "The second pendulum angle stabilises within about 2-3 s for all mass configurations.", 3.0),
    ):
        vals = {r.case: r.metrics[f"settling_{sig}"] for r in mass}
        worst = slowest_settling(list(vals.values()))
        fastest = min((v for v in vals.values() if v is not None), default=None)
        worst_case = max(vals, key=lambda k: math.inf if vals[k] is None else vals[k])
        ok = within(worst, T0) and not failed
        reason = f"rule: every case <= 1.5 x {T0:g} s; {len(mass)} cases (nominal, each mass and all together x{', x'.join(fmt(f) for f in cfg.mass_factors)})"
        if failed:
            reason += f"; failed: {', '.join(failed)}"
        if sig == "x0":
            evs = _mass_slowest(mass)
            reason += (
                f"; slowest closed-loop eigenvalue over the plants from {fmt_ev(evs[0][1])} ({evs[0][0]}) to "
                f"{fmt_ev(evs[-1][1])} ({evs[-1][0]}) 1/s"
            )
        add(
            Claim(
                cid,
                "5.1, Fig. " + {"x0": "7", "phi1": "8", "phi2": "9"}[sig],
                text,
                f"settling from {fmt_settling(fastest, tend)} to {fmt_settling(worst, tend)} (slowest: {worst_case})",
                verdict(ok),
                reason,
            )
        )
    finals = np.array([r.result.x[-1, 0] for r in mass])
    band = SETTLING_BANDS["x0"]
    spread = float(np.max(finals) - np.min(finals))
    add(
        Claim(
            "M2",
            "5.1, Fig. 7",
            "Despite the mass changes, the stable cart position remains largely unaffected.",
            f"x0 at {fmt(tend)} s from {np.min(finals):.4f} to {np.max(finals):.4f} m (spread {spread:.3g} m)",
            verdict(spread <= band and not failed),
            f"rule: spread of the final position <= the settling band {fmt(band)} m",
        )
    )
    vals = [r.metrics["settling_x0"] for r in mass]
    nom_t = nominal.metrics["settling_x0"]
    if any(v is None for v in vals) or nom_t is None:
        ok, meas = False, "some cases not settled by the end"
    else:
        rel = (max(vals) - min(vals)) / nom_t if nom_t > 0 else math.inf
        ok, meas = (
            rel <= 0.25,
            f"cart settling times span {min(vals):.2f}-{max(vals):.2f} s ({pct(rel)} of the nominal {nom_t:.2f} s)",
        )
    add(
        Claim(
            "M3",
            "5.1, Fig. 7",
            "The convergence time is almost unaffected across the mass configurations.",
            meas,
            verdict(ok),
            "rule: spread of the cart settling times <= 25% of the nominal one; the slow cart mode moves with the masses "
            "(see M1)",
        )
    )
    unstable = [r.case for r in mass if not closed_loop(make_controller("dbsmc"), r.plant).stable]
    add(
        Claim(
            "M6",
            "5.1",
            "The system remains stable for every mass configuration.",
            f"{sum(s == 'ok' for s in status.values())}/{len(mass)} runs ok; linearized closed loop stable on "
            f"{len(mass) - len(unstable)}/{len(mass)} plants",
            verdict(not failed and not unstable),
            "controller keeps the nominal model; the plant changes"
            + (f"; unstable: {', '.join(unstable)}" if unstable else ""),
        )
    )


def _mass_slowest(mass: list[Run]) -> list[tuple[str, complex]]:
    out = [(r.case, closed_loop(make_controller("dbsmc"), r.plant).slowest) for r in mass]
    return sorted(out, key=lambda kv: kv[1].real)
