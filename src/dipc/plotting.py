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
    """Overlay runs in one panel per signal (default x0, phi1, phi2, u). Returns the Figure.

    A run that records what its controller saw (``SimResult.y``: a realism with a sensor effect,
    such as noise, delay, quantisation or differenced velocities) also gets its measured states as
    a thin line in the state panels, under the true state and in the legend as "measured"."""
    from .tables import STATE_INDEX

    fig, axes = new_figure(len(panels), 1, figsize=(8, 2.2 * len(panels)))
    # constrained layout makes room for the aligned y labels (tight_layout left them cut off)
    fig.set_layout_engine("constrained")
    colors = _plt().rcParams["axes.prop_cycle"].by_key()["color"]
    k = 0  # the next colour: a run's true state, then its measured states in the next one
    for i, r in enumerate(results):
        label = labels[i] if labels is not None else f"{r.controller} ({r.status})"
        y = getattr(r, "y", None)
        true_c, seen_c = colors[k % len(colors)], colors[(k + 1) % len(colors)]
        k += 1 if y is None else 2
        for ax, (name, ylabel) in zip(axes[:, 0], panels):
            ax.plot(r.t, r.column(name), label=label, lw=1.2, color=true_c)
            if y is not None and name in STATE_INDEX:
                ax.plot(
                    r.t,
                    y[:, STATE_INDEX[name]],
                    label=f"{label}, measured (what the controller saw)",
                    lw=0.6,
                    alpha=0.75,
                    color=seen_c,
                    zorder=1.8,  # under the true state (lines: 2), above the grid
                    gid="measured",
                )
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time t [s]")
    handles, names = axes[0, 0].get_legend_handles_labels()
    for ax in axes[1:, 0]:  # a measured line the first panel lacks (it shows the force, say)
        for h, name in zip(*ax.get_legend_handles_labels()):
            if name not in names:
                handles.append(h)
                names.append(name)
    axes[0, 0].legend(handles, names, loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.align_ylabels(axes[:, 0])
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
