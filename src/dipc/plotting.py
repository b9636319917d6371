"""Plotting (with dipc.animation, the only matplotlib imports of the library): results in, figures out, no numerics."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

__all__ = ["plot_run", "save_figure", "new_figure"]

_PANELS = (("x0", "cart position x0 [m]"), ("phi1", "phi1 [rad]"), ("phi2", "phi2 [rad]"), ("u", "force u [N]"))


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=(8, 5), sharex: bool = True):
    plt = _plt()
    fig, axes = plt.subplots(nrows, ncols, figsize=figsize, sharex=sharex, squeeze=False)
    return fig, axes


def plot_run(results: Sequence, *, labels: Sequence[str] | None = None, panels=_PANELS, title: str | None = None):
    """Overlay runs in one panel per signal (default x0, phi1, phi2, u). Returns the Figure."""
    fig, axes = new_figure(len(panels), 1, figsize=(8, 2.2 * len(panels)))
    for i, r in enumerate(results):
        label = labels[i] if labels is not None else f"{r.controller} ({r.status})"
        for ax, (name, ylabel) in zip(axes[:, 0], panels):
            ax.plot(r.t, r.column(name), label=label, lw=1.2)
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time t [s]")
    axes[0, 0].legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.align_ylabels(axes[:, 0])
    fig.tight_layout()
    return fig


def save_figure(fig, path: str | Path, *, dpi: int = 110) -> None:
    """Save through a temporary file and rename (no partial file), then close the figure."""
    from .io import atomic_write

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    # metadata without a creation date keeps PNG/SVG bytes reproducible
    meta = {"Software": None} if fmt == "png" else {"Date": None} if fmt in ("svg", "pdf") else None
    try:
        atomic_write(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi, metadata=meta), mode="wb")
    finally:
        _plt().close(fig)
