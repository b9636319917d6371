"""The reproduction of the DB-SMC paper: every figure and table of sections 4-6 from our runs, side
by side with the paper, and a verdict on each of its claims (``dipc reproduce``).

>>> # run_reproduction("results")            # the full version (about 30 s)
>>> # run_reproduction("out", quick=True)    # a short version, for tests

Outputs (in ``out_dir``): ``fig03_cart.png`` ... ``fig15_dist_phi2.png`` (+ ``fig06b_sign_law.png``), ``nominal.gif``,
``metrics.csv``, ``table2.csv``, ``table2.md``, ``table2_sensitivity.csv``, ``claims.md``,
``claims.csv``, ``report.md`` and the self-contained ``report.html``.  Tables are byte-for-byte
deterministic for a given seed (fixed number format, fixed row order, no dates).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .studies import Config, Run, metrics_columns, metrics_row, plan, run_all

__all__ = ["run_reproduction", "Config", "Run", "plan", "run_all", "write_tables", "OUTPUT_FILES"]

OUTPUT_TABLES = ("metrics.csv", "table2.csv", "table2.md", "table2_sensitivity.csv", "claims.md", "claims.csv")


def _write_text(path: Path, text: str) -> None:
    from ..io import atomic_write

    atomic_write(path, lambda fh: fh.write(text))


def metrics_csv(runs: list[Run]) -> str:
    from .formatting import csv_text

    rows = sorted((metrics_row(r) for r in runs), key=lambda row: (row["study"], row["controller"], row["case"]))
    return csv_text(metrics_columns(), rows)


def write_tables(ctx: dict[str, Any], out_dir: Path) -> None:
    from . import table2 as T
    from .claims import claims_csv, claims_md

    cfg = ctx["cfg"]
    _write_text(out_dir / "metrics.csv", metrics_csv(ctx["runs"]))
    _write_text(out_dir / "table2.csv", T.table2_csv(ctx["table2_rows"]))
    _write_text(out_dir / "table2_sensitivity.csv", T.sensitivity_csv(ctx["sensitivity"]))
    _write_text(
        out_dir / "table2.md",
        T.table2_md(ctx["table2_rows"], ctx["reductions"], ctx["sensitivity"], cfg, ctx["normalisation"]),
    )
    _write_text(out_dir / "claims.md", claims_md(ctx["claims"]))
    _write_text(out_dir / "claims.csv", claims_csv(ctx["claims"]))


def analyse(runs: list[Run], cfg: Config) -> dict[str, Any]:
    """Tables and claims from the runs (no files)."""
    from . import table2 as T
    from .claims import build_claims

    rows = T.main_rows(runs, cfg)
    return {
        "cfg": cfg,
        "runs": runs,
        "table2_rows": rows,
        "reductions": T.reductions(rows),
        "sensitivity": T.sensitivity_rows(runs, cfg),
        "normalisation": T.normalisation(runs, cfg),
        "claims": build_claims(runs, cfg),
    }


def run_reproduction(
    out_dir: str | Path = "results", quick: bool = False, seed: int = 0, progress: bool = True, figures: bool = True
) -> dict[str, Any]:
    """Run every study, write every output into ``out_dir`` (created if missing); returns the context
    (``cfg``, ``runs``, tables, ``claims``, ``files``)."""
    from ..progress import progress as bar
    from .animation import make_animation
    from .figures import make_figures
    from .report import build_report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = Config.make(quick=quick, seed=seed)

    def prog(it, total=None, desc=""):
        return bar(it, total=total, desc=desc, enabled=progress)

    runs = run_all(cfg, prog)
    ctx = analyse(runs, cfg)
    write_tables(ctx, out)
    files = list(OUTPUT_TABLES)
    if figures:
        files += make_figures(runs, cfg, out, prog)
        files += make_animation(runs, cfg, out)
        doc = build_report(ctx)
        _write_text(out / "report.md", doc.markdown())
        _write_text(out / "report.html", doc.html(out))
        files += ["report.md", "report.html"]
    ctx["files"] = files
    return ctx


OUTPUT_FILES = OUTPUT_TABLES
