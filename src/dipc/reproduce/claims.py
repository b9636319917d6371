"""The claims check: every quantitative or comparative claim of the paper's abstract and sections
4-6, the value our runs give, and a verdict computed from it (never typed in).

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

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..analysis.linear import closed_loop, g2_at, g2_zero_phi1, settling_estimate
from ..analysis.metrics import SIGNALS, iae, truncate
from ..controllers import DBSMC
from ..params import DIPCParams
from .formatting import csv_text, fmt, md_table, pct
from .studies import SETTLING_BANDS, VELOCITY_BANDS, Config, Run, find, make_controller
from .table2 import METHODS, PAPER_TABLE2, main_rows, reductions, sensitivity_rows

__all__ = [
    "Claim",
    "HOLDS",
    "FAILS",
    "UNCHECKABLE",
    "VERDICTS",
    "build_claims",
    "claims_csv",
    "claims_md",
    "CLAIM_COLUMNS",
    "about",
    "within",
    "around",
    "approx",
]

HOLDS = "holds"
FAILS = "does not hold"
UNCHECKABLE = "cannot be checked"
VERDICTS = (HOLDS, FAILS, UNCHECKABLE)
CLAIM_COLUMNS = ["id", "section", "claim", "measured", "verdict", "reason"]

_IDX = {"x0": 0, "x0_dot": 1, "phi1": 2, "phi1_dot": 3, "phi2": 4, "phi2_dot": 5}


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


def _v(ok: bool) -> str:
    return HOLDS if ok else FAILS


def _ev(z: complex) -> str:
    z = complex(z)
    if abs(z.imag) < 1e-9:
        return f"{z.real:.3g}"
    return f"{z.real:.3g} ± {abs(z.imag):.3g}j"


def _s(v: float | None, t_end: float) -> str:
    return f"not settled by {fmt(t_end)} s" if v is None else f"{v:.2f} s"


def _worst(values: list[float | None]) -> float | None:
    """Largest settling time; ``None`` (not settled) dominates."""
    if any(v is None for v in values):
        return None
    return max(values) if values else None


# ---- the check -------------------------------------------------------------------------------


def build_claims(runs: list[Run], cfg: Config) -> list[Claim]:
    """All claims with measured values and verdicts, in a fixed order."""
    out: list[Claim] = []
    add = out.append
    T = cfg.t_sim
    P = DIPCParams()
    nom = {c: find(runs, "nominal", c, "nominal") for c in ("dbsmc", "dbsmc-sign", "lqr", "smc")}
    db = nom["dbsmc"]
    m = db.metrics
    tend = float(db.result.t[-1])
    cl = {c: closed_loop(make_controller(c), P) for c in ("dbsmc", "lqr", "smc")}
    slow = cl["dbsmc"].slowest
    est = settling_estimate(cl["dbsmc"].eigenvalues)
    sl = cl["dbsmc"].sliding
    sl_max = complex(sl[np.argmax(sl.real)])
    lin_note = (
        f"slowest closed-loop eigenvalue of the linearized DB-SMC loop {_ev(slow)} 1/s "
        f"-> 2% settling estimate {est:.1f} s"
    )

    # ---------------- section 4: nominal run ----------------
    add(
        Claim(
            "N1",
            "4, Fig. 6",
            "The control force peaks at approximately 25 N at the start.",
            f"peak |u| = {m['peak_u']:.2f} N",
            _v(approx(m["peak_u"], 25.0)),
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
            f"settles (±{fmt(SETTLING_BANDS['x0'])} m) at {_s(m['settling_x0'], tend)}",
            _v(ok),
            f"qualitative; 'gradually' indeed: {lin_note}",
        )
    )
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
        loose = _settle(db, sig, 5 * band)
        unit = "m/s" if sig == "x0_dot" else "rad/s" if sig.endswith("_dot") else "rad"
        reason = (
            f"rule: {'<= 1.5 x' if rule is within else 'in [0.5, 1.5] x'} {T0:g} s; band ±{fmt(band)} {unit}; "
            f"with a 5x wider band: {_s(loose, tend)}"
        )
        if v is not None and v < 0.5 * T0 and rule is about:
            reason += " (faster than stated)"
        if not rule(v, T0) and sig.startswith("x0"):
            reason += f"; {lin_note}"
            tc, xc, vc = _crest(db)
            reason += (
                f"; at t = {tc:.2f} s the cart crests at x0 = {xc:.3f} m with x0_dot = {vc:.2g} m/s and then "
                f"drifts back at under {np.max(np.abs(db.result.x[db.result.t > tc, 1])):.2g} m/s: "
                "a plot of the first few seconds looks settled there"
            )
        add(Claim(cid, fig, text, f"settles at {_s(v, tend)}", _v(rule(v, T0)), reason))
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
            _v(span <= 0.05 * m["peak_u"]),
            "rule: range after 5 s <= 5% of the peak",
        )
    )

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
            f"status {sg.result.status}; settling x0 {_s(ms['settling_x0'], float(sg.result.t[-1]))}, phi1 "
            f"{_s(ms['settling_phi1'], float(sg.result.t[-1]))}; |phi1| over the last 5 s up to {amp:.3g} rad; "
            f"peak |u| {ms['peak_u']:.1f} N; chattering {ms['chattering']:.3g} N/s (Delta = 5: {m['chattering']:.3g} N/s)",
            _v(settled),
            "the pure sign() law ends in a sustained oscillation (limit cycle) instead of settling; "
            "the paper's runs use the boundary layer Delta = 5 of section 4"
            if not settled
            else "settles within the horizon",
        )
    )
    frac = _inside_layer(db)
    add(
        Claim(
            "N10",
            "3 and abstract",
            "The design (Lyapunov, sliding surfaces) makes the closed loop reach and stay on s_d2 = 0, "
            "ensuring convergence.",
            f"dynamics on s_d2 = 0: eigenvalues {', '.join(_ev(z) for z in _unique(sl))} 1/s; |s_d2| < Delta for "
            f"{pct(frac)} of the nominal run",
            _v(sl_max.real < 0),
            (
                f"the motion restricted to s_d2 = 0 is unstable (max Re = {sl_max.real:.3g} 1/s): an ideal sliding mode "
                f"would diverge; the run converges only because it stays inside the boundary layer, where the law is "
                f"linear and its full closed loop is stable ({lin_note})"
            )
            if sl_max.real >= 0
            else f"sliding dynamics stable; {lin_note}",
        )
    )

    # ---------------- section 5.1: masses ----------------
    mass = [r for r in runs if r.study == "mass" and r.controller == "dbsmc"]
    if mass:
        add_mass(add, mass, cfg)
    # ---------------- section 5.2: initial conditions ----------------
    ic = [r for r in runs if r.study == "ic" and r.controller == "dbsmc"]
    if ic:
        add_ic(add, ic, cfg, db)
    # ---------------- section 5.3: disturbance ----------------
    dist = [r for r in runs if r.study == "disturbance"]
    if dist:
        add_dist(add, dist, cfg, db)
    # ---------------- section 6: Table 2 ----------------
    add_table2(add, runs, cfg)
    # ---------------- abstract: comparisons ----------------
    add_abstract(add, nom, cl, runs, cfg)
    return out


def _crest(run: Run) -> tuple[float, float, float]:
    """``(t, x0, x0_dot)`` at the cart's largest excursion (the crest of its first, slow swing)."""
    k = int(np.argmax(np.abs(run.result.x[:, 0])))
    return float(run.result.t[k]), float(run.result.x[k, 0]), float(run.result.x[k, 1])


def _settle(run: Run, sig: str, band: float) -> float | None:
    from ..analysis.metrics import settling_time

    return settling_time(run.result.t, run.result.x[:, _IDX[sig]], band)


def _unique(ev: np.ndarray) -> list[complex]:
    """Eigenvalues with conjugate pairs listed once (upper half)."""
    return [complex(z) for z in ev if z.imag >= -1e-12]


def _inside_layer(run: Run, stride: int = 10) -> float:
    c = make_controller(run.controller)
    xs = run.result.x[::stride]
    s = np.array([c.signals(x)["s_d2"] for x in xs])
    return float(np.mean(np.abs(s) < c.Delta)) if c.Delta > 0 else 0.0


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
        worst = _worst(list(vals.values()))
        fastest = min((v for v in vals.values() if v is not None), default=None)
        worst_case = max(vals, key=lambda k: math.inf if vals[k] is None else vals[k])
        ok = within(worst, T0) and not failed
        reason = f"rule: every case <= 1.5 x {T0:g} s; {len(mass)} cases (nominal, each mass and all together x{', x'.join(fmt(f) for f in cfg.mass_factors)})"
        if failed:
            reason += f"; failed: {', '.join(failed)}"
        if sig == "x0":
            evs = _mass_slowest(mass)
            reason += (
                f"; slowest closed-loop eigenvalue over the plants from {_ev(evs[0][1])} ({evs[0][0]}) to "
                f"{_ev(evs[-1][1])} ({evs[-1][0]}) 1/s"
            )
        add(
            Claim(
                cid,
                "5.1, Fig. " + {"x0": "7", "phi1": "8", "phi2": "9"}[sig],
                text,
                f"settling from {_s(fastest, tend)} to {_s(worst, tend)} (slowest: {worst_case})",
                _v(ok),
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
            _v(spread <= band and not failed),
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
            _v(ok),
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
            _v(not failed and not unstable),
            "controller keeps the nominal model; the plant changes"
            + (f"; unstable: {', '.join(unstable)}" if unstable else ""),
        )
    )


def _mass_slowest(mass: list[Run]) -> list[tuple[str, complex]]:
    out = [(r.case, closed_loop(make_controller("dbsmc"), r.plant).slowest) for r in mass]
    return sorted(out, key=lambda kv: kv[1].real)


def add_ic(add: Callable, ic: list[Run], cfg: Config, db_nominal: Run) -> None:
    P = DIPCParams()
    tend = float(cfg.t_sim)
    big = max(cfg.ic_phi1)
    failed = [r for r in ic if r.result.status != "ok"]
    g2_txt = "; ".join(
        f"g2 at {r.case} = {float(g2_at(r.info['phi1'], r.info['phi2'], P)):+.3f}" for r in ic if r.info["phi1"] == big
    )
    zeros = "; ".join(
        f"g2 changes sign at phi1 = {g2_zero_phi1(p2, P):.4f} rad for phi2 = {p2:g}"
        for p2 in cfg.ic_phi2
        if g2_zero_phi1(p2, P) is not None
    )
    fail_txt = ", ".join(f"{r.case} {r.result.status} at t = {r.result.t_fail:.3f} s" for r in failed)
    large = [r for r in ic if r.info["phi1"] == big]
    vals = [r.metrics["settling_x0"] for r in large]
    ok = all(around(v, 9.0, 10.0) for v in vals) and all(r.result.status == "ok" for r in large)
    add(
        Claim(
            "I1",
            "5.2, Fig. 10",
            "With larger initial angles the cart converges more slowly, in around 9-10 s.",
            "; ".join(_case_settling(r, "x0", tend) for r in large),
            _v(ok),
            f"rule: in [4.5, 15] s for the phi1 = {_name(big)} cases; {g2_txt}",
        )
    )
    done = [r for r in ic if r.result.status == "ok"]
    mono = []
    for p2 in cfg.ic_phi2:
        seq = sorted((r for r in done if r.info["phi2"] == p2), key=lambda r: r.info["phi1"])
        pk = [r.metrics["peak_x0"] for r in seq]
        mono.append((p2, pk, all(b >= a for a, b in zip(pk, pk[1:]))))
    add(
        Claim(
            "I2",
            "5.2, Fig. 10",
            "Larger phi1 gives larger cart oscillations.",
            "; ".join(f"phi2 = {p2:g}: peak |x0| {', '.join(f'{v:.3f}' for v in pk)} m" for p2, pk, _ in mono),
            _v(all(ok_ for _, _, ok_ in mono) and not failed),
            "rule: peak |x0| grows with phi1 at each phi2 (completed runs, phi1 ascending)"
            + (f"; failed runs: {fail_txt}" if failed else ""),
        )
    )
    for cid, sig, text, T0 in (
        ("I3", "phi1", "The first pendulum stabilises within approximately 3-4 s for every initial condition.", 4.0),
        ("I4", "phi2", "The second pendulum stabilises within about 2 s, consistently across initial conditions.", 2.0),
    ):
        vals = {r.case: (r.metrics[f"settling_{sig}"] if r.result.status == "ok" else None) for r in ic}
        worst = _worst(list(vals.values()))
        ok = within(worst, T0)
        add(
            Claim(
                cid,
                "5.2, Fig. " + ("11" if sig == "phi1" else "12"),
                text,
                "; ".join(_case_settling(r, sig, tend) for r in ic),
                _v(ok),
                f"rule: every case <= 1.5 x {T0:g} s" + (f"; failed runs: {fail_txt}" if failed else ""),
            )
        )
    add(
        Claim(
            "I5",
            "5.2",
            "The controller drives the system to convergence for all the initial conditions tested.",
            f"{len(ic) - len(failed)}/{len(ic)} runs completed" + (f"; {fail_txt}" if failed else ""),
            _v(not failed and all(r.metrics["settling_phi1"] is not None for r in ic)),
            f"eq. (25) divides by g2, the input gain of phi2_ddot: {zeros}; the controller floors |g2| at "
            f"{DBSMC().g2_min:g} — at phi1 = {_name(big)} the start is at or past the sign change; {g2_txt}",
        )
    )


def _case_settling(r: Run, sig: str, tend: float) -> str:
    if r.result.status != "ok":
        return f"{r.case}: {r.result.status} at t = {r.result.t_fail:.3f} s"
    return f"{r.case}: {_s(r.metrics['settling_' + sig], tend)}"


def _name(v: float) -> str:
    for k in (12, 10, 8):
        if abs(v - math.pi / k) < 1e-12:
            return f"pi/{k}"
    return f"{v:.4g}"


def add_dist(add: Callable, dist: list[Run], cfg: Config, db_nominal: Run | None = None) -> None:
    from ..analysis.metrics import settling_time
    from ..disturbances import DEFAULTS, describe

    tend = float(cfg.t_sim)
    db = {r.case: r for r in dist if r.controller == "dbsmc"}
    profiles = [p for p in cfg.disturbances if p in db]
    window = min(5.0, tend / 2)

    def tail(r: Run, k: int = 0) -> np.ndarray:
        t = r.result.t
        return r.result.x[t >= t[-1] - window, k]

    K0 = float(make_controller("dbsmc").gain_at_upright()[0])
    bias = DEFAULTS["bias"]["value"]
    means = {p: float(np.mean(tail(db[p]))) for p in profiles}
    meas = "; ".join(f"{p}: mean x0 over the last {fmt(window)} s {means[p]:+.3f} m" for p in profiles)
    reason = (
        "the paper does not define the disturbance; a static equilibrium needs zero net force, so the cart "
        f"offset under a constant bias b is x0 = -b / K_x0 with the DB-SMC's linear cart gain K_x0 = {K0:.4g} N/m: "
        f"{-bias / K0:+.3f} m for b = {bias:g} N"
    )
    if "bias" in db:
        reason += f" (simulated {means['bias']:+.3f} m)"
    reason += (
        f"; 0.3 m would need b = {abs(0.3 * K0):.3g} N, and a zero-mean disturbance leaves the cart near 0 — "
        "a disturbance explanation needs a non-zero mean"
    )
    if db_nominal is not None:
        tc, xc, _ = _crest(db_nominal)
        reason += (
            f"; alternatively, without any disturbance the cart's slow first swing crests at x0 = {xc:.3f} m "
            f"(t = {tc:.2f} s, zero velocity), so a plot of the first few seconds shows it 'settled' near 0.3 m"
        )
    add(
        Claim(
            "D1",
            "5.3, Fig. 13",
            "Under the actuator disturbance the cart settles at a position close to 0.3 m.",
            meas,
            UNCHECKABLE,
            reason,
        )
    )
    osc = {p: float(np.ptp(tail(db[p]))) for p in profiles if p in ("sinusoid", "noise")}
    if osc:
        add(
            Claim(
                "D2",
                "5.3, Fig. 13",
                "Small oscillations around the stable position persist while the disturbance acts.",
                "; ".join(f"{p}: peak-to-peak x0 over the last {fmt(window)} s {v:.3g} m" for p, v in osc.items()),
                _v(all(v > 1e-4 for v in osc.values())),
                "rule: persistent profiles leave a visible (> 0.1 mm) oscillation; "
                + "; ".join(describe(p) for p in osc),
            )
        )
    t_pulse = DEFAULTS["pulse"]["t_on"]
    for cid, sig, k, text, fig in (
        ("D3", "phi1", 2, "The first pendulum stabilises around 0 rad after about 2 s despite the disturbance.", "14"),
        ("D4", "phi2", 4, "The second pendulum stabilises around 0 rad after a short transient (like phi1).", "15"),
    ):
        cells, times = [], []
        for p in profiles:
            r = db[p].result
            amp = float(np.max(np.abs(tail(db[p], k))))
            band = max(SETTLING_BANDS[sig], 1.2 * amp)
            ts = settling_time(r.t, r.x[:, k], band)
            if p == "pulse" and ts is not None and ts > t_pulse:
                ts -= t_pulse
                cells.append(f"{p}: {ts:.2f} s after the pulse")
            else:
                cells.append(f"{p}: {_s(ts, tend)} (band ±{band:.2g} rad)")
            times.append(ts)
        add(
            Claim(
                cid,
                f"5.3, Fig. {fig}",
                text,
                "; ".join(cells),
                _v(within(_worst(times), 2.0)),
                f"rule: every profile <= 3 s; the band is the larger of ±{fmt(SETTLING_BANDS[sig])} rad and 1.2 x the "
                f"amplitude {sig} keeps over the last {fmt(window)} s (settling into the persistent oscillation); "
                f"for the pulse, the time to recover after it (t = {fmt(t_pulse)} s)",
            )
        )


def add_table2(add: Callable, runs: list[Run], cfg: Config) -> None:
    rows = main_rows(runs, cfg)
    by = {(r["signal"], r["method"]): r for r in rows}
    sens = sensitivity_rows(runs, cfg)
    red = {(r["signal"], r["metric"]): r for r in reductions(rows)}
    h = fmt(cfg.t_table)
    for i, s in enumerate(SIGNALS, 1):
        a, b = by[(s, "LQR")], by[(s, "DBSMC")]
        ok = b["nmae"] < a["nmae"] and b["nrmse"] < a["nrmse"]
        sub = [r for r in sens if r["signal"] == s]
        wins = sum(r["dbsmc_better"] for r in sub)
        pa, pb = PAPER_TABLE2[(s, "LQR")], PAPER_TABLE2[(s, "DBSMC")]
        add(
            Claim(
                f"T{i}",
                "6, Table 2",
                f"DB-SMC has lower NMAE and NRMSE than LQR for {s} (paper: NMAE {pb[0]:g} vs "
                f"{pa[0]:g}, NRMSE {pb[1]:g} vs {pa[1]:g}).",
                f"NMAE {b['nmae']:.4g} vs {a['nmae']:.4g}, NRMSE {b['nrmse']:.4g} vs {a['nrmse']:.4g} ({h} s)",
                _v(ok),
                f"DB-SMC lower in {wins}/{len(sub)} (horizon, LQR weights, metric) combinations of the "
                f"sensitivity table; IAE {b['iae']:.3g} vs {a['iae']:.3g}",
            )
        )
    for i, s in enumerate(SIGNALS, 4):
        rn, rr = red[(s, "nmae")], red[(s, "nrmse")]
        ok = all(r["ours"] > 0 and 0.5 * r["quoted"] <= r["ours"] <= 1.5 * r["quoted"] for r in (rn, rr))
        add(
            Claim(
                f"T{i}",
                "6",
                f"DB-SMC reduces {s}'s NMAE by {pct(rn['quoted'])} and NRMSE by {pct(rr['quoted'])} vs LQR.",
                f"ours: {pct(rn['ours'])} and {pct(rr['ours'])}",
                _v(ok),
                "rule: our reduction positive and within [0.5, 1.5] x the quoted one",
            )
        )
    bad = [r for r in red.values() if abs(r["quoted"] - r["paper_table"]) > 0.001]
    add(
        Claim(
            "T7",
            "6",
            "The percentages quoted in the text follow from the values of Table 2.",
            "; ".join(
                f"{r['signal']} {r['metric'].upper()}: quoted {pct(r['quoted'])}, table gives {pct(r['paper_table'])}"
                for r in red.values()
            ),
            _v(not bad),
            "computed from the paper's own numbers (rule: within 0.1 percentage point)"
            + (f"; inconsistent: {', '.join(r['signal'] + ' ' + r['metric'].upper() for r in bad)}" if bad else ""),
        )
    )
    match = _matching_horizons(runs, cfg)
    add(
        Claim(
            "T8",
            "6, Table 2",
            "The absolute NMAE/NRMSE values of Table 2.",
            "; ".join(
                f"{s} {meth}: NMAE {by[(s, meth)]['nmae']:.4g} (paper {PAPER_TABLE2[(s, meth)][0]:g})"
                for s in SIGNALS
                for meth in METHODS
            ),
            UNCHECKABLE,
            "the paper states neither the horizon nor the LQR weights, and the values depend on both "
            "(table2.md); horizon at which our NMAE equals the paper's: "
            + "; ".join(f"{k} {f'{v:.2f} s' if v is not None else 'none'}" for k, v in match.items()),
        )
    )


def _matching_horizons(runs: list[Run], cfg: Config) -> dict[str, float | None]:
    """For each (signal, method): the horizon in [0.5 s, t_sim] where our NMAE is closest to the paper's
    (None if it never comes within 5%)."""
    from .table2 import _run_for

    out: dict[str, float | None] = {}
    for s in SIGNALS:
        for meth in METHODS:
            r = _run_for(runs, meth).result
            y = r.x[:, _IDX[s]]
            k = np.arange(1, y.size + 1)
            mean = np.cumsum(np.abs(y)) / k
            span = np.maximum.accumulate(y) - np.minimum.accumulate(y)
            with np.errstate(divide="ignore", invalid="ignore"):
                curve = np.where(span > 0, mean / span, np.nan)
            valid = r.t >= 0.5
            target = PAPER_TABLE2[(s, meth)][0]
            err = np.where(valid, np.abs(curve - target), np.inf)
            j = int(np.nanargmin(err))
            out[f"{s} {meth}"] = float(r.t[j]) if err[j] <= 0.05 * target else None
    return out


def add_abstract(add: Callable, nom: dict[str, Run], cl: dict, runs: list[Run], cfg: Config) -> None:
    labels = ("dbsmc", "lqr", "smc")
    tend = float(cfg.t_sim)
    worst = {c: _worst([nom[c].metrics[f"settling_{s}"] for s in SIGNALS]) for c in labels}
    ok = worst["dbsmc"] is not None and all(worst[c] is None or worst["dbsmc"] <= worst[c] for c in ("lqr", "smc"))
    add(
        Claim(
            "A1",
            "abstract",
            "DB-SMC achieves fast convergence compared to traditional methods (LQR, SMC).",
            "slowest settling of x0, phi1, phi2: " + ", ".join(f"{c} {_s(worst[c], tend)}" for c in labels),
            _v(ok),
            "slowest closed-loop eigenvalues: "
            + ", ".join(
                f"{c} {_ev(cl[c].slowest)} (estimate {settling_estimate(cl[c].eigenvalues):.1f} s)" for c in labels
            ),
        )
    )
    wins, cells = 0, []
    for s in SIGNALS:
        o = {c: nom[c].metrics[f"overshoot_{s}"] for c in labels}
        better = o["dbsmc"] <= min(o["lqr"], o["smc"])
        wins += better
        cells.append(f"{s}: " + ", ".join(f"{c} {o[c]:.3g}" for c in labels))
    add(
        Claim(
            "A2",
            "abstract",
            "DB-SMC has reduced overshoot compared to traditional methods.",
            "; ".join(cells),
            _v(wins == len(SIGNALS)),
            f"overshoot past 0 (docs/metrics.md); DB-SMC smallest for {wins}/{len(SIGNALS)} signals",
        )
    )
    dist = {(r.controller, r.case): r for r in runs if r.study == "disturbance"}
    profiles = [p for p in cfg.disturbances if ("dbsmc", p) in dist]
    if not profiles:
        return
    total, won, cells = 0, 0, []
    for p in profiles:
        dev = {}
        for c in labels:
            a, b = dist[(c, p)].result, dist[(c, "none")].result
            n = min(a.t.size, b.t.size)
            dev[c] = {s: iae(a.t[:n], a.x[:n, _IDX[s]] - b.x[:n, _IDX[s]]) for s in SIGNALS}
        for s in SIGNALS:
            total += 1
            won += dev["dbsmc"][s] <= min(dev["lqr"][s], dev["smc"][s])
        cells.append(
            f"{p}: " + ", ".join(f"{c} {dev[c]['x0']:.3g}/{dev[c]['phi1']:.3g}/{dev[c]['phi2']:.3g}" for c in labels)
        )
    add(
        Claim(
            "A3",
            "abstract",
            "DB-SMC has strong disturbance rejection compared to traditional methods.",
            "IAE of the disturbance-induced deviation (disturbed - undisturbed run) of x0/phi1/phi2 [m s / rad s]: "
            + "; ".join(cells),
            _v(won == total),
            f"DB-SMC smallest in {won}/{total} (profile, signal) pairs; same profile and seed for every controller",
        )
    )


def claims_csv(claims: list[Claim]) -> str:
    return csv_text(CLAIM_COLUMNS, [c.row() for c in claims])


def claims_md(claims: list[Claim]) -> str:
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    head = (
        "# Claims check\n\nEvery quantitative or comparative claim of the abstract and sections 4-6 "
        "(and the two design claims of section 3 they rest on), the value our runs give, and the verdict "
        "under the tolerance rules of docs/reproduction.md.  "
        + ", ".join(f"{counts[v]} {v}" for v in VERDICTS)
        + ".\n\n"
    )
    return head + md_table(
        ["id", "section", "claim", "measured", "verdict", "reason"],
        [[c.id, c.section, c.claim, c.measured, f"**{c.verdict}**", c.reason] for c in claims],
    )
