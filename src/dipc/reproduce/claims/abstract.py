"""The comparative claims of the abstract: convergence, overshoot and disturbance rejection against LQR and SMC."""

from __future__ import annotations

from collections.abc import Callable

from ...analysis.linear import settling_estimate
from ...analysis.metrics import SIGNALS, iae
from ...tables import STATE_INDEX
from ..studies import Config, Run
from .rules import Claim, fmt_ev, fmt_settling, slowest_settling, verdict

__all__ = ["add_abstract"]


def add_abstract(add: Callable, nom: dict[str, Run], cl: dict, runs: list[Run], cfg: Config) -> None:
    labels = ("dbsmc", "lqr", "smc")
    tend = float(cfg.t_sim)
    worst = {c: slowest_settling([nom[c].metrics[f"settling_{s}"] for s in SIGNALS]) for c in labels}
    ok = worst["dbsmc"] is not None and all(worst[c] is None or worst["dbsmc"] <= worst[c] for c in ("lqr", "smc"))
    add(
        Claim(
            "A1",
            "abstract",
            "DB-SMC achieves fast convergence compared to traditional methods (LQR, SMC).",
            "slowest settling of x0, phi1, phi2: " + ", ".join(f"{c} {fmt_settling(worst[c], tend)}" for c in labels),
            verdict(ok),
            "slowest closed-loop eigenvalues: "
            + ", ".join(
                f"{c} {fmt_ev(cl[c].slowest)} (estimate {settling_estimate(cl[c].eigenvalues):.1f} s)" for c in labels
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
            verdict(wins == len(SIGNALS)),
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
            dev[c] = {s: iae(a.t[:n], a.x[:n, STATE_INDEX[s]] - b.x[:n, STATE_INDEX[s]]) for s in SIGNALS}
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
            verdict(won == total),
            f"DB-SMC smallest in {won}/{total} (profile, signal) pairs; same profile and seed for every controller",
        )
    )
