"""The claims of section 5.2 (initial conditions, Figs. 10-12)."""

from __future__ import annotations

from collections.abc import Callable

from ...analysis.linear import g2_at, g2_zero_phi1
from ...controllers import DBSMC
from ...params import DIPCParams
from ..studies import Config, Run, angle_name
from .rules import Claim, around, fmt_settling, slowest_settling, verdict, within

__all__ = ["add_ic"]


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
            verdict(ok),
            f"rule: in [4.5, 15] s for the phi1 = {angle_name(big)} cases; {g2_txt}",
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
            verdict(all(ok_ for _, _, ok_ in mono) and not failed),
            "rule: peak |x0| grows with phi1 at each phi2 (completed runs, phi1 ascending)"
            + (f"; failed runs: {fail_txt}" if failed else ""),
        )
    )
    for cid, sig, text, T0 in (
        ("I3", "phi1", "The first pendulum stabilises within approximately 3-4 s for every initial condition.", 4.0),
        ("I4", "phi2", "The second pendulum stabilises within about 2 s, consistently across initial conditions.", 2.0),
    ):
        vals = {r.case: (r.metrics[f"settling_{sig}"] if r.result.status == "ok" else None) for r in ic}
        worst = slowest_settling(list(vals.values()))
        ok = within(worst, T0)
        add(
            Claim(
                cid,
                "5.2, Fig. " + ("11" if sig == "phi1" else "12"),
                text,
                "; ".join(_case_settling(r, sig, tend) for r in ic),
                verdict(ok),
                f"rule: every case <= 1.5 x {T0:g} s" + (f"; failed runs: {fail_txt}" if failed else ""),
            )
        )
    add(
        Claim(
            "I5",
            "5.2",
            "The controller drives the system to convergence for all the initial conditions tested.",
            f"{len(ic) - len(failed)}/{len(ic)} runs completed" + (f"; {fail_txt}" if failed else ""),
            verdict(not failed and all(r.metrics["settling_phi1"] is not None for r in ic)),
            f"eq. (25) divides by g2, the input gain of phi2_ddot: {zeros}; the controller floors |g2| at "
            f"{DBSMC().g2_min:g} — at phi1 = {angle_name(big)} the start is at or past the sign change; {g2_txt}",
        )
    )


def _case_settling(r: Run, sig: str, tend: float) -> str:
    if r.result.status != "ok":
        return f"{r.case}: {r.result.status} at t = {r.result.t_fail:.3f} s"
    return f"{r.case}: {fmt_settling(r.metrics['settling_' + sig], tend)}"
