"""Writing a sweep's files: per-run CSV, figures, ``summary.json`` and ``report.md``.

Each writer takes a :class:`~dipc.sweeps.runner.SweepDir` and the computed result; every file goes
through :func:`dipc.io.atomic_write`, and the same result gives the same bytes.
"""

from __future__ import annotations

import numpy as np

from ..tables import STATE_NAMES
from .output import csv_text, json_text, per_run_table
from .roa import g2_edge_gaps, g2_edges

__all__ = ["save_png", "write_roa", "ROA_OUTPUTS", "md_table"]

ROA_OUTPUTS = ("roa.csv", "roa_success.png", "roa_settling.png", "roa_sample.png", "roa_fraction.png")


def save_png(d, name: str, fig) -> None:
    """Save ``fig`` as ``d/name`` (atomic, reproducible bytes: :func:`dipc.plotting.save_figure`)."""
    from ..plotting import save_figure

    save_figure(fig, d.path / name)


def md_table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def _g2_line(res, model) -> np.ndarray | None:
    edges = g2_edges(res, model)
    if edges is None:
        return None
    pts = [(e["g2_zero_phi1"], e["phi2"]) for e in edges if e["g2_zero_phi1"] is not None]
    return np.array(pts) if pts else None


def write_roa(d, res, *, options: dict, model=None) -> dict:
    """Write a ROA result to ``d``; returns the summary."""
    from ..params import DIPCParams
    from . import figures

    model = model or DIPCParams()
    rs = res.runset
    grid = res.axes is not None
    inputs = {a: rs.x0[:, STATE_NAMES.index(a)] for a in (res.axes if grid else STATE_NAMES)}
    header, rows = per_run_table(rs.names, rs.ctrl, inputs, res.results, res.success_flags)
    d.write_text("roa.csv", csv_text(header, rows))
    summary = {"mode": "grid" if grid else "sample", "options": options, **res.summary()}
    if grid:
        summary["axes"] = list(res.axes)
        summary["grid"] = [len(v) for v in res.values]
        summary["ranges"] = [[float(v[0]), float(v[-1])] for v in res.values]
        edges = g2_edges(res, model)
        if edges is not None:
            summary["g2_edges"] = edges
            step = float(res.values[0][1] - res.values[0][0]) if len(res.values[0]) > 1 else 0.0
            summary["g2_edge_gap"] = {
                "grid_step_phi1": step,
                **g2_edge_gaps(edges, res.names, float(res.values[0][-1]), step),
            }
        line = _g2_line(res, model)
        save_png(d, "roa_success.png", figures.roa_maps(res, kind="success", g2_zero=line))
        save_png(d, "roa_settling.png", figures.roa_maps(res, kind="settling", g2_zero=line))
    else:
        save_png(d, "roa_sample.png", figures.roa_sample_figure(res))
        fr = [summary["controllers"][n]["fraction"] for n in res.names]
        iv = [summary["controllers"][n]["wilson95"] for n in res.names]
        save_png(d, "roa_fraction.png", figures.fraction_bars(res.names, fr, iv, title="sampled ROA"))
    d.write_text("summary.json", json_text(summary))
    d.write_text("report.md", roa_report(summary, res))
    return summary


def roa_report(summary: dict, res) -> str:
    grid = summary["mode"] == "grid"
    out = [f"# Region of attraction ({summary['mode']})", "", "Options: `summary.json` (`options`).", ""]
    out.append(res.success_criterion.describe() + ".")
    out.append("")
    if grid:
        (a0, a1), (r0, r1) = summary["axes"], summary["ranges"]
        g = summary["grid"]
        out.append(f"Grid {g[0]} x {g[1]}: {a0} in [{r0[0]:g}, {r0[1]:g}], {a1} in [{r1[0]:g}, {r1[1]:g}].")
    else:
        out.append(f"{res.success.shape[1]} initial states drawn uniformly from the box of the command's ranges.")
    out.append("")
    rows = []
    for name, c in summary["controllers"].items():
        lo, hi = c["wilson95"]
        med = "" if c["settling_median"] is None else f"{c['settling_median']:.3g}"
        rows.append(
            [
                name,
                f"{c['successes']}/{c['points']}",
                f"{100 * c['fraction']:.1f} %",
                f"[{100 * lo:.1f}, {100 * hi:.1f}] %",
                med,
            ]
        )
    out.append(
        md_table(["controller", "successes", "fraction", "95 % Wilson", "median settling of the angles [s]"], rows)
    )
    if "g2_edges" in summary:
        out.append("ROA edge along phi1 >= 0 (largest phi1 up to which every grid point succeeds) beside the zero of")
        out.append("the DB-SMC's divisor g2 at rest, for a few phi2 rows:")
        out.append("")
        edges = summary["g2_edges"]
        pick = sorted({int(round(i)) for i in np.linspace(0, len(edges) - 1, min(9, len(edges)))})
        names = list(summary["controllers"])
        rows = []
        for i in pick:
            e = edges[i]
            z = e["g2_zero_phi1"]
            rows.append(
                [f"{e['phi2']:.3g}", "" if z is None else f"{z:.4g}"]
                + ["" if e[n] is None else f"{e[n]:.4g}" for n in names]
            )
        out.append(md_table(["phi2 [rad]", "g2 = 0 at phi1 [rad]"] + [f"{n} edge [rad]" for n in names], rows))
        gap = summary["g2_edge_gap"]
        out.append(
            f"g2 zero minus the edge over the phi2 rows where both lie in the grid (phi1 step {gap['grid_step_phi1']:.4g} rad):"
        )
        out.append("")
        for n in names:
            g = gap[n]
            if g["rows"]:
                out.append(
                    f"* {n}: {g['rows']} rows, from {g['min']:.4g} to {g['max']:.4g} rad; in "
                    f"{g['last_point_before_zero']} of them the edge is the last grid point before the zero"
                )
        out.append("")
    return "\n".join(out) + "\n"


MC_OUTPUTS = ("montecarlo.csv", "montecarlo_success.png", "montecarlo_metrics.png")
_UNITS = {"settling_x0": "s", "settling_phi1": "s", "settling_phi2": "s", "peak_u": "N"}
_UNITS |= {"iae_x0": "m s", "iae_phi1": "rad s", "iae_phi2": "rad s"}


def write_montecarlo(d, res, *, options: dict) -> dict:
    """Write a Monte Carlo result to ``d``; returns the summary."""
    from . import figures
    from .output import REPORTED_METRICS, col

    rs = res.runset
    k = len(rs.names)
    inputs = {name: np.tile(v, k) for name, v in res.drawn.items()}
    header, rows = per_run_table(rs.names, rs.ctrl, inputs, res.results, res.success)
    d.write_text("montecarlo.csv", csv_text(header, rows))
    summary = {"options": options, **res.summary()}
    fr = [summary["controllers"][n]["fraction"] for n in rs.names]
    iv = [summary["controllers"][n]["wilson95"] for n in rs.names]
    save_png(d, "montecarlo_success.png", figures.fraction_bars(rs.names, fr, iv, title=f"Monte Carlo, {res.n} plants"))
    per_metric = {}
    for m in REPORTED_METRICS:
        per_metric[m] = [
            np.where(res.success[res.per_controller(i)], col(res.results[res.per_controller(i)], m), np.nan)
            for i in range(k)
        ]
    save_png(d, "montecarlo_metrics.png", figures.metric_boxes(rs.names, per_metric, _UNITS))
    d.write_text("summary.json", json_text(summary))
    d.write_text("report.md", montecarlo_report(summary, res))
    return summary


def montecarlo_report(summary: dict, res) -> str:
    out = ["# Monte Carlo", "", "Options: `summary.json` (`options`).", "", res.success_criterion.describe() + ".", ""]
    rows = []
    for name, c in summary["controllers"].items():
        lo, hi = c["wilson95"]
        med = {m: c["metrics"][m]["median"] for m in ("settling_phi1", "settling_phi2", "settling_x0", "peak_u")}
        cells = ["" if v is None else f"{v:.3g}" for v in med.values()]
        rows.append(
            [
                name,
                f"{c['successes']}/{summary['cases']}",
                f"{100 * c['fraction']:.1f} %",
                f"[{100 * lo:.1f}, {100 * hi:.1f}] %",
                *cells,
            ]
        )
    head = [
        "controller",
        "successes",
        "fraction",
        "95 % Wilson",
        "median settling phi1 [s]",
        "phi2 [s]",
        "x0 [s]",
        "median peak u [N]",
    ]
    out.append(md_table(head, rows))
    out.append("Medians over the successful runs that settle (band 0.01 m / 0.01 rad, docs/metrics.md).")
    return "\n".join(out) + "\n"


BENCH_OUTPUTS = ("benchmark.csv", "scores.csv", "scores.md", "benchmark_severity.png")


def _score_rows(scores: dict, crits) -> tuple[list[str], list[list[str]], list[list[str]]]:
    header = ["controller", "overall", *crits]
    rows, crit_rows = [], []
    for name, s in scores.items():
        rows.append([name, f"{s['overall']:.3f}", *(f"{s['criteria'][c]['score']:.3f}" for c in crits)])
        crit_rows.append(
            [
                name,
                "",
                *("" if s["criteria"][c]["critical"] is None else f"{s['criteria'][c]['critical']:.4g}" for c in crits),
            ]
        )
    return header, rows, crit_rows


def write_benchmark(d, res, *, options: dict) -> dict:
    """Write a benchmark result to ``d``; returns the summary."""
    from . import figures

    rs = res.runset
    k = len(rs.names)
    t = res.table
    sev = np.array(t["severity"], dtype=float)
    inputs = {
        "criterion": np.tile(np.array(t["criterion"], dtype=object), k),
        "level": np.tile(np.array(t["level"]), k),
        "severity": np.tile(np.where(np.isinf(sev), np.nan, sev), k),
        "rep": np.tile(np.array(t["rep"]), k),
        "seed": np.tile(np.array(["" if s is None else str(s) for s in t["seed"]], dtype=object), k),
    }
    for p in ("m_c", "m_p1", "m_p2", "L1", "L2", "J1", "J2"):
        inputs[p] = np.array([getattr(rs.plants[int(i)], p) for i in rs.plant])
    inputs["u_max"] = np.where(rs.u_max >= 1e12, np.nan, rs.u_max)
    inputs["phi1_0"] = rs.x0[:, STATE_NAMES.index("phi1")]
    inputs["phi2_0"] = rs.x0[:, STATE_NAMES.index("phi2")]
    header, rows = per_run_table(rs.names, rs.ctrl, inputs, res.results, res.success)
    d.write_text("benchmark.csv", csv_text(header, rows))
    scores = res.summary()
    crits = list(res.criteria)
    sh, srows, crows = _score_rows(scores, crits)
    d.write_text("scores.csv", csv_text(sh, srows))
    md = [
        "Score (fraction, dfki rules; docs/robustness.md):",
        "",
        md_table(sh, srows),
        "Critical severity (first level that does not pass; empty: every level passes):",
        "",
        md_table(sh, crows),
    ]
    d.write_text("scores.md", "\n".join(md))
    curves = [
        {
            "name": c,
            "unit": res.criteria[c].unit,
            "levels": [x if np.isfinite(x) else 60.0 for x in res.criteria[c].levels]
            if c == "saturation"
            else list(res.criteria[c].levels),
            "fraction": {n: scores[n]["criteria"][c]["fraction"] for n in rs.names},
        }
        for c in crits
    ]
    save_png(d, "benchmark_severity.png", figures.severity_curves(curves, rs.names))
    summary = {
        "options": options,
        "criterion": res.success_criterion.to_dict(),
        "criteria": {
            c: {
                "unit": v.unit,
                "levels": [None if not np.isfinite(x) else x for x in v.levels],
                "reps": v.reps,
                "stochastic": v.stochastic,
            }
            for c, v in res.criteria.items()
        },
        "scores": scores,
    }
    d.write_text("summary.json", json_text(summary))
    rep = [
        "# Robustness benchmark",
        "",
        "Options: `summary.json` (`options`).",
        "",
        res.success_criterion.describe() + ".",
        "",
        *md,
    ]
    d.write_text("report.md", "\n".join(rep) + "\n")
    return summary
