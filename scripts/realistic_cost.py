"""Where the time of the ``compiled-realistic`` bench row goes: the row's run with one effect left out
at a time (docs/performance.md, "Realism (friction, actuator, sensor) and speed").

Each variant is the DB-SMC run of ``dipc bench`` (paper's initial state, 10 s at 1 kHz) through
``dipc.engine.simulate_one``; the time is the smallest CPU time (``time.thread_time``) of 36 runs
per variant, the variants interleaved, so that other processes on a shared machine disturb the
comparison as little as possible.  Run: ``PYTHONPATH=src python scripts/realistic_cost.py``.
"""

from __future__ import annotations

import time

import numpy as np

import dipc
from dipc import engine
from dipc.bench import REALISTIC_FRICTION, realistic
from dipc.tables import paper_x0

N = 10_000
DT = 1e-3


def variants() -> dict[str, tuple[dipc.DIPCParams, dipc.Realism | None]]:
    ideal = dipc.DIPCParams()
    fr = ideal.replace(**REALISTIC_FRICTION)
    r = realistic()
    return {
        "ideal": (ideal, None),
        "all (the bench row)": (fr, r),
        "all but friction": (ideal, r),
        "all but the lag": (fr, r.replace(tau_u=0.0)),
        "all but the noise": (fr, r.replace(noise_std=0.0)),
        "all but differenced velocities": (fr, r.replace(velocity="true", velocity_cutoff=None)),
        "all but the sensor (friction, lag)": (fr, dipc.Realism(tau_u=r.tau_u)),
    }


def main() -> int:
    ctrl, x0, zeros = dipc.DBSMC(), paper_x0(), np.zeros(N)
    cases = variants()

    def run(p, r):
        engine.simulate_one(ctrl, x0, p, N, DT, 1, zeros, None, None, r, 1)

    for p, r in cases.values():
        run(p, r)  # compile / load
    best = dict.fromkeys(cases, float("inf"))
    for _ in range(12):
        for name, (p, r) in cases.items():
            for _ in range(3):
                t = time.thread_time()
                run(p, r)
                best[name] = min(best[name], time.thread_time() - t)
    base = best["ideal"]
    print(f"{'variant':36s} {'ns/step':>8s} {'x ideal':>8s}")
    for name, t in best.items():
        print(f"{name:36s} {t / N * 1e9:8.1f} {t / base:8.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
