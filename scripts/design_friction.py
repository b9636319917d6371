#!/usr/bin/env python3
"""Friction in the design model: does a controller designed on the plant's friction settle where the
friction-free design does not? (docs/realism.md, "Friction in the design model")

    PYTHONPATH=src .venv/bin/python scripts/design_friction.py [--out FILE]

The paper's run (dipc.tables.PAPER_X0, 10 s at 1 kHz, Table 1) on plants with joint friction
``b1 = b2 = b``, for the DB-SMC (the paper's gains), the classical SMC and LQR (dipc's defaults), each
designed once on the friction-free model (the friction is unmodelled) and once on the plant itself
(``model = plant``: the laws' f(x) holds the friction, LQR's and the SMC's linear designs see it in
A).  Prints (and with ``--out`` writes) markdown tables: the runs (settled as in
scripts/realism_findings.py: ok and both angles inside 0.01 rad from some time on), the friction at
which the sampled loop about the upright loses stability for either design, the upright eigenvalues
of the DB-SMC at ``b = 0.03`` and the mechanism's coefficient.  A few seconds.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from realism_findings import DT, T_FINAL, critical_friction, settled  # noqa: E402

import dipc  # noqa: E402
from dipc.analysis.linear import closed_loop  # noqa: E402
from dipc.io import atomic_write  # noqa: E402
from dipc.model import friction_slope, mass_matrix  # noqa: E402
from dipc.sim import simulate_batch  # noqa: E402
from dipc.tables import PAPER_X0  # noqa: E402

VALUES = (0.0, 0.003, 0.01, 0.02, 0.03)
CONTROLLERS = {"dbsmc": dipc.DBSMC(), "smc": dipc.SMC(), "lqr": dipc.LQR()}
DESIGNS = {"friction-free model": False, "model = plant": True}
LINEAR = {"b1": ("b1",), "b2": ("b2",), "b1=b2": ("b1", "b2")}
#: Upper end of the bisection [N m s/rad] (30x the friction of the runs; LQR's Riccati design on a
#: model with much more joint friction has no finite solution).
HI = 1.0


def _cell(res, i) -> str:
    m = {k: float(a[i]) for k, a in res.metrics.items()}
    ok = bool(res.code[i] == 0)
    if settled(m, ok):
        return f"settles, {max(m['settling_phi1'], m['settling_phi2']):.2f} s"
    return "ok, not settled" if ok else f"{res.status_names[i]} at {res.t_fail[i]:.2f} s"


def run_table() -> list[str]:
    plants = [dipc.DIPCParams(b1=v, b2=v) for v in VALUES]
    x0s = np.tile(np.array(PAPER_X0), (len(VALUES), 1))
    head = " | ".join(f"b = {v:g}" for v in VALUES)
    lines = [f"| controller | design | {head} |", "|---|---|" + "---|" * len(VALUES)]
    for cname, ctrl in CONTROLLERS.items():
        for dname, modelled in DESIGNS.items():
            ctrls = [ctrl.replace(model=p) if modelled else ctrl for p in plants]
            res = simulate_batch(ctrls, x0s, params=plants, t_final=T_FINAL, dt=DT)
            cells = " | ".join(_cell(res, i) for i in range(len(VALUES)))
            lines.append(f"| {cname} | {dname} | {cells} |")
    return lines


def linear_table() -> list[str]:
    lines = ["| controller | friction | friction-free model | model = plant |", "|---|---|---|---|"]
    for cname, ctrl in CONTROLLERS.items():
        for label, names in LINEAR.items():
            cells = []
            for modelled in DESIGNS.values():
                v, w = critical_friction(ctrl, names, hi=HI, modelled=modelled)
                cells.append(f"stable to {HI:g}" if v is None else f"{v:.3g} (mode at {w:.1f} rad/s)")
            lines.append(f"| {cname} | {label} | {cells[0]} | {cells[1]} |")
    return lines


def _ev(ev) -> str:
    return ", ".join(f"{z.real:.2f}{z.imag:+.2f}j" if abs(z.imag) > 1e-9 else f"{z.real:.2f}" for z in ev)


def mechanism() -> list[str]:
    """The upright eigenvalues of the DB-SMC at b1 = b2 = 0.03, and what the exact cancellation of f2
    does with joint 2's friction: per unit ``b2``, the rate coefficients of ``(x0_ddot, phi1_ddot)`` on
    ``w = phi2_dot - phi1_dot`` in the plant, and after the force ``-f2_fric / g2`` that cancels its
    share of ``phi2_ddot`` (``d f / d w - (g / g2) d f2 / d w``)."""
    plant = dipc.DIPCParams(b1=0.03, b2=0.03)
    free = closed_loop(dipc.DBSMC(), plant).eigenvalues
    designed = closed_loop(dipc.DBSMC(model=plant), plant).eigenvalues
    ideal = closed_loop(dipc.DBSMC()).eigenvalues
    unit = dipc.DIPCParams(b2=1.0)
    D0 = mass_matrix(0.0, 0.0, unit)
    g = np.linalg.solve(D0, [1.0, 0.0, 0.0])
    dfdw = np.linalg.solve(D0, -friction_slope(unit))[:, 2]  # d(q_ddot)/d(phi2_dot) = d/dw at fixed phi1_dot
    after = dfdw - g * dfdw[2] / g[2]
    return [
        f"DB-SMC, linearized loop about the upright (dipc.analysis.linear.closed_loop): ideal plant: {_ev(ideal)};",
        f"plant b1 = b2 = 0.03, friction-free model: {_ev(free)};",
        f"plant b1 = b2 = 0.03, model = plant: {_ev(designed)}.",
        "",
        f"Joint 2's friction per unit b2 at the upright: d(x0_ddot, phi1_ddot, phi2_ddot)/dw = "
        f"({dfdw[0]:.3g}, {dfdw[1]:.3g}, {dfdw[2]:.3g}) 1/s per N m s/rad in the plant; g = "
        f"({g[0]:.3g}, {g[1]:.3g}, {g[2]:.3g}), g1/g2 = {g[1] / g[2]:.3g}; after the cancelling force: "
        f"({after[0]:.3g}, {after[1]:.3g}, {after[2]:.3g}); at b2 = 0.03 the phi1 entry is {0.03 * after[1]:.3g} 1/s.",
        "",
        *lqr_note(plant),
    ]


def lqr_note(plant) -> list[str]:
    """LQR's gain on phi2 for either design at b1 = b2 = 0.03, and the designed LQR's run from a fifth
    of the paper's initial state."""
    free, designed = dipc.LQR(), dipc.LQR(model=plant)
    small = dipc.simulate(designed, np.array(PAPER_X0) / 5, params=plant, t_final=T_FINAL, dt=DT)
    return [
        f"LQR at b1 = b2 = 0.03: du/dphi2 at upright {free.gain_at_upright()[4]:.0f} N/rad (friction-free model), "
        f"{designed.gain_at_upright()[4]:.0f} N/rad (model = plant); the designed LQR from PAPER_X0 / 5: "
        f"{small.status}, peak |u| {np.abs(small.u).max():.1f} N.",
    ]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None, help="also write the tables to this markdown file")
    args = p.parse_args(argv)
    lines = ["Runs from the paper's initial state, plant b1 = b2 = b (10 s):", "", *run_table()]
    lines += ["", "Sampled loop about the upright: the friction at which it loses stability:", "", *linear_table()]
    lines += ["", *mechanism()]
    text = "\n".join(lines) + "\n"
    if args.out:
        atomic_write(Path(args.out), lambda fh: fh.write(text))
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
