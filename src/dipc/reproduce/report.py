"""``report.md`` and a self-contained ``report.html`` (figures embedded as base64 PNG) from one
list of blocks, so that the two cannot say different things.  All commentary is generated from
the numbers of the runs."""

from __future__ import annotations

import base64
import html
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import __version__
from ..analysis.linear import closed_loop, g2_at, g2_zero_phi1, settling_estimate
from ..disturbances import describe
from ..params import DIPCParams
from . import table2 as T
from .animation import ANIMATION, ANIMATION_CAPTION
from .claims import VERDICTS
from .claims.rules import fmt_ev, fmt_settling
from .figures import FIGURES
from .formatting import fmt
from .studies import CONTROLLER_LABELS, find, make_controller

__all__ = ["Doc", "build_report"]


class Doc:
    """A tiny document model: headings, paragraphs, bullet lists, tables and images."""

    def __init__(self) -> None:
        self.blocks: list[tuple] = []

    def h(self, level: int, text: str) -> None:
        self.blocks.append(("h", level, text))

    def p(self, text: str) -> None:
        self.blocks.append(("p", text))

    def ul(self, items: Sequence[str]) -> None:
        self.blocks.append(("ul", list(items)))

    def table(self, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
        self.blocks.append(("table", list(header), [list(r) for r in rows]))

    def img(self, name: str, caption: str) -> None:
        self.blocks.append(("img", name, caption))

    # ---- renderers ----
    def markdown(self) -> str:
        from .formatting import md_table

        out = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2] + "\n")
            elif b[0] == "p":
                out.append(b[1] + "\n")
            elif b[0] == "ul":
                out.append("\n".join(f"- {x}" for x in b[1]) + "\n")
            elif b[0] == "table":
                out.append(md_table(b[1], b[2]))
            elif b[0] == "img":
                out.append(f"![{b[2]}]({b[1]})\n\n*{b[2]}*\n")
        return "\n".join(out)

    def html(self, image_dir: Path) -> str:
        body = []
        for b in self.blocks:
            if b[0] == "h":
                body.append(f"<h{b[1]}>{_inline(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                body.append(f"<p>{_inline(b[1])}</p>")
            elif b[0] == "ul":
                body.append("<ul>" + "".join(f"<li>{_inline(x)}</li>" for x in b[1]) + "</ul>")
            elif b[0] == "table":
                head = "".join(f"<th>{_inline(str(c))}</th>" for c in b[1])
                rows = "".join("<tr>" + "".join(f"<td>{_inline(_cell(c))}</td>" for c in r) + "</tr>" for r in b[2])
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
            elif b[0] == "img":
                data = base64.b64encode((Path(image_dir) / b[1]).read_bytes()).decode("ascii")
                mime = "image/gif" if b[1].endswith(".gif") else "image/png"
                body.append(
                    f'<figure><img alt="{html.escape(b[2])}" src="data:{mime};base64,{data}">'
                    f"<figcaption>{_inline(b[2])}</figcaption></figure>"
                )
        return (
            '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            "<title>dipc: reproduction of the DB-SMC paper</title><style>"
            "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}"
            "table{border-collapse:collapse;margin:1em 0;font-size:0.85em}"
            "td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top}th{background:#eee}"
            "img{max-width:100%}figure{margin:1em 0}figcaption{font-style:italic;font-size:0.9em}"
            "code{background:#f3f3f3;padding:0 2px}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
        )


def _cell(v: Any) -> str:
    from .formatting import fmt

    return fmt(v)


def _inline(text: str) -> str:
    t = html.escape(text, quote=False)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    return t


def build_report(ctx: dict[str, Any]) -> Doc:
    """The report from the reproduction context (runs, tables, claims; see ``run_reproduction``)."""
    d = Doc()
    _title(d, ctx)
    for section in SECTIONS:
        section(d, ctx)
    return d


def verdict_counts(claims) -> dict[str, int]:
    """How many claims got each verdict."""
    return {v: sum(c.verdict == v for c in claims) for v in VERDICTS}


def _title(d: Doc, ctx: dict[str, Any]) -> None:
    """The title and how the report was made."""
    cfg, runs = ctx["cfg"], ctx["runs"]
    d.h(
        1,
        'dipc: reproduction of "Stability control of a double inverted pendulum using a decoupled backstepping '
        'sliding-mode strategy"',
    )
    d.p(
        f"Generated by `dipc reproduce{' --quick' if cfg.quick else ''} --seed {cfg.seed}` with dipc {__version__}. "
        f"{len(runs)} closed-loop runs, RK4 with a zero-order-hold controller at dt = {fmt(cfg.dt)} s, "
        f"horizon {fmt(cfg.t_sim)} s (Table 2 at {fmt(cfg.t_table)} s).  Study design and verdict rules: "
        "`docs/reproduction.md`; metric definitions: `docs/metrics.md`."
        + ("  **Quick mode**: shortened horizon and reduced case sets, for tests only." if cfg.quick else "")
    )


def _summary(d: Doc, ctx: dict[str, Any]) -> None:
    """The summary: what the numbers say, in a few bullets."""
    cfg = ctx["cfg"]
    runs = ctx["runs"]
    claims = ctx["claims"]
    P = DIPCParams()
    counts = verdict_counts(claims)
    db = find(runs, "nominal", "dbsmc", "nominal")
    cl = closed_loop(make_controller("dbsmc"), P)
    sl = cl.sliding
    d.h(2, "Summary")
    items = [
        f"Claims checked: {len(claims)}; " + ", ".join(f"{counts[v]} {v}" for v in VERDICTS) + " (table below).",
        f"The DB-SMC with the paper's gains reproduces the initial force surge: peak |u| = {db.metrics['peak_u']:.2f} N "
        "(paper: about 25 N).",
        f"Its linearized closed loop has a slow pair {fmt_ev(cl.slowest)} 1/s (2% settling estimate "
        f"{settling_estimate(cl.eigenvalues):.1f} s): the cart settles to ±{fmt(0.01)} m at "
        f"{fmt_settling(db.metrics['settling_x0'], cfg.t_sim)}, not within a few seconds.",
        f"The motion on the sliding surface s_d2 = 0 has eigenvalues with real part up to {max(sl.real):.3g} 1/s "
        "(unstable): the loop converges inside the boundary layer, not by sliding.",
    ]
    z = g2_zero_phi1(0.1, P)
    if z is not None:
        items.append(
            f"The input gain g2 that eq. (25) divides by changes sign at phi1 = {z:.4f} rad for phi2 = 0.1 rad; "
            f"the paper's phi1 = pi/8 = {math.pi / 8:.4f} rad start lies beyond it."
        )
    sign = find(runs, "nominal", "dbsmc-sign", "nominal")
    items.append(
        f"Eq. (25) as printed (pure sign): peak |u| {sign.metrics['peak_u']:.1f} N, cart "
        f"{fmt_settling(sign.metrics['settling_x0'], cfg.t_sim)}, chattering index {sign.metrics['chattering']:.3g} N/s "
        f"(Delta = 5: {db.metrics['chattering']:.3g} N/s)."
    )
    t2 = {(r["signal"], r["method"]): r for r in ctx["table2_rows"]}
    flips = [s for s in ("x0", "phi1", "phi2") if t2[(s, "DBSMC")]["nmae"] >= t2[(s, "LQR")]["nmae"]]
    items.append(
        "Table 2: our DB-SMC beats LQR on NMAE for "
        + (", ".join(s for s in ("x0", "phi1", "phi2") if s not in flips) or "no signal")
        + (f"; LQR is better for {', '.join(flips)}" if flips else "")
        + f" at {fmt(cfg.t_table)} s."
    )
    d.ul(items)


def _controllers(d: Doc, ctx: dict[str, Any]) -> None:
    """The controller labels."""
    d.h(2, "Controllers")
    d.table(["label", "controller"], [[k, v] for k, v in CONTROLLER_LABELS.items()])


def _nominal(d: Doc, ctx: dict[str, Any]) -> None:
    """Section 4: the nominal run and Figs. 3-6."""
    cfg = ctx["cfg"]
    runs = ctx["runs"]
    d.h(2, "Nominal run (section 4, Figs. 3-6)")
    d.p("Initial state x0 = 0 m, phi1 = pi/12 rad, phi2 = 0.1 rad, at rest; Table 1 plant.")
    rows = []
    for c in CONTROLLER_LABELS:
        m = find(runs, "nominal", c, "nominal").metrics
        rows.append(
            [
                c,
                fmt(m["peak_u"], "%.4g"),
                fmt_settling(m["settling_x0"], cfg.t_sim),
                fmt_settling(m["settling_phi1"], cfg.t_sim),
                fmt_settling(m["settling_phi2"], cfg.t_sim),
                fmt(m["overshoot_x0"], "%.3g"),
                fmt(m["iae_x0"], "%.4g"),
                fmt(m["effort"], "%.4g"),
                fmt(m["chattering"], "%.4g"),
            ]
        )
    d.table(
        [
            "controller",
            "peak abs(u) [N]",
            "settling x0",
            "settling phi1",
            "settling phi2",
            "overshoot x0 [m]",
            "IAE x0 [m s]",
            "effort [N^2 s]",
            "chattering [N/s]",
        ],
        rows,
    )
    for name in (
        "fig03_cart.png",
        "fig04_pendulum1.png",
        "fig05_pendulum2.png",
        "fig06_control.png",
        "fig06b_sign_law.png",
    ):
        d.img(name, FIGURES[name][1])
    d.img(ANIMATION, ANIMATION_CAPTION)


def _mass(d: Doc, ctx: dict[str, Any]) -> None:
    """Section 5.1: mass variations, Figs. 7-9."""
    cfg = ctx["cfg"]
    runs = ctx["runs"]
    d.h(2, "Mass variations (section 5.1, Figs. 7-9)")
    mass = [r for r in runs if r.study == "mass" and r.controller == "dbsmc"]
    d.p(
        "The paper gives no values.  Each of m_c, m_p1, m_p2 alone and all three together scaled by x"
        + ", x".join(fmt(f) for f in cfg.mass_factors)
        + "; the plant changes, every controller keeps its nominal "
        "design model."
    )
    st = [r.metrics["settling_x0"] for r in mass]
    if all(v is not None for v in st):
        fast = min(mass, key=lambda r: r.metrics["settling_x0"])
        slow = max(mass, key=lambda r: r.metrics["settling_x0"])
        d.p(
            f"DB-SMC: the cart settles between {fast.metrics['settling_x0']:.2f} s ({fast.case}) and "
            f"{slow.metrics['settling_x0']:.2f} s ({slow.case}); the slowest closed-loop eigenvalue moves from "
            f"{fmt_ev(closed_loop(make_controller('dbsmc'), fast.plant).slowest)} to "
            f"{fmt_ev(closed_loop(make_controller('dbsmc'), slow.plant).slowest)} 1/s.  "
            f"{sum(r.result.status == 'ok' for r in mass)}/{len(mass)} runs completed."
        )
    for name in ("fig07_mass_cart.png", "fig08_mass_phi1.png", "fig09_mass_phi2.png"):
        d.img(name, FIGURES[name][1])


def _ic(d: Doc, ctx: dict[str, Any]) -> None:
    """Section 5.2: initial conditions, Figs. 10-12."""
    cfg = ctx["cfg"]
    runs = ctx["runs"]
    P = DIPCParams()
    d.h(2, "Initial conditions (section 5.2, Figs. 10-12)")
    ic = [r for r in runs if r.study == "ic" and r.controller == "dbsmc"]
    d.table(
        ["case", "status", "g2 at start", "peak abs(u) [N]", "settling x0", "settling phi1", "settling phi2"],
        [
            [
                r.case,
                r.result.status + (f" at {r.result.t_fail:.3f} s" if r.result.t_fail is not None else ""),
                f"{float(g2_at(r.info['phi1'], r.info['phi2'], P)):+.4f}",
                fmt(r.metrics["peak_u"], "%.4g"),
                fmt_settling(r.metrics["settling_x0"], cfg.t_sim),
                fmt_settling(r.metrics["settling_phi1"], cfg.t_sim),
                fmt_settling(r.metrics["settling_phi2"], cfg.t_sim),
            ]
            for r in ic
        ],
    )
    for name in ("fig10_ic_cart.png", "fig11_ic_phi1.png", "fig12_ic_phi2.png"):
        d.img(name, FIGURES[name][1])


def _disturbance(d: Doc, ctx: dict[str, Any]) -> None:
    """Section 5.3: the actuator disturbance, Figs. 13-15."""
    cfg = ctx["cfg"]
    d.h(2, "Actuator disturbance (section 5.3, Figs. 13-15)")
    d.p(
        "The paper does not define the disturbance.  Documented, seeded profiles added to the force (seed "
        f"{cfg.seed}): " + "; ".join(describe(p) for p in cfg.disturbances) + "."
    )
    K0 = float(make_controller("dbsmc").gain_at_upright()[0])
    K0l = float(make_controller("lqr").gain_at_upright()[0])
    d.p(
        f"A constant bias b moves the equilibrium cart position to -b/K_x0: the DB-SMC's cart gain is only "
        f"{K0:.4g} N/m (LQR: {K0l:.4g} N/m), so 1 N shifts its cart by {-1 / K0:.3g} m (LQR: {-1 / K0l:.3g} m)."
    )
    for name in ("fig13_dist_cart.png", "fig14_dist_phi1.png", "fig15_dist_phi2.png"):
        d.img(name, FIGURES[name][1])


def _table2(d: Doc, ctx: dict[str, Any]) -> None:
    """Section 6: Table 2, the reductions, the sensitivity."""
    cfg = ctx["cfg"]
    d.h(2, "Table 2 (section 6)")
    d.p(T.MAIN_NOTE.format(h=fmt(cfg.t_table), dt=fmt(cfg.dt)))
    d.table(*T.main_table(ctx["table2_rows"]))
    d.p(T.REDUCTION_NOTE)
    d.table(*T.reductions_table(ctx["reductions"]))
    d.h(3, "Sensitivity to the horizon and the LQR weights")
    d.p(T.SENSITIVITY_NOTE)
    d.table(*T.sensitivity_table(ctx["sensitivity"], cfg))
    d.h(3, "What the normalisation rewards")
    txt = T.normalisation_text(ctx["normalisation"], cfg)
    head, _, bullets = txt.partition("\n\n")
    d.p(head)
    d.ul([b[2:] for b in bullets.splitlines() if b.startswith("- ")])


def _claims(d: Doc, ctx: dict[str, Any]) -> None:
    """The claims check table."""
    claims = ctx["claims"]
    counts = verdict_counts(claims)
    d.h(2, "Claims check")
    d.p("Verdict rules: `docs/reproduction.md`.  " + ", ".join(f"{counts[v]} {v}" for v in VERDICTS) + ".")
    d.table(
        ["id", "section", "claim", "measured", "verdict", "reason"],
        [[c.id, c.section, c.claim, c.measured, f"**{c.verdict}**", c.reason] for c in claims],
    )


def _files(d: Doc, ctx: dict[str, Any]) -> None:
    """The files of the folder."""
    d.h(2, "Files")
    d.ul(
        [
            "`metrics.csv`: one row per run (study, controller, case, status, t_fail, every metric; empty cell = "
            "not settled / undefined)",
            "`table2.csv`, `table2.md`, `table2_sensitivity.csv`",
            "`claims.md`, `claims.csv`",
            "`fig*.png`: the figures above; `nominal.gif`: the animation of the nominal run",
        ]
    )


SECTIONS = (_summary, _controllers, _nominal, _mass, _ic, _disturbance, _table2, _claims, _files)
