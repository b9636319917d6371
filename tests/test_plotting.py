"""dipc.plotting.plot_run, the figure of ``dipc simulate --plot``: what it draws and that it fits."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

import dipc
from dipc.cli import main
from dipc.plotting import plot_run
from dipc.tables import STATE_INDEX

X0 = [0.0, 0.0, 0.1, 0.0, 0.0, 0.0]
SENSED = dipc.Realism(noise_std=1e-3, delay=0.002, quant_phi=0.005, velocity="diff")


def _run(realism=None):
    return dipc.simulate(dipc.LQR(), X0, t_final=0.2, backend="numpy", realism=realism, seed=1)


def _measured(ax):
    return [line for line in ax.get_lines() if line.get_gid() == "measured"]


def _legend(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_realistic_run_draws_what_the_controller_saw():
    r = _run(SENSED)
    assert r.y is not None
    fig = plot_run([r])
    for ax, name in zip(fig.axes[:3], ("x0", "phi1", "phi2")):  # the state panels: true and measured
        (seen,) = _measured(ax)
        np.testing.assert_array_equal(seen.get_xdata(), r.t)
        np.testing.assert_array_equal(seen.get_ydata(), r.y[:, STATE_INDEX[name]])
        assert len(ax.get_lines()) == 2
    assert _measured(fig.axes[3]) == [] and len(fig.axes[3].get_lines()) == 1  # the force panel
    assert _legend(fig.axes[0]) == ["lqr (ok)", "lqr (ok), measured (what the controller saw)"]
    plt.close(fig)


def test_ideal_run_draws_the_true_state_only():
    r = _run()
    assert r.y is None
    fig = plot_run([r])
    assert all(_measured(ax) == [] and len(ax.get_lines()) == 1 for ax in fig.axes)
    assert _legend(fig.axes[0]) == ["lqr (ok)"]
    plt.close(fig)


def test_y_labels_lie_inside_the_figure():
    """Panels whose tick labels differ in width (0.3 against -0.025) pushed the aligned y labels past
    the left edge under tight_layout."""
    r = dipc.simulate(dipc.DBSMC(), [0.0, 0.0, 0.2618, 0.0, 0.1, 0.0], t_final=10.0, record_every=10)
    fig = plot_run([r])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        box = ax.yaxis.label.get_window_extent(renderer)
        assert 0.0 <= box.x0 and box.x1 <= fig.bbox.width, ax.get_ylabel()
    plt.close(fig)


def test_simulate_plot_with_realism_writes_the_figure(tmp_path):
    out = tmp_path / "run.png"
    argv = ["simulate", "--controller", "lqr", "--phi1", "0.1", "--t-final", "0.2", "--backend", "numpy"]
    argv += ["--noise-std", "0.001", "--delay", "0.002", "--velocity", "diff", "--plot", str(out), "--quiet"]
    assert main(argv) == 0
    assert out.read_bytes().startswith(b"\x89PNG")
