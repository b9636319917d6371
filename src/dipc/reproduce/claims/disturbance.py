"""The claims of section 5.3 (the actuator disturbance, Figs. 13-15)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...analysis.metrics import settling_time
from ...disturbances import DEFAULTS, describe
from ..formatting import fmt
from ..studies import SETTLING_BANDS, Config, Run, make_controller
from .rules import UNCHECKABLE, Claim, crest, fmt_settling, slowest_settling, verdict, within

__all__ = ["add_dist"]


def add_dist(add: Callable, dist: list[Run], cfg: Config, db_nominal: Run | None = None) -> None:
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
        tc, xc, _ = crest(db_nominal)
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
                verdict(all(v > 1e-4 for v in osc.values())),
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
                cells.append(f"{p}: {fmt_settling(ts, tend)} (band ±{band:.2g} rad)")
            times.append(ts)
        add(
            Claim(
                cid,
                f"5.3, Fig. {fig}",
                text,
                "; ".join(cells),
                verdict(within(slowest_settling(times), 2.0)),
                f"rule: every profile <= 3 s; the band is the larger of ±{fmt(SETTLING_BANDS[sig])} rad and 1.2 x the "
                f"amplitude {sig} keeps over the last {fmt(window)} s (settling into the persistent oscillation); "
                f"for the pulse, the time to recover after it (t = {fmt(t_pulse)} s)",
            )
        )
