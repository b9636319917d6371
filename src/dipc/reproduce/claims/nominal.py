"""The claims of section 4 (the nominal run, Figs. 3-6) and the two design claims of section 3."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...analysis.linear import settling_estimate
from ...analysis.metrics import SIGNALS, truncate
from ..formatting import fmt, pct
from ..studies import SETTLING_BANDS, VELOCITY_BANDS, Run, make_controller
from .rules import Claim, about, approx, crest, fmt_ev, fmt_settling, settle, unique_ev, verdict, within

__all__ = ["add_nominal"]


def add_nominal(add: Callable, nom: dict[str, Run], cl: dict, T: float) -> None:
    """N1-N10, in order.  ``nom``: the nominal run of each controller label; ``cl``: the linearized
    closed loops of dbsmc, lqr and smc on the nominal plant; ``T``: the horizon."""
    db = nom["dbsmc"]
    lin = cl["dbsmc"]
    lin_note = (
        f"slowest closed-loop eigenvalue of the linearized DB-SMC loop {fmt_ev(lin.slowest)} 1/s "
        f"-> 2% settling estimate {settling_estimate(lin.eigenvalues):.1f} s"
    )
    _force_and_cart(add, db, lin_note)
    _settling(add, db, lin_note)
    _steady_force(add, db)
    _sign_law(add, nom, T)
    _sliding(add, db, cl, lin_note)


def _force_and_cart(add: Callable, db: Run, lin_note: str) -> None:
    """N1, N2: the force surge and the cart's overshoot."""
    m = db.metrics
    tend = float(db.result.t[-1])
    add(
        Claim(
            "N1",
            "4, Fig. 6",
            "The control force peaks at approximately 25 N at the start.",
            f"peak |u| = {m['peak_u']:.2f} N",
            verdict(approx(m["peak_u"], 25.0)),
            f"rule: within ±20% of 25 N; the peak occurs at t = {db.result.t[int(np.argmax(np.abs(db.result.u[:-1])))]:.3f} s",
        )
    )
    ok = m["overshoot_x0"] > SETTLING_BANDS["x0"] and m["settling_x0"] is not None
    add(
        Claim(
            "N2",
            "4, Fig. 3a",
            "The cart position shows a noticeable overshoot, then gradually converges to the reference.",
            f"first swing {m['undershoot_x0']:.3f} m, overshoot past 0 {m['overshoot_x0']:.3f} m, "
            f"settles (±{fmt(SETTLING_BANDS['x0'])} m) at {fmt_settling(m['settling_x0'], tend)}",
            verdict(ok),
            f"qualitative; 'gradually' indeed: {lin_note}",
        )
    )


def _settling(add: Callable, db: Run, lin_note: str) -> None:
    """N3-N7: the settling times of section 4."""
    m = db.metrics
    tend = float(db.result.t[-1])
    for cid, fig, sig, T0, text in (
        ("N3", "4, Fig. 3b", "x0_dot", 3.0, "The cart velocity stabilises near zero after approximately 3 s."),
        (
            "N4",
            "4, Fig. 4a",
            "phi1",
            3.0,
            "The first pendulum angle stabilises around the equilibrium within approximately 3 s.",
        ),
        ("N5", "4, Fig. 4b", "phi1_dot", 2.0, "The first pendulum's angular velocity reaches steady state around 2 s."),
        ("N6", "4, Fig. 5a", "phi2", 4.0, "The second pendulum angle settles to its steady state around 4 s."),
        (
            "N7",
            "4, Fig. 5b",
            "phi2_dot",
            2.5,
            "The second pendulum's angular velocity converges approximately 2.5 s after the start.",
        ),
    ):
        band = {**SETTLING_BANDS, **VELOCITY_BANDS}[sig]
        v = m[f"settling_{sig}"]
        rule = within if "within" in text else about
        loose = settle(db, sig, 5 * band)
        unit = "m/s" if sig == "x0_dot" else "rad/s" if sig.endswith("_dot") else "rad"
        reason = (
            f"rule: {'<= 1.5 x' if rule is within else 'in [0.5, 1.5] x'} {T0:g} s; band ±{fmt(band)} {unit}; "
            f"with a 5x wider band: {fmt_settling(loose, tend)}"
        )
        if v is not None and v < 0.5 * T0 and rule is about:
            reason += " (faster than stated)"
        if not rule(v, T0) and sig.startswith("x0"):
            reason += f"; {lin_note}"
            tc, xc, vc = crest(db)
            reason += (
                f"; at t = {tc:.2f} s the cart crests at x0 = {xc:.3f} m with x0_dot = {vc:.2g} m/s and then "
                f"drifts back at under {np.max(np.abs(db.result.x[db.result.t > tc, 1])):.2g} m/s: "
                "a plot of the first few seconds looks settled there"
            )
        add(Claim(cid, fig, text, f"settles at {fmt_settling(v, tend)}", verdict(rule(v, T0)), reason))


def _steady_force(add: Callable, db: Run) -> None:
    """N8: the force after the surge."""
    m = db.metrics
    tail = db.result.t >= 5.0
    u_tail = db.result.u[:-1][tail[:-1]]
    span = float(np.max(u_tail) - np.min(u_tail)) if u_tail.size else float("nan")
    add(
        Claim(
            "N8",
            "4, Fig. 6",
            "After the surge the force quickly settles to a nearly constant value with minimal oscillations.",
            f"range of u for t >= 5 s: {span:.3g} N ({pct(span / m['peak_u'])} of the peak); chattering index "
            f"{m['chattering']:.3g} N/s",
            verdict(span <= 0.05 * m["peak_u"]),
            "rule: range after 5 s <= 5% of the peak",
        )
    )


def _sign_law(add: Callable, nom: dict[str, Run], T: float) -> None:
    """N9: eq. (25) as printed, with sign()."""
    m = nom["dbsmc"].metrics
    sg = nom["dbsmc-sign"]
    ms = sg.metrics
    tail_s = truncate(sg.result, T)
    last = tail_s.t >= tail_s.t[-1] - 5.0
    amp = float(np.max(np.abs(tail_s.x[last, 2]))) if np.any(last) else float("nan")
    settled = all(ms[f"settling_{s}"] is not None for s in SIGNALS) and sg.result.status == "ok"
    add(
        Claim(
            "N9",
            "3, eq. (25)",
            "The control law of eq. (25) (with sign(s_d2), as printed) stabilises the system.",
            f"status {sg.result.status}; settling x0 {fmt_settling(ms['settling_x0'], float(sg.result.t[-1]))}, phi1 "
            f"{fmt_settling(ms['settling_phi1'], float(sg.result.t[-1]))}; |phi1| over the last 5 s up to {amp:.3g} rad; "
            f"peak |u| {ms['peak_u']:.1f} N; chattering {ms['chattering']:.3g} N/s (Delta = 5: {m['chattering']:.3g} N/s)",
            verdict(settled),
            "the pure sign() law ends in a sustained oscillation (limit cycle) instead of settling; "
            "the paper's runs use the boundary layer Delta = 5 of section 4"
            if not settled
            else "settles within the horizon",
        )
    )


def _sliding(add: Callable, db: Run, cl: dict, lin_note: str) -> None:
    """N10: the motion on the sliding surface."""
    sl = cl["dbsmc"].sliding
    sl_max = complex(sl[np.argmax(sl.real)])
    frac = _inside_layer(db)
    add(
        Claim(
            "N10",
            "3 and abstract",
            "The design (Lyapunov, sliding surfaces) makes the closed loop reach and stay on s_d2 = 0, "
            "ensuring convergence.",
            f"dynamics on s_d2 = 0: eigenvalues {', '.join(fmt_ev(z) for z in unique_ev(sl))} 1/s; |s_d2| < Delta for "
            f"{pct(frac)} of the nominal run",
            verdict(sl_max.real < 0),
            (
                f"the motion restricted to s_d2 = 0 is unstable (max Re = {sl_max.real:.3g} 1/s): an ideal sliding mode "
                f"would diverge; the run converges only because it stays inside the boundary layer, where the law is "
                f"linear and its full closed loop is stable ({lin_note})"
            )
            if sl_max.real >= 0
            else f"sliding dynamics stable; {lin_note}",
        )
    )


def _inside_layer(run: Run, stride: int = 10) -> float:
    c = make_controller(run.controller)
    xs = run.result.x[::stride]
    s = np.array([c.signals(x)["s_d2"] for x in xs])
    return float(np.mean(np.abs(s) < c.Delta)) if c.Delta > 0 else 0.0
