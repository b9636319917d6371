#!/usr/bin/env python3
"""What each realism effect does to the nominal DB-SMC and LQR runs (docs/realism.md).

    PYTHONPATH=src .venv/bin/python scripts/realism_findings.py --out docs/realism

From the paper's initial state (dipc.tables.PAPER_X0), 10 s at 1 kHz, Table 1 plant, each
controller with its defaults (DB-SMC: the paper's gains; LQR: dipc's default weights, designed on the
friction-free model), one effect at a time is swept upwards (simulate_batch, one run per value,
per-run plant and realism).  A run *settles* when it ends ok and phi1 and phi2 are both inside
their default band (0.01 rad) from some time on (the metrics' settling times); the cart's final
position is recorded beside it.  Writes
``findings.csv`` (every run), ``findings.md`` (the first value at which each controller stops
settling, and the linear prediction of the sampled loop for the delay and the lag), and the figures
``sweeps.png`` and ``runs.png``.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

import dipc
from dipc import Realism
from dipc.analysis.sampled import critical_delay, critical_lag
from dipc.io import atomic_write
from dipc.plotting import new_figure, save_figure
from dipc.sim import simulate_batch
from dipc.tables import PAPER_X0

T_FINAL = 10.0
DT = 1e-3
SEED = 1
ENC = 2 * math.pi / 4096  # a 12-bit (4096 counts per turn) encoder

#: name -> (unit, values, how a value becomes (plant, realism))
SWEEPS = {
    "delay": ("ms", [0, 1, 2, 5, 10, 15, 20, 25, 30, 35, 40, 50], lambda v: ({}, Realism(delay=v * 1e-3))),
    "tau_u": ("ms", [0, 2, 5, 10, 20, 30, 40, 50, 60, 80], lambda v: ({}, Realism(tau_u=v * 1e-3))),
    "du_max": (
        "N/s",
        [1e4, 3000, 1000, 500, 300, 200, 100],
        lambda v: ({}, Realism(du_max=float(v))),
    ),
    "b0 (unmodelled)": ("N s/m", [0, 0.5, 1, 2, 5, 10, 20], lambda v: ({"b0": float(v)}, None)),
    "cf0 (unmodelled)": ("N", [0, 0.1, 0.3, 1, 2, 3, 5], lambda v: ({"cf0": float(v)}, None)),
    "b1=b2 (unmodelled)": ("N m s/rad", [0, 1e-3, 3e-3, 1e-2, 3e-2, 0.05], lambda v: ({"b1": v, "b2": v}, None)),
    "cf1=cf2 (unmodelled)": ("N m", [0, 1e-3, 3e-3, 1e-2, 2e-2, 0.05], lambda v: ({"cf1": v, "cf2": v}, None)),
    "noise on angles": (
        "rad",
        [0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2],
        lambda v: ({}, Realism(noise_std=(0.0, 0.0, v, 0.0, v, 0.0))),
    ),
    "noise, all six": (
        "rad (x10 on rates)",
        [0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2],
        lambda v: ({}, Realism(noise_std=(v, 10 * v, v, 10 * v, v, 10 * v))),
    ),
    "encoder + diff velocities": (
        "counts/turn",
        [65536, 16384, 4096, 1024, 512, 256],
        lambda v: ({}, Realism(quant_x0=1e-5, quant_phi=2 * math.pi / v, velocity="diff")),
    ),
    "encoder + diff + 100 Hz filter": (
        "counts/turn",
        [65536, 16384, 4096, 1024, 512, 256],
        lambda v: ({}, Realism(quant_x0=1e-5, quant_phi=2 * math.pi / v, velocity="diff", velocity_cutoff=100.0)),
    ),
}
CONTROLLERS = {"dbsmc": dipc.DBSMC(), "lqr": dipc.LQR()}


def settled(m: dict[str, float], ok: bool) -> bool:
    """Balanced: the run ends ok and both angles settle into their band (the cart is reported apart:
    the paper's DB-SMC brings it back slowly, c0 = 0.2, and is not inside 0.01 m at 10 s even ideally)."""
    return ok and all(np.isfinite(m[f"settling_{s}"]) for s in ("phi1", "phi2"))


def run_sweeps() -> list[dict]:
    rows = []
    x0 = np.array(PAPER_X0)
    for sweep, (unit, values, make) in SWEEPS.items():
        for cname, ctrl in CONTROLLERS.items():
            made = [make(v) for v in values]
            plants = [dipc.DIPCParams(**fr) for fr, _ in made]
            real = [r if r is not None else Realism() for _, r in made]
            res = simulate_batch(
                ctrl, np.tile(x0, (len(values), 1)), params=plants, t_final=T_FINAL, dt=DT, realism=real, seed=SEED
            )
            for i, v in enumerate(values):
                m = {k: float(a[i]) for k, a in res.metrics.items()}
                ok = bool(res.code[i] == 0)
                rows.append(
                    {
                        "sweep": sweep,
                        "unit": unit,
                        "value": v,
                        "controller": cname,
                        "status": str(res.status_names[i]),
                        "t_fail": "" if ok else f"{res.t_fail[i]:.3f}",
                        "settled": settled(m, ok),
                        "settling_s": max(m["settling_phi1"], m["settling_phi2"]),
                        "x0_final": float(res.x_final[i, 0]),
                        "iae_phi1": m["iae_phi1"],
                        "peak_u": m["peak_u"],
                        "chattering": m["chattering"],
                    }
                )
    return rows


def first_failure(rows, sweep, cname):
    for r in rows:
        if r["sweep"] == sweep and r["controller"] == cname and not r["settled"]:
            return r
    return None


#: Unmodelled friction whose linear threshold is computed: label -> fields set to the value.
LINEAR_FRICTION = {
    "b0": ("b0",),
    "b1": ("b1",),
    "b2": ("b2",),
    "b1=b2": ("b1", "b2"),
    "cf0 (slope cf0/v_s0 at rest)": ("cf0",),
    "cf1=cf2 (slope cf/v_s at rest)": ("cf1", "cf2"),
}


def critical_friction(ctrl, names, hi=100.0, modelled=False):
    """Smallest value of the friction ``names`` (set together) at which the sampled loop about the
    upright loses stability (bisection on the spectral radius), and the crossing mode's frequency.
    ``modelled``: the controller is designed on the plant, friction included (``model=plant``);
    otherwise it keeps its own (friction-free) model and the friction is unmodelled."""
    from dipc.analysis.sampled import sampled_loop

    def loop(v):
        plant = dipc.DIPCParams(**dict.fromkeys(names, v))
        return sampled_loop(ctrl.replace(model=plant) if modelled else ctrl, plant, dt=DT)

    if loop(hi).stable:
        return None, None
    lo = 0.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if loop(mid).stable else (lo, mid)
    rates = loop(hi * 1.001).rates
    crossing = rates[np.argmax(rates.real)]
    return hi, abs(crossing.imag)


def write_tables(rows, out: Path) -> None:
    fields = list(rows[0])

    def write_csv(fh):
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})

    atomic_write(out / "findings.csv", write_csv)
    lines = [
        "| effect (one at a time) | unit | DB-SMC stops settling at | LQR stops settling at |",
        "|---|---|---|---|",
    ]
    for sweep, (unit, values, _) in SWEEPS.items():
        cells = []
        for cname in CONTROLLERS:
            r = first_failure(rows, sweep, cname)
            if r is None:
                cells.append(f"settles up to {values[-1]:g}")
            else:
                how = r["status"] if r["status"] != "ok" else "ok, not settled"
                cells.append(f"{r['value']:g} ({how})")
        lines.append(f"| {sweep} | {unit} | {cells[0]} | {cells[1]} |")
    lines += ["", "Linear prediction (dipc.analysis.sampled, the sampled loop about the upright):", ""]
    lines += ["| controller | critical delay [periods = ms] | critical lag tau_u [ms] |", "|---|---|---|"]
    for cname, ctrl in CONTROLLERS.items():
        d = critical_delay(ctrl, dt=DT)
        tau = critical_lag(ctrl, dt=DT)
        lines.append(f"| {cname} | {d} | {1e3 * tau:.1f} |")
    lines += ["", "Unmodelled friction: the value at which the sampled loop about the upright loses stability:", ""]
    lines += ["| friction | DB-SMC | LQR |", "|---|---|---|"]
    for label, names in LINEAR_FRICTION.items():
        cells = []
        for ctrl in CONTROLLERS.values():
            v, w = critical_friction(ctrl, names)
            cells.append("stable to 100" if v is None else f"{v:.3g} (mode at {w:.1f} rad/s)")
        lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
    text = "\n".join(lines) + "\n"
    atomic_write(out / "findings.md", lambda fh: fh.write(text))


def plot_sweeps(rows, out: Path) -> None:
    names = list(SWEEPS)
    ncols = 4
    nrows = -(-len(names) // ncols)
    fig, axes = new_figure(nrows, ncols, figsize=(16, 3.2 * nrows), sharex=False)
    axes = np.atleast_1d(axes).ravel()
    for ax, sweep in zip(axes, names):
        unit, values, _ = SWEEPS[sweep]
        for cname, marker in (("dbsmc", "o"), ("lqr", "s")):
            sel = [r for r in rows if r["sweep"] == sweep and r["controller"] == cname]
            xs = np.arange(len(sel))
            ys = [r["settling_s"] if r["settled"] else np.nan for r in sel]
            ax.plot(xs, ys, marker=marker, label=cname)
            bad = [i for i, r in enumerate(sel) if not r["settled"]]
            ax.plot(bad, [T_FINAL] * len(bad), "x", color=ax.lines[-1].get_color(), ms=9)
        ax.set_xticks(np.arange(len(values)), [f"{v:g}" for v in values], rotation=45, fontsize=7)
        ax.set_title(f"{sweep} [{unit}]", fontsize=9)
        ax.set_ylim(0, T_FINAL + 0.5)
        ax.set_ylabel("angle settling time [s]", fontsize=8)
    for ax in axes[len(names) :]:
        ax.set_visible(False)
    axes[0].legend(fontsize=8)
    fig.suptitle("Settling time of the nominal runs (x = does not settle or falls); one effect at a time", fontsize=10)
    fig.tight_layout()
    save_figure(fig, out / "sweeps.png")


def plot_runs(out: Path) -> None:
    x0 = np.array(PAPER_X0)
    cases = [
        ("ideal", {}, None),
        ("delay 20 ms", {}, Realism(delay=0.02)),
        ("lag 30 ms", {}, Realism(tau_u=0.03)),
        ("cart Coulomb 2 N", {"cf0": 2.0}, None),
        ("12-bit encoder, diff", {}, Realism(quant_x0=1e-5, quant_phi=ENC, velocity="diff")),
    ]
    fig, axes = new_figure(2, 2, figsize=(13, 7), sharex=True)
    for col, (cname, ctrl) in enumerate(CONTROLLERS.items()):
        for label, fr, real in cases:
            r = dipc.simulate(ctrl, x0, params=dipc.DIPCParams(**fr), t_final=T_FINAL, realism=real, seed=SEED)
            axes[0, col].plot(r.t, r.x[:, 2], label=f"{label} ({r.status})", lw=1)
            axes[1, col].plot(r.t, r.u, lw=0.8)
        axes[0, col].set_title(cname)
        axes[0, col].set_ylabel("phi1 [rad]")
        axes[1, col].set_ylabel("applied force u [N]")
        axes[1, col].set_xlabel("t [s]")
        axes[0, col].set_ylim(-0.4, 0.4)
        axes[1, col].set_ylim(-40, 40)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out / "runs.png")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="docs/realism", help="output directory (default docs/realism)")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = run_sweeps()
    write_tables(rows, out)
    plot_sweeps(rows, out)
    plot_runs(out)
    print((out / "findings.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
