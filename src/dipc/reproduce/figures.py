"""The paper's figures 3-15 from our runs (matplotlib through dipc.plotting), plus the sign-law figure.

Curves are drawn every ``STRIDE`` samples (5 ms at dt = 1 ms, far below every time constant of
the smooth runs); the pure sign() law's force is drawn at full resolution, since its chattering is
the point of that panel.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..plotting import new_figure, save_figure
from ..tables import STATE_INDEX
from .studies import Config, Run, find

__all__ = ["FIGURES", "make_figures", "STRIDE"]

STRIDE = 5
_COLORS = {"dbsmc": "C0", "lqr": "C1", "smc": "C2", "dbsmc-sign": "C3"}
_NAMES = {"dbsmc": "DB-SMC", "lqr": "LQR", "smc": "SMC", "dbsmc-sign": "DB-SMC, sign() (eq. 25)"}
_YLABEL = {
    "x0": "x0 [m]",
    "x0_dot": "x0_dot [m/s]",
    "phi1": "phi1 [rad]",
    "phi1_dot": "phi1_dot [rad/s]",
    "phi2": "phi2 [rad]",
    "phi2_dot": "phi2_dot [rad/s]",
    "u": "u [N]",
}


def _y(run: Run, sig: str) -> np.ndarray:
    r = run.result
    return r.u if sig == "u" else r.x[:, STATE_INDEX[sig]]


def _plot(ax, run: Run, sig: str, *, stride: int = STRIDE, label: str | None = None, **kw):
    t, y = run.result.t, _y(run, sig)
    if sig == "u":  # the last entry is not applied; draw the held force as steps
        t, y = t[:-1], y[:-1]
    ax.plot(t[::stride], y[::stride], label=label, **kw)
    if run.result.status != "ok":
        ax.plot([run.result.t[-1]], [_y(run, sig)[-1]], "x", color=kw.get("color", "k"), ms=8)


def _finish(fig, axes, title: str, xlabel: str = "time t [s]"):
    for ax in np.ravel(axes):
        ax.grid(True, alpha=0.3)
    for ax in np.atleast_2d(axes)[-1]:
        ax.set_xlabel(xlabel)
    fig.suptitle(title, fontsize=11)
    # fixed margins instead of tight_layout (which draws the figure once more, a third of the time)
    h = fig.get_figheight()
    fig.subplots_adjust(
        left=0.1,
        right=0.98,
        top=1 - 0.55 / h,
        bottom=0.5 / h,
        hspace=0.42 * 2.6 / max(h / max(len(np.atleast_2d(axes)), 1), 1.0),
        wspace=0.22,
    )
    return fig


def _nominal(runs, sigs, title, letters=("(a)", "(b)")):
    fig, axes = new_figure(len(sigs), 1, figsize=(8, 2.6 * len(sigs)))
    for ax, sig, letter in zip(axes[:, 0], sigs, letters):
        for c in ("lqr", "smc", "dbsmc"):
            run = find(runs, "nominal", c, "nominal")
            _plot(
                ax,
                run,
                sig,
                label=_NAMES[c],
                color=_COLORS[c],
                lw=1.6 if c == "dbsmc" else 1.0,
                zorder=3 if c == "dbsmc" else 2,
            )
        ax.set_ylabel(_YLABEL[sig])
        ax.set_title(f"{letter} {sig}", fontsize=9, loc="left")
    axes[0, 0].legend(fontsize=8, loc="best")
    return _finish(fig, axes, title)


def fig03(runs, cfg):
    return _nominal(runs, ("x0", "x0_dot"), "Fig. 3: cart position and velocity (x0 = 0, phi1 = pi/12, phi2 = 0.1 rad)")


def fig04(runs, cfg):
    return _nominal(runs, ("phi1", "phi1_dot"), "Fig. 4: angle and velocity of the first pendulum")


def fig05(runs, cfg):
    return _nominal(runs, ("phi2", "phi2_dot"), "Fig. 5: angle and velocity of the second pendulum")


def fig06(runs, cfg):
    fig, axes = new_figure(2, 1, figsize=(8, 5.2), sharex=False)
    for c in ("lqr", "smc", "dbsmc"):
        run = find(runs, "nominal", c, "nominal")
        for ax, stride in ((axes[0, 0], STRIDE), (axes[1, 0], 1)):
            _plot(ax, run, "u", stride=stride, label=_NAMES[c], color=_COLORS[c], lw=1.6 if c == "dbsmc" else 1.0)
    axes[1, 0].set_xlim(0.0, min(1.0, cfg.t_sim))
    axes[0, 0].set_title("(a) control force", fontsize=9, loc="left")
    axes[1, 0].set_title("(b) first second", fontsize=9, loc="left")
    for ax in axes[:, 0]:
        ax.set_ylabel(_YLABEL["u"])
    axes[0, 0].legend(fontsize=8)
    return _finish(fig, axes, "Fig. 6: control signal")


def fig_sign(runs, cfg):
    """Eq. (25) as printed (sign) next to the boundary-layer law of section 4."""
    fig, axes = new_figure(4, 1, figsize=(8, 9))
    for ax, sig in zip(axes[:, 0], ("x0", "phi1", "phi2", "u")):
        for c in ("dbsmc-sign", "dbsmc"):
            run = find(runs, "nominal", c, "nominal")
            _plot(
                ax,
                run,
                sig,
                stride=1 if (sig == "u" and c == "dbsmc-sign") else STRIDE,
                label=_NAMES[c],
                color=_COLORS[c],
                lw=0.6 if c == "dbsmc-sign" else 1.6,
            )
        ax.set_ylabel(_YLABEL[sig])
    axes[0, 0].legend(fontsize=8)
    return _finish(fig, axes, "DB-SMC: sign() of eq. (25) as printed vs the Delta = 5 boundary layer")


def _mass(runs, cfg, sig, number, what):
    fig, axes = new_figure(2, 2, figsize=(10, 6.5))
    nominal = find(runs, "mass", "dbsmc", "nominal")
    cmap = _cmap(len(cfg.mass_factors))
    for ax, which in zip(axes.ravel(), ("m_c", "m_p1", "m_p2", "all")):
        _plot(ax, nominal, sig, label="nominal", color="k", lw=1.0, ls="--")
        for i, f in enumerate(cfg.mass_factors):
            from .studies import mass_case

            _plot(ax, find(runs, "mass", "dbsmc", mass_case(which, f)), sig, label=f"x{f:g}", color=cmap(i), lw=1.2)
        ax.set_title("all three masses" if which == "all" else f"{which} scaled", fontsize=9, loc="left")
        ax.set_ylabel(_YLABEL[sig])
        ax.legend(fontsize=7, ncol=2)
    return _finish(fig, axes, f"Fig. {number}: {what} when the masses change (DB-SMC, nominal design model)")


def _cmap(n):
    import matplotlib

    cm = matplotlib.colormaps["viridis"]
    return lambda i: cm(0.1 + 0.8 * i / max(n - 1, 1))


def fig07(runs, cfg):
    return _mass(runs, cfg, "x0", 7, "cart position")


def fig08(runs, cfg):
    return _mass(runs, cfg, "phi1", 8, "first pendulum angle")


def fig09(runs, cfg):
    return _mass(runs, cfg, "phi2", 9, "second pendulum angle")


def _ic(runs, cfg, sig, number, what):
    fig, axes = new_figure(1, 1, figsize=(8, 4.2))
    ax = axes[0, 0]
    ic = [r for r in runs if r.study == "ic" and r.controller == "dbsmc"]
    cmap = _cmap(len(ic))
    for i, r in enumerate(ic):
        lab = r.case + ("" if r.result.status == "ok" else f" ({r.result.status} at {r.result.t_fail:.2f} s)")
        _plot(ax, r, sig, label=lab, color=cmap(i), lw=1.2)
    ok = [_y(r, sig) for r in ic if r.result.status == "ok"]
    if ok and len(ok) < len(ic):  # keep the completed runs readable; a fallen run leaves the axes
        lo, hi = min(float(np.min(y)) for y in ok), max(float(np.max(y)) for y in ok)
        pad = 0.1 * (hi - lo) if hi > lo else 0.1
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_ylabel(_YLABEL[sig])
    ax.legend(fontsize=7)
    return _finish(fig, axes, f"Fig. {number}: {what} for varying initial angles (DB-SMC)")


def fig10(runs, cfg):
    return _ic(runs, cfg, "x0", 10, "cart position")


def fig11(runs, cfg):
    return _ic(runs, cfg, "phi1", 11, "first pendulum angle")


def fig12(runs, cfg):
    return _ic(runs, cfg, "phi2", 12, "second pendulum angle")


def _dist(runs, cfg, sig, number, what):
    from ..disturbances import describe

    profiles = [p for p in cfg.disturbances]
    fig, axes = new_figure(len(profiles), 1, figsize=(8, 2.2 * len(profiles)))
    for ax, p in zip(axes[:, 0], profiles):
        _plot(
            ax,
            find(runs, "disturbance", "dbsmc", "none"),
            sig,
            label="DB-SMC, no disturbance",
            color="k",
            lw=0.8,
            ls="--",
        )
        _plot(ax, find(runs, "disturbance", "lqr", p), sig, label="LQR", color=_COLORS["lqr"], lw=0.8, alpha=0.6)
        _plot(ax, find(runs, "disturbance", "dbsmc", p), sig, label="DB-SMC", color=_COLORS["dbsmc"], lw=1.3)
        ax.set_title(describe(p), fontsize=9, loc="left")
        ax.set_ylabel(_YLABEL[sig])
    axes[0, 0].legend(fontsize=7, loc="best")
    return _finish(fig, axes, f"Fig. {number}: {what} under actuator disturbance")


def fig13(runs, cfg):
    return _dist(runs, cfg, "x0", 13, "cart position")


def fig14(runs, cfg):
    return _dist(runs, cfg, "phi1", 14, "first pendulum angle")


def fig15(runs, cfg):
    return _dist(runs, cfg, "phi2", 15, "second pendulum angle")


#: file name -> (figure function, caption)
FIGURES: dict[str, tuple[Callable, str]] = {
    "fig03_cart.png": (fig03, "Fig. 3: cart position (a) and velocity (b), DB-SMC with LQR and SMC."),
    "fig04_pendulum1.png": (fig04, "Fig. 4: first pendulum angle (a) and angular velocity (b)."),
    "fig05_pendulum2.png": (fig05, "Fig. 5: second pendulum angle (a) and angular velocity (b)."),
    "fig06_control.png": (fig06, "Fig. 6: control force; (b) the first second."),
    "fig06b_sign_law.png": (fig_sign, "Eq. (25) as printed (pure sign) vs the boundary-layer law (Delta = 5)."),
    "fig07_mass_cart.png": (fig07, "Fig. 7: cart position under mass variations (DB-SMC)."),
    "fig08_mass_phi1.png": (fig08, "Fig. 8: first pendulum angle under mass variations."),
    "fig09_mass_phi2.png": (fig09, "Fig. 9: second pendulum angle under mass variations."),
    "fig10_ic_cart.png": (fig10, "Fig. 10: cart position for varying initial angles."),
    "fig11_ic_phi1.png": (fig11, "Fig. 11: first pendulum angle for varying initial angles."),
    "fig12_ic_phi2.png": (fig12, "Fig. 12: second pendulum angle for varying initial angles."),
    "fig13_dist_cart.png": (fig13, "Fig. 13: cart position under the actuator-disturbance profiles."),
    "fig14_dist_phi1.png": (fig14, "Fig. 14: first pendulum angle under the actuator-disturbance profiles."),
    "fig15_dist_phi2.png": (fig15, "Fig. 15: second pendulum angle under the actuator-disturbance profiles."),
}


def make_figures(
    runs: list[Run], cfg: Config, out_dir: Path, progress: Callable | None = None, dpi: int = 100
) -> list[str]:
    """Draw and save every figure of :data:`FIGURES`; returns the file names written."""
    names = list(FIGURES)
    it = progress(names, total=len(names), desc="dipc reproduce: figures") if progress else names
    for name in it:
        fn, _ = FIGURES[name]
        save_figure(fn(runs, cfg), Path(out_dir) / name, dpi=dpi)
    return names
