"""The swing-up's closed loop under plant mismatch and hardware effects, one at a time (docs/swingup.md).

    PYTHONPATH=src python scripts/swingup_robustness.py --plan 0.8=docs/swingup/plan.csv \
        --plan 0.6=docs/swingup/plan_margin06.csv --out docs/swingup

runs :func:`dipc.sweeps.montecarlo` (n = 1000, seed 0, the ``swingup`` task from both links
hanging, ``u_max`` 30 N, track +-1 m, 5 s) of the ``swingup`` controller tracking each ``--plan
LABEL=FILE`` and writes ``robustness.csv``: per case and plan the success fraction, its 95 %
Wilson interval and the fraction of runs that left the track.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from dipc.controllers import SwingUp
from dipc.sweeps.montecarlo import Uncertainty, montecarlo
from dipc.sweeps.stats import wilson_interval
from dipc.tasks import HANGING_X0

CASES = (
    ("nominal", {}),
    ("masses +-10 %", {"mass": 0.1}),
    ("masses +-20 %", {"mass": 0.2}),
    ("lengths +-10 %", {"length": 0.1}),
    ("sensor noise 0.002 rad (0.02 rad/s)", {"sensor_noise": (0.002, 0.002)}),
    ("sensor noise 0.01 rad (0.1 rad/s)", {"sensor_noise": (0.01, 0.01)}),
    ("delay 2 ms", {"delay": (0.002, 0.002)}),
    ("delay 5 ms", {"delay": (0.005, 0.005)}),
    ("actuator lag 5 ms", {"lag": (0.005, 0.005)}),
    ("actuator lag 20 ms", {"lag": (0.02, 0.02)}),
    ("viscous friction U(0, 0.005)", {"friction": (0.0, 0.005)}),
    ("viscous friction U(0, 0.02)", {"friction": (0.0, 0.02)}),
    ("viscous friction U(0, 0.1)", {"friction": (0.0, 0.1)}),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plan", action="append", required=True, metavar="LABEL=FILE")
    ap.add_argument("--out", required=True)
    ap.add_argument("--n", type=int, default=1000)
    a = ap.parse_args()
    plans = [tuple(p.split("=", 1)) for p in a.plan]
    ctrls = {label: SwingUp(plan=path) for label, path in plans}
    rows = []
    for case, unc in CASES:
        for label, ctrl in ctrls.items():
            res = montecarlo({"swingup": ctrl}, n=a.n, uncertainty=Uncertainty(**unc), seed=0,
                             x0=np.array(HANGING_X0), t_final=5.0, u_max=30.0, track_limit=1.0, task="swingup")  # fmt: skip
            k = int(np.sum(res.success))
            lo, hi = wilson_interval(k, a.n)
            left = np.mean(res.results[:, 0] == 2)
            rows.append((case, label, f"{k / a.n:.3f}", f"{lo:.3f}", f"{hi:.3f}", f"{left:.3f}"))
            print(*rows[-1], flush=True)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "robustness.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("case", "margin", "success", "wilson95_lo", "wilson95_hi", "left_track"))
        w.writerows(rows)


if __name__ == "__main__":
    main()
