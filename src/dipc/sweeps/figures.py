"""Figures of the sweeps: numbers in, matplotlib figures out (through :mod:`dipc.plotting`).

Every figure puts the controllers side by side on the same axes or the same colour scale.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..plotting import new_figure
from ..tables import STATE_INDEX, STATE_UNITS

__all__ = ["roa_maps", "roa_sample_figure", "fraction_bars", "metric_boxes", "severity_curves"]


def _label(axis: str) -> str:
    return f"{axis} [{STATE_UNITS[STATE_INDEX[axis]]}]"


def roa_maps(res, *, kind: str = "success", g2_zero: np.ndarray | None = None):
    """One panel per controller: success (1/0) or the angles' settling time [s] over the grid, same
    colour scale in every panel; ``g2_zero`` (M, 2) draws the DB-SMC's ``g2 = 0`` line."""
    k = len(res.names)
    fig, axes = new_figure(1, k, figsize=(4.2 * k + 1.2, 4.0), sharex=False)
    v0, v1 = res.values
    extent = (v0[0], v0[-1], v1[0], v1[-1])
    if kind == "success":
        data, cmap, vmin, vmax, clabel = res.success.astype(float), "RdYlGn", 0.0, 1.0, "success (1) / failure (0)"
    else:
        data, clabel = res.settling, "settling time of phi1 and phi2 [s] (blank: failure)"
        fin = data[np.isfinite(data)]
        cmap, vmin, vmax = "viridis", 0.0, float(fin.max()) if fin.size else 1.0
    im = None
    for i, name in enumerate(res.names):
        ax = axes[0, i]
        im = ax.imshow(
            np.ma.masked_invalid(data[i]).T,
            origin="lower",
            extent=extent,
            aspect="auto",
            cmap=cmap,
            vmin=vmin,
            vmax=vmax,
            interpolation="nearest",
        )
        if g2_zero is not None and len(g2_zero):
            ax.plot(g2_zero[:, 0], g2_zero[:, 1], "k--", lw=1.2, label="g2 = 0 (DB-SMC divisor)")
            ax.plot(-g2_zero[:, 0], -g2_zero[:, 1], "k--", lw=1.2)
            ax.set_xlim(extent[0], extent[1])
            ax.set_ylim(extent[2], extent[3])
        ax.set_title(f"{name}: {100 * res.fraction[i]:.1f} % of the area")
        ax.set_xlabel(_label(res.axes[0]))
        if i == 0:
            ax.set_ylabel(_label(res.axes[1]))
            if g2_zero is not None and len(g2_zero):
                ax.legend(loc="upper right", fontsize=7)
    fig.colorbar(im, ax=axes[0, :].tolist(), label=clabel, shrink=0.9)
    return fig


def roa_sample_figure(res, axes_pair=("phi1", "phi2")):
    """Sampled initial states projected on two components, green = success, one panel per controller."""
    k = len(res.names)
    fig, axes = new_figure(1, k, figsize=(4.2 * k, 4.0), sharex=False)
    a, b = (STATE_INDEX[n] for n in axes_pair)
    x0 = res.runset.x0
    n = res.success.shape[1]
    for i, name in enumerate(res.names):
        ax = axes[0, i]
        pts = x0[i * n : (i + 1) * n]
        ok = res.success[i]
        ax.scatter(pts[~ok, a], pts[~ok, b], s=4, c="tab:red", label="failure")
        ax.scatter(pts[ok, a], pts[ok, b], s=4, c="tab:green", label="success")
        lo, hi = res.interval(i)
        ax.set_title(f"{name}: {100 * res.fraction[i]:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]", fontsize=9)
        ax.set_xlabel(_label(axes_pair[0]))
        if i == 0:
            ax.set_ylabel(_label(axes_pair[1]))
            ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return fig


def fraction_bars(names: Sequence[str], fractions, intervals, *, title: str):
    """Success fraction per controller with its 95 % interval."""
    fig, axes = new_figure(1, 1, figsize=(1.6 * len(names) + 2.5, 3.6))
    ax = axes[0, 0]
    f = np.asarray(fractions)
    lo = np.maximum(0.0, f - np.array([i[0] for i in intervals]))
    hi = np.maximum(0.0, np.array([i[1] for i in intervals]) - f)
    ax.bar(range(len(names)), f, yerr=[lo, hi], capsize=6, color="tab:blue", alpha=0.8)
    ax.set_xticks(range(len(names)), list(names))
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success fraction (95 % Wilson interval)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    return fig


def metric_boxes(names: Sequence[str], metrics: Mapping[str, Sequence[np.ndarray]], units: Mapping[str, str]):
    """One panel per metric: a box plot per controller (successful runs only)."""
    m = len(metrics)
    fig, axes = new_figure(1, m, figsize=(3.2 * m, 3.8), sharex=False)
    for ax, (metric, per_ctrl) in zip(axes[0], metrics.items()):
        data = [np.asarray(d)[np.isfinite(d)] for d in per_ctrl]
        shown = [d if d.size else np.array([np.nan]) for d in data]
        ax.boxplot(shown, showfliers=True, flierprops={"markersize": 2})
        ax.set_xticks(range(1, len(names) + 1), list(names))
        ax.set_title(f"{metric} [{units.get(metric, '')}]", fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    return fig


def severity_curves(criteria: Sequence[dict], names: Sequence[str]):
    """One panel per criterion: success fraction against severity, every controller on the same axes.
    ``criteria``: dicts with ``name``, ``unit``, ``levels`` (21,) and ``fraction`` {controller: (21,)}."""
    n = len(criteria)
    cols = min(4, n)
    rows = -(-n // cols)
    fig, axes = new_figure(rows, cols, figsize=(3.4 * cols, 2.6 * rows), sharex=False)
    for idx, c in enumerate(criteria):
        ax = axes[idx // cols, idx % cols]
        for name in names:
            ax.plot(c["levels"], c["fraction"][name], marker="o", ms=2.5, lw=1.2, label=name)
        ax.set_ylim(-0.05, 1.05)
        ax.set_title(c["name"], fontsize=9)
        ax.set_xlabel(c["unit"], fontsize=8)
        ax.grid(True, alpha=0.3)
    for idx in range(n, rows * cols):
        axes[idx // cols, idx % cols].set_visible(False)
    axes[0, 0].set_ylabel("success fraction")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return fig
