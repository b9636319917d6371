"""The minimum swing-up time against the force limit and the track (docs/swingup.md).

    PYTHONPATH=src python scripts/swingup_min_time.py --out docs/swingup

writes ``min_time.csv`` (u_max [N], track_limit [m], the minimum time [s] or empty where no
swing-up was found, IPOPT's status of the best solve, the solve's wall time [s]) and
``min_time.png``.  Each point is a cold :func:`dipc.swingup.plan_swingup` at its defaults
(40 segments, every homotopy class), from both links hanging at rest.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from dipc.swingup import NoSwingUp, plan_swingup

U_MAX = (10.0, 15.0, 20.0, 25.0, 30.0, 40.0)
TRACK = (0.5, 0.75, 1.0, 1.5)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for track in TRACK:
        for u_max in U_MAX:
            try:
                p = plan_swingup(u_max=u_max, track_limit=track, segments=40)
                rows.append((u_max, track, f"{p.duration:.4f}", p.best.status, f"{p.solve_wall_s:.2f}"))
            except NoSwingUp as exc:
                rows.append((u_max, track, "", str(exc).rsplit("status: ", 1)[-1].rstrip(")"), ""))
            print(*rows[-1], flush=True)
    with open(out / "min_time.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("u_max", "track_limit", "min_time", "status", "solve_wall_s"))
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for track in TRACK:
        pts = [(r[0], float(r[2])) for r in rows if r[1] == track and r[2]]
        ax.plot([a for a, _ in pts], [b for _, b in pts], "o-", label=f"track +-{track:g} m")
    ax.set_xlabel("u_max [N]")
    ax.set_ylabel("minimum swing-up time [s]")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.savefig(out / "min_time.png", dpi=110)


if __name__ == "__main__":
    main()
