"""Where the energy-based swing-up works and where it does not (docs/swingup.md).

    PYTHONPATH=src python scripts/energy_swingup.py --out docs/swingup

``energy.csv``: for a grid of 144 gain sets of :class:`dipc.controllers.EnergySwingUp` (k_e,
u_pump, k_x, k_v), from both links hanging, u_max 30 N, the swing-up task: how many end upright at
rest (the sweeps' bands, the cart anywhere) on a +-1 m track in 20 s, on a +-3 m track in 60 s and
with no track in 60 s, and how many left the track.  ``energy_default.csv``: the default gains with
no track for 60 s, every 10th sample: the total energy against the upright's, and ``V / level``,
how far the state is from the catch's level set (1 = on its edge).
"""

from __future__ import annotations

import argparse
import csv
import itertools
from pathlib import Path

import numpy as np

import dipc
from dipc import kernels
from dipc.controllers import EnergySwingUp
from dipc.sim import simulate_batch
from dipc.sweeps.success import Success
from dipc.tasks import HANGING_X0, wrap_angles

GRID = list(itertools.product([0.5, 1.0, 2.0, 5.0], [5.0, 10.0, 20.0], [2.0, 5.0, 10.0, 20.0], [1.0, 2.0, 5.0]))
CASES = (("track +-1 m, 20 s", 1.0, 20.0), ("track +-3 m, 60 s", 3.0, 60.0), ("no track, 60 s", None, 60.0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    ctrls = [EnergySwingUp(k_e=a, u_pump=b, k_x=c, k_v=d) for a, b, c, d in GRID]
    anywhere = Success(band={"x0": float("inf")})
    rows = []
    for label, track, t_final in CASES:
        res = simulate_batch(
            ctrls, np.array(HANGING_X0), t_final=t_final, u_max=30.0, track_limit=track, task="swingup"
        )
        ok = anywhere.evaluate(res.code, res.x_final)
        rows.append((label, len(GRID), int(ok.sum()), int(np.sum(res.code == 2))))
        print(*rows[-1], flush=True)
    with open(out / "energy.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("case", "gain_sets", "swung_up", "left_track"))
        w.writerows(rows)
    c = EnergySwingUp()
    r = dipc.simulate(c, HANGING_X0, t_final=60.0, u_max=30.0, task="swingup", record_every=10)
    P = c.model.as_array()
    E = np.array([kernels.energy(tuple(x), P) for x in r.x])
    p = c.packed()
    S, level = p[kernels.EN_S : kernels.EN_S + 36].reshape(6, 6), p[kernels.EN_LEVEL]
    W = wrap_angles(r.x)
    V = np.einsum("ni,ij,nj->n", W, S, W) / level
    with open(out / "energy_default.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("t", "energy", "upright_energy", "V_over_level"))
        w.writerows((f"{t:.2f}", f"{e:.5f}", f"{c.upright_energy:.5f}", f"{v:.3g}") for t, e, v in zip(r.t, E, V))
    late = r.t >= 30.0
    print(f"default gains, no track: mean energy after 30 s {E[late].mean():.3f} J (upright {c.upright_energy:.3f} J), "
          f"closest V/level {V.min():.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
