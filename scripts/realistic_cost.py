"""Where the time of the ``compiled-realistic`` bench row goes: the row's run with one effect left out
at a time (docs/performance.md, "Realism (friction, actuator, sensor) and speed").

Each variant is the DB-SMC run of ``dipc bench`` (paper's initial state, 10 s at 1 kHz) through
``dipc.engine.simulate_one``; the time is the smallest CPU time (``time.thread_time``) of 36 runs
per variant, the variants interleaved, so that other processes on a shared machine disturb the
comparison as little as possible.  Then two measurements of how the row is timed: the cost of one
call apart from its steps (a 2-step run, smallest wall time of 300), and the minor page faults per
run when the previous run's result is still held while the next one allocates its arrays, against
dropping it at once (``resource.getrusage``); the bench's own procedure (10 groups of 5 alternating
pairs of single runs of the row and the ideal run, wall time; the row with the ideal run's records,
then with its measured states recorded too), each side's spread and its CPU time.  Last, the loop
alone: ``engine.run_one`` with its arrays allocated once, so that neither the call nor where the
allocator puts fresh arrays enters, for the ideal run, the bench row, friction and lag only,
friction and lag with the sensor stage forced on and every sensor effect at zero, and the bench
row without the record of its measured states (each pair alternating in a process of its own;
smallest CPU time of 36 runs).  Run: ``PYTHONPATH=src python scripts/realistic_cost.py``.
"""

from __future__ import annotations

import resource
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
        "all, viscous friction only": (fr.replace(cf0=0.0, cf1=0.0, cf2=0.0), r),
        "all, Coulomb on the cart only": (fr.replace(cf1=0.0, cf2=0.0), r),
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
    print()
    call_costs(ctrl, x0, cases)
    print()
    page_faults(cases)
    print()
    bench_spread(cases)
    print()
    loop_alone()
    return 0


def call_costs(ctrl, x0, cases) -> None:
    """The time of a call of a 2-step run: what a call costs apart from its steps."""
    d = np.zeros(2)
    for name in ("ideal", "all (the bench row)"):
        p, r = cases[name]
        best = float("inf")
        for _ in range(300):
            t = time.perf_counter()
            engine.simulate_one(ctrl, x0, p, 2, DT, 1, d, None, None, r, 1)
            best = min(best, time.perf_counter() - t)
        print(f"call of a 2-step run, {name}: {best * 1e6:.1f} us")


def page_faults(cases) -> None:
    """Minor page faults per run of the bench row, the previous result held or dropped."""
    p, r = cases["all (the bench row)"]
    for hold in (True, False):
        kept, faults = None, []
        for _ in range(12):
            f0 = resource.getrusage(resource.RUSAGE_THREAD).ru_minflt
            out = engine.simulate_one(dipc.DBSMC(), paper_x0(), p, N, DT, 1, np.zeros(N), None, None, r, 1)
            faults.append(resource.getrusage(resource.RUSAGE_THREAD).ru_minflt - f0)
            kept = out if hold else None
            del out
        print(f"page faults per run, previous result {'held' if hold else 'dropped'}: {faults[2:]}")
        del kept


def bench_spread(cases) -> None:
    """The bench's procedure (:func:`dipc.bench.paired_times`: 10 groups of 5 alternating pairs of
    single runs, wall time), the bench row recording what the ideal run records (the verdict's
    records), then with its measured states recorded too: each side's fastest, median and slowest
    run, its median CPU time (``time.thread_time``: equal to the wall time when the process is not
    descheduled), and the ratio of the fastest runs (the bench's verdict) against the median of the
    pairs' ratios."""
    import statistics

    from dipc.bench import paired_times

    ctrl, x0, zeros = dipc.DBSMC(), paper_x0(), np.zeros(N)

    def runner(name, measured=True):
        p, r = cases[name]
        return lambda: engine.simulate_one(ctrl, x0, p, N, DT, 1, zeros, None, None, r, 1, measured=measured)

    for measured in (False, True):
        row = "all (the bench row)" + (", measured states recorded too" if measured else ", the same records")
        pairs = paired_times(runner("all (the bench row)", measured), runner("ideal"), 10, 5)
        print(f"the bench's procedure (10 groups of 5 alternating pairs), ms per run, {row}:")
        for name, side in zip(("the row", "ideal"), ("a", "b"), strict=True):
            ts, cs = pairs.runs(side), pairs.runs(side + "_cpu")
            print(
                f"  {name}: fastest {min(ts) * 1e3:.3f}, median {statistics.median(ts) * 1e3:.3f}, "
                f"slowest {max(ts) * 1e3:.3f}; median CPU time {statistics.median(cs) * 1e3:.3f}"
            )
        print(
            f"  ratio of the fastest runs {pairs.fastest_ratio():.3f}, median of the pairs' ratios "
            f"{pairs.median_ratio():.3f}, ratio of the medians {pairs.median('a') / pairs.median('b'):.3f}"
        )


_LOOP_ALONE = r"""
import sys, time
import numpy as np
import dipc
from dipc import engine, kernels
from dipc.bench import REALISTIC_FRICTION, realistic
from dipc.tables import paper_x0

N, DT = 10_000, 1e-3
law, cp = engine.controller_spec(dipc.DBSMC())
run_one = engine.for_law(law, cp.size).single.run_one
fr, r = dipc.DIPCParams().replace(**REALISTIC_FRICTION), realistic()
lag = dipc.Realism(tau_u=r.tau_u)


def args(p, real, stage=False, measured=True):
    rp = None if real is None else real.packed(DT, 1, N)
    if stage:
        rp[kernels.RL_SENSE] = 1.0  # the sensor stage on, every sensor effect 0
    sensed = measured and rp is not None and rp[kernels.RL_SENSE] != 0.0
    F = p.friction() if p.has_friction else None
    ys = np.empty((N + 2, 6)) if sensed else np.empty((0, 6))
    head = (cp, np.asarray(paper_x0(), dtype=float), p.as_array(), F, rp, kernels.quantizing(rp), N, DT, 1)
    tail = (np.zeros(3), 1, np.empty((N + 2, 6)), np.empty(N + 2), np.empty(N + 2), ys, np.empty(0))
    return head + (np.zeros(N), np.empty(0), np.uint64(1), -1.0, -1.0, kernels.FALL_ANGLE) + tail


cases = {
    "ideal": args(dipc.DIPCParams(), None), "the bench row": args(fr, r),
    "friction and lag": args(fr, lag), "friction, lag, empty sensor stage": args(fr, lag, stage=True),
    "the bench row without its measured record": args(fr, r, measured=False),
}
pair = [sys.argv[1], sys.argv[2]]
for name in pair:
    run_one(*cases[name])
best = dict.fromkeys(pair, float("inf"))
for _ in range(12):
    for name in pair:
        for _ in range(3):
            t = time.thread_time()
            run_one(*cases[name])
            best[name] = min(best[name], time.thread_time() - t)
print(" ".join(f"{best[name] / N * 1e9:.1f}" for name in pair))
"""


def loop_alone() -> None:
    """The loop alone, each pair in a fresh process (``_LOOP_ALONE``)."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    print("the loop alone (run_one, arrays allocated once), ns/step:")
    for a, b in (
        ("ideal", "the bench row"),
        ("friction and lag", "friction, lag, empty sensor stage"),
        ("the bench row", "the bench row without its measured record"),
    ):
        out = subprocess.run(
            [sys.executable, "-c", _LOOP_ALONE, a, b], env=env, capture_output=True, text=True, check=True
        )
        ta, tb = (float(v) for v in out.stdout.split())
        print(f"  {a} {ta:.1f}, {b} {tb:.1f}: ratio {tb / ta:.3f}")


if __name__ == "__main__":
    raise SystemExit(main())
