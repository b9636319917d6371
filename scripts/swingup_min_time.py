"""The minimum swing-up time against the force limit and the track (docs/swingup.md).

    PYTHONPATH=src python scripts/swingup_min_time.py --out docs/swingup

writes ``min_time.csv`` (u_max [N], track_limit [m], the minimum time [s] or empty where no
swing-up was found, IPOPT's status of the best solve, the solve's wall time [s]) and
``min_time.png``.  Each point is a cold :func:`dipc.swingup.plan_swingup` at its defaults
(40 segments, every homotopy class), from both links hanging at rest, plus a continuation: each
point is solved from the converged solutions at the next tighter limits (the shorter track at the
same force, the smaller force on the same track) as well, so a looser limit never reports a longer
time than a tighter one found (``min_time``); ``cold_time`` is the cold solve alone.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from dipc.swingup import NoSwingUp, plan_swingup

U_MAX = (10.0, 15.0, 20.0, 25.0, 30.0, 40.0)
TRACK = (0.5, 0.75, 1.0, 1.5)


def _plan(u_max, track, warm):
    try:
        return plan_swingup(u_max=u_max, track_limit=track, segments=40, warm_start=warm)
    except NoSwingUp:
        return None


def _time(p) -> str:
    return "" if p is None else f"{p.duration:.4f}"


def _tighter(u_max, track):
    """The grid's neighbours at tighter limits: the next shorter track, the next smaller force."""
    i, j = U_MAX.index(u_max), TRACK.index(track)
    return [k for k in ((u_max, TRACK[j - 1]) if j else None, (U_MAX[i - 1], track) if i else None) if k]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    rows, found = [], {}
    for track in TRACK:
        for u_max in U_MAX:
            cold = _plan(u_max, track, ())
            warm = [c for key in _tighter(u_max, track) for c in found.get(key, ())]
            best = _plan(u_max, track, warm) if warm else cold
            found[(u_max, track)] = best.candidates if best is not None else ()
            rows.append((u_max, track, _time(best), _time(cold),
                         "none found" if best is None else best.best.status,
                         "" if cold is None else f"{cold.solve_wall_s:.2f}"))  # fmt: skip
            print(*rows[-1], flush=True)
    with open(out / "min_time.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("u_max", "track_limit", "min_time", "cold_time", "status", "cold_solve_wall_s"))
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
