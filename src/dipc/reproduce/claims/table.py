"""The claims of section 6 (Table 2): DB-SMC against LQR, the quoted reductions, the absolute values."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...analysis.metrics import SIGNALS
from ...tables import STATE_INDEX
from ..formatting import fmt, pct
from ..studies import Config, Run
from ..table2 import METHODS, PAPER_TABLE2, main_rows, reductions, run_for, sensitivity_rows
from .rules import UNCHECKABLE, Claim, verdict

__all__ = ["add_table2"]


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
                verdict(ok),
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
                verdict(ok),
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
            verdict(not bad),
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
    out: dict[str, float | None] = {}
    for s in SIGNALS:
        for meth in METHODS:
            r = run_for(runs, meth).result
            y = r.x[:, STATE_INDEX[s]]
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
