"""A tuning run's ``report.md`` and ``cost_curve.png`` (both regenerated from the history)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_write
from .cmaes import TuneResult
from .files import write_text
from .problem import Problem, evaluate
from .scenarios import GROUPS

__all__ = ["cost_curve", "write_report", "group_table"]


def cost_curve(rows: list[dict[str, Any]], path: Path, title: str) -> None:
    """Cost of every evaluation (dots; rejected candidates as crosses) and the best so far (line)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ev = np.array([r["evaluation"] for r in rows])
    cost = np.array([r["cost"] for r in rows])
    best = np.array([r["best_cost"] for r in rows])
    rej = np.array([r["rejected"] for r in rows], dtype=bool)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(ev[~rej], cost[~rej], ".", ms=2, alpha=0.4, color="tab:blue", label="evaluation")
    if rej.any():
        ax.plot(ev[rej], cost[rej], "x", ms=3, alpha=0.5, color="tab:red", label="rejected (not simulated)")
    ax.plot(ev, best, "-", lw=1.5, color="k", label="best so far")
    ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("cost")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), mode="wb")
    plt.close(fig)


def group_table(problem: Problem, candidates: dict[str, dict[str, float]]) -> list[list[str]]:
    """Rows ``group, runs``, then each candidate's mean cost and failed runs: one batch call."""
    ev = evaluate(problem, list(candidates.values()))
    groups = np.array(problem.scenarios.groups)
    out = []
    for g in (*GROUPS, "all"):
        m = np.ones(groups.size, dtype=bool) if g == "all" else groups == g
        if not m.any():
            continue
        row = [g, str(int(m.sum()))]
        for i in range(len(candidates)):
            if ev.rejected[i]:
                row.append("rejected")
                continue
            row.append(f"{np.mean(ev.per_run[i, m]):.4g} ({int(ev.failed_runs[i, m].sum())} failed)")
        out.append(row)
    return out


def _md(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_report(problem: Problem, result: TuneResult, out_dir: Path, *, command: str, settings: dict) -> None:
    """``report.md`` and ``cost_curve.png`` in ``out_dir``."""
    import cma

    out_dir = Path(out_dir)
    space, rows, best = problem.space, result.rows, result.best
    start = rows[0]
    name = space.controller
    cost_curve(rows, out_dir / "cost_curve.png", f"dipc tune {name}, cost {problem.cost.name}")
    d = problem.describe()
    weights = ", ".join(f"{k} = {v:g}" for k, v in problem.cost.weights().items())
    lines = [
        f"# Tuning report: {name}, cost `{problem.cost.name}`\n",
        f"Regenerate: `{command}` (a finished run only replays its history; docs/tuning.md).\n",
        "## Settings\n",
        _md(
            ["setting", "value"],
            [
                ["controller", name],
                ["cost", f"`{problem.cost.name}`: {weights} (docs/tuning.md)"],
                ["scenario set", f"{len(problem.scenarios)} scenarios, scenario seed {problem.scenarios.seed}"],
                ["horizon, step", f"t_final = {d['t_final']:g} s, dt = {d['dt']:g} s, substeps = {d['substeps']}"],
                ["limits", f"u_max = {d['u_max']}, track_limit = {d['track_limit']}"],
                [
                    "optimiser",
                    f"CMA-ES (cma {cma.__version__}), seed {settings['seed']}, "
                    f"popsize {settings['popsize'] or 'cma default'}, sigma0 = {settings['sigma0']:g} (unit cube)",
                ],
                ["evaluations", f"{len(rows)} ({sum(r['rejected'] for r in rows)} rejected without simulation)"],
                ["stopped by", result.stop],
            ],
        ),
        "## Result\n",
        f"Start (evaluation 1): cost {start['cost']:.6g}, {start['failed']} failed runs of {len(problem.scenarios)}.  "
        f"Best: cost {best['cost']:.6g} at evaluation {best['evaluation']}, {best['failed']} failed runs.\n",
        "![cost curve](cost_curve.png)\n",
        "### Parameters\n",
        _md(
            ["parameter", "start", "best", "low", "high", "scale"],
            [
                [
                    p.name,
                    f"{start['params'][p.name]:.6g}",
                    f"{best['params'][p.name]:.6g}",
                    f"{p.low:g}",
                    f"{p.high:g}",
                    "log" if p.log else "linear",
                ]
                for p in space.params
            ],
        ),
        "### Mean cost per scenario group\n",
        _md(
            ["group", "runs", "start", "best"], group_table(problem, {"start": start["params"], "best": best["params"]})
        ),
        "`best.toml` holds the best parameters (`dipc simulate --config best.toml ...`); `history.csv` every "
        "evaluation.\n",
    ]
    write_text(out_dir / "report.md", "\n".join(lines))
