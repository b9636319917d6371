"""Table 2 of the paper (NMAE / NRMSE, LQR vs DB-SMC), our values beside it, and its sensitivity
to the two things the paper does not state: the horizon and the LQR weights."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..analysis.metrics import SIGNALS, iae, nmae, nrmse, settling_time, truncate
from ..tables import STATE_INDEX
from .formatting import csv_text, fmt, md_table, pct
from .studies import SETTLING_BANDS, Config, Run, find

__all__ = [
    "PAPER_TABLE2",
    "PAPER_REDUCTIONS",
    "METHODS",
    "run_for",
    "main_rows",
    "sensitivity_rows",
    "reductions",
    "TABLE2_COLUMNS",
    "SENSITIVITY_COLUMNS",
    "table2_csv",
    "sensitivity_csv",
    "table2_md",
    "normalisation",
]

#: Paper Table 2: (signal, method) -> (NMAE, NRMSE).
PAPER_TABLE2: dict[tuple[str, str], tuple[float, float]] = {
    ("x0", "LQR"): (0.126060, 0.315009),
    ("x0", "DBSMC"): (0.074983, 0.218164),
    ("phi1", "LQR"): (0.074493, 0.225001),
    ("phi1", "DBSMC"): (0.062164, 0.209502),
    ("phi2", "LQR"): (0.082331, 0.232393),
    ("phi2", "DBSMC"): (0.067422, 0.210998),
}
#: Reductions DB-SMC vs LQR quoted in the text of section 6: (signal, metric) -> fraction.
PAPER_REDUCTIONS: dict[tuple[str, str], float] = {
    ("x0", "nmae"): 0.405,
    ("x0", "nrmse"): 0.308,
    ("phi1", "nmae"): 0.245,
    ("phi2", "nmae"): 0.181,
    ("phi1", "nrmse"): 0.108,
    ("phi2", "nrmse"): 0.092,
}
#: Table 2 method name -> reproduction controller label.
METHODS: dict[str, str] = {"LQR": "lqr", "DBSMC": "dbsmc"}

TABLE2_COLUMNS = [
    "signal",
    "method",
    "horizon_s",
    "lqr_weighting",
    "status",
    "paper_nmae",
    "nmae",
    "paper_nrmse",
    "nrmse",
    "iae",
    "range",
    "settling",
]
SENSITIVITY_COLUMNS = ["horizon_s", "lqr_weighting", "signal", "metric", "lqr", "dbsmc", "dbsmc_better"]


def run_for(runs: list[Run], method: str, weighting: str = "default") -> Run:
    """The run behind a Table 2 method (``"LQR"`` with the given weighting, or ``"DBSMC"``)."""
    if method == "LQR":
        return find(runs, "lqr-weights", "lqr", weighting)
    return find(runs, "nominal", "dbsmc", "nominal")


def _measure(run: Run, signal: str, horizon: float) -> dict[str, Any]:
    r = truncate(run.result, horizon)
    y = r.x[:, STATE_INDEX[signal]]
    return {
        "status": run.result.status if (run.result.t_fail is None or run.result.t_fail <= horizon) else "ok",
        "nmae": nmae(y),
        "nrmse": nrmse(y),
        "iae": iae(r.t, y),
        "range": float(np.max(y) - np.min(y)),
        "settling": settling_time(r.t, y, SETTLING_BANDS[signal]),
        "t_end": float(r.t[-1]),
    }


def main_rows(runs: list[Run], cfg: Config) -> list[dict[str, Any]]:
    """Table 2 at the main horizon ``cfg.t_table``, default LQR weights."""
    rows = []
    for s in SIGNALS:
        for method in METHODS:
            m = _measure(run_for(runs, method), s, cfg.t_table)
            p = PAPER_TABLE2[(s, method)]
            rows.append(
                {
                    "signal": s,
                    "method": method,
                    "horizon_s": m["t_end"],
                    "lqr_weighting": "default",
                    "status": m["status"],
                    "paper_nmae": p[0],
                    "nmae": m["nmae"],
                    "paper_nrmse": p[1],
                    "nrmse": m["nrmse"],
                    "iae": m["iae"],
                    "range": m["range"],
                    "settling": m["settling"],
                }
            )
    return rows


def reductions(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """DB-SMC's reduction vs LQR: quoted in the text, implied by the paper's own table, ours."""
    by = {(r["signal"], r["method"]): r for r in rows}
    out = []
    for s in SIGNALS:
        for metric in ("nmae", "nrmse"):
            lqr, db = by[(s, "LQR")], by[(s, "DBSMC")]
            table = 1.0 - db[f"paper_{metric}"] / lqr[f"paper_{metric}"]
            ours = 1.0 - db[metric] / lqr[metric] if lqr[metric] else float("nan")
            out.append(
                {
                    "signal": s,
                    "metric": metric,
                    "quoted": PAPER_REDUCTIONS[(s, metric)],
                    "paper_table": table,
                    "ours": ours,
                }
            )
    return out


def sensitivity_rows(runs: list[Run], cfg: Config) -> list[dict[str, Any]]:
    rows = []
    db = run_for(runs, "DBSMC")
    for h in cfg.horizons:
        for w in cfg.weightings:
            lq = run_for(runs, "LQR", w)
            for s in SIGNALS:
                a, b = _measure(lq, s, h), _measure(db, s, h)
                for metric in ("nmae", "nrmse"):
                    rows.append(
                        {
                            "horizon_s": h,
                            "lqr_weighting": w,
                            "signal": s,
                            "metric": metric,
                            "lqr": a[metric],
                            "dbsmc": b[metric],
                            "dbsmc_better": bool(b[metric] < a[metric]),
                        }
                    )
    return rows


def normalisation(runs: list[Run], cfg: Config) -> dict[str, Any]:
    """Numbers behind 'what the normalisation rewards': range and IAE of each method at the main horizon."""
    out: dict[str, Any] = {}
    for s in SIGNALS:
        for method in METHODS:
            m = _measure(run_for(runs, method), s, cfg.t_table)
            out[(s, method)] = m
    return out


def table2_csv(rows) -> str:
    return csv_text(TABLE2_COLUMNS, rows)


def sensitivity_csv(rows) -> str:
    return csv_text(SENSITIVITY_COLUMNS, rows)


def sensitivity_table(rows, cfg: Config) -> tuple[list[str], list[list[str]]]:
    by = {(r["horizon_s"], r["lqr_weighting"], r["signal"], r["metric"]): r for r in rows}
    header = (
        ["horizon [s]", "LQR weights"]
        + [f"{s} {m.upper()} LQR / DB-SMC" for s in SIGNALS for m in ("nmae", "nrmse")]
        + ["DB-SMC better (of 6)"]
    )
    body = []
    for h in cfg.horizons:
        for w in cfg.weightings:
            cells = []
            wins = 0
            for s in SIGNALS:
                for m in ("nmae", "nrmse"):
                    r = by[(h, w, s, m)]
                    wins += r["dbsmc_better"]
                    cells.append(f"{fmt(r['lqr'], '%.4f')} / {fmt(r['dbsmc'], '%.4f')}")
            body.append([fmt(h), w, *cells, str(wins)])
    return header, body


def main_table(rows) -> tuple[list[str], list[list[str]]]:
    header = [
        "signal",
        "method",
        "NMAE paper",
        "NMAE ours",
        "NRMSE paper",
        "NRMSE ours",
        "IAE ours",
        "range ours",
        "status",
    ]
    return header, [
        [
            r["signal"],
            r["method"],
            fmt(r["paper_nmae"]),
            fmt(r["nmae"]),
            fmt(r["paper_nrmse"]),
            fmt(r["nrmse"]),
            fmt(r["iae"]),
            fmt(r["range"]),
            r["status"],
        ]
        for r in rows
    ]


def reductions_table(red) -> tuple[list[str], list[list[str]]]:
    return (
        ["signal", "metric", "quoted", "paper table", "ours"],
        [[r["signal"], r["metric"].upper(), pct(r["quoted"]), pct(r["paper_table"]), pct(r["ours"])] for r in red],
    )


MAIN_NOTE = (
    "Our values: nominal initial state, horizon {h} s, dt = {dt} s, reference 0, normalised by each "
    "signal's range (eq. 26-27, docs/metrics.md), default LQR weights."
)
REDUCTION_NOTE = (
    "`quoted`: the percentage in the text of section 6; `paper table`: the reduction implied by the "
    "paper's own Table 2; `ours`: from our runs."
)
SENSITIVITY_NOTE = (
    "Each cell: LQR / DB-SMC (DB-SMC does not depend on the LQR weights).  Weightings: `default` "
    "Bryson Q, R; `R*10`, `R/10`; `Q_x0*25` (cart position weighted 25x)."
)


def table2_md(rows, red, sens, cfg: Config, norm: dict) -> str:
    """Markdown of Table 2 beside the paper, the reductions, the sensitivity and the normalisation note."""
    parts = [
        "# Table 2: NMAE and NRMSE, LQR vs DB-SMC\n",
        MAIN_NOTE.format(h=fmt(cfg.t_table), dt=fmt(cfg.dt)) + "\n",
        md_table(*main_table(rows)),
        "\n## DB-SMC's reduction vs LQR\n\n" + REDUCTION_NOTE + "\n",
        md_table(*reductions_table(red)),
        "\n## Sensitivity to the horizon and the LQR weights\n\n" + SENSITIVITY_NOTE + "\n",
        md_table(*sensitivity_table(sens, cfg)),
        "\n## What the normalisation rewards\n\n" + normalisation_text(norm, cfg) + "\n",
    ]
    return "\n".join(parts)


def normalisation_text(norm: dict, cfg: Config) -> str:
    lines = []
    for s in SIGNALS:
        a, b = norm[(s, "LQR")], norm[(s, "DBSMC")]
        lines.append(
            f"- {s}: DB-SMC IAE {fmt(b['iae'], '%.4g')} vs LQR {fmt(a['iae'], '%.4g')} "
            f"({'larger' if b['iae'] > a['iae'] else 'smaller'} by x{fmt(max(b['iae'], a['iae']) / max(min(b['iae'], a['iae']), 1e-300), '%.3g')}); "
            f"range {fmt(b['range'], '%.4g')} vs {fmt(a['range'], '%.4g')}; "
            f"NMAE {fmt(b['nmae'], '%.4g')} vs {fmt(a['nmae'], '%.4g')}."
        )
    return (
        "Eq. (26)-(27) divide by the signal's own range, so a controller whose signal swings further gets a "
        "larger denominator: NMAE/NRMSE measure how long a signal stays near its extremes relative to its "
        "span, not how large the error is, and they fall as the horizon grows for any signal that has "
        f"converged (more near-zero samples in the mean).  At {fmt(cfg.t_table)} s:\n\n" + "\n".join(lines)
    )
