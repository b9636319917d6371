"""``dipc bench``: the same closed loop timed five ways, plus each controller's cost per evaluation.

The closed loop: nominal plant (Table 1), DB-SMC with its defaults, ``x0 = 0, phi1 = pi/12,
phi2 = 0.1``, 10 s, control at 1 kHz (``dt = 1 ms``, one RK4 step per period).

Methods (``--json`` row names):

``python-control``
    The same sampled-data loop: every 1 ms the DB-SMC is evaluated (dipc's Python law) and held,
    and ``control.input_output_response`` of a ``control.nlsys`` of the plant (dipc's Python
    kernels as its update function, one input) integrates the held interval, RK45,
    ``rtol = 1e-8`` (default ``atol``).  python-control has no zero-order hold between a
    continuous plant and a sampled static controller, so this per-interval loop is the faithful
    ZOH; its trajectory equals dipc's to integration accuracy (printed column).
``solve_ivp``
    The same per-interval ZOH loop with ``scipy.integrate.solve_ivp`` (RK45, ``rtol = 1e-8``).

Both are also timed on the *continuous* closed loop ``F(x, DBSMC(t, x))`` in one call (a
closed-loop ``nlsys`` update function / one ``solve_ivp`` with ``t_eval`` = the grid): far
fewer calls, but a different system (the controller is not sampled at 1 kHz; the printed
deviation from the ZOH trajectory shows it).  They are printed, not written to ``--json``.
``numpy``
    ``dipc.simulate(..., method="numpy")``: the readable Python ZOH + RK4 loop.
``compiled``
    ``dipc.engine.simulate_one`` (what ``dipc.simulate`` uses): the same loop, compiled.
``compiled-batch``
    ``dipc.batch.simulate_batch`` of N copies (default 10^4), summaries only, on all cores, in
    lock-step lanes (SIMD across runs).  Alternating with it, the same batch with ``lanes=1``
    (each run on its own) is timed and printed (not written to ``--json``), with the ratio.

``ns_per_step`` is the time per trajectory divided by its 10^4 control periods (RK4 steps for
dipc's paths) for every method, so the rows compare; ``traj_steps_per_s`` is trajectories x
steps per second of wall time.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .common import CLIError, atomic_write, check_output_path, positive_float, positive_int

METHODS = ("python-control", "solve_ivp", "numpy", "compiled", "compiled-batch")
_BUDGETS = (("1 kHz", 1e-3), ("10 kHz", 1e-4))


def register(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="time the closed loop: python-control, solve_ivp, numpy, compiled, batch",
        description="Benchmark one closed loop (nominal plant, DB-SMC, x0=0, phi1=pi/12, phi2=0.1, 10 s, "
        "control at 1 kHz) with python-control, scipy solve_ivp, dipc's numpy path, dipc's compiled "
        "path and the compiled batch, in one process; print median times, ns per step, "
        "trajectory-steps per second and ratios, and each controller's cost per evaluation.",
        epilog="Example: dipc bench --json bench.json",
    )
    p.add_argument(
        "--repeats",
        type=positive_int,
        default=5,
        help="timed repeats of compiled-batch; compiled runs 5 x max(5, this) (default 5)",
    )
    p.add_argument(
        "--slow-repeats",
        type=positive_int,
        default=3,
        help="timed repeats of python-control, solve_ivp and numpy (default 3)",
    )
    p.add_argument("--n-batch", type=positive_int, default=10_000, help="trajectories in the batch (default 10000)")
    p.add_argument("--t-final", type=positive_float, default=10.0, help="horizon [s] (default 10)")
    p.add_argument(
        "--law-calls",
        type=positive_int,
        default=1_000_000,
        help="compiled calls per controller-cost measurement (default 1e6)",
    )
    p.add_argument(
        "--skip",
        action="append",
        default=[],
        choices=METHODS,
        metavar="METHOD",
        help=f"leave a method out (repeatable): {', '.join(METHODS)}",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="tiny sizes for a smoke test (0.2 s horizon, N=64, 1-2 repeats): numbers are not meaningful",
    )
    p.add_argument("--json", metavar="FILE", default=None, help="write the rows as JSON to FILE")
    p.add_argument("--no-progress", action="store_true", help="no progress messages on stderr")
    p.set_defaults(handler=run)


def _median_time(fn: Callable[[], Any], repeats: int, label: str, log) -> float:
    times = []
    for i in range(repeats):
        log(f"{label}: run {i + 1}/{repeats}")
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _fmt_time(s: float) -> str:
    if s >= 1.0:
        return f"{s:.3f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3f} ms"
    if s >= 1e-6:
        return f"{s * 1e6:.2f} us"
    return f"{s * 1e9:.1f} ns"


def run(args: argparse.Namespace) -> int:
    if args.json:
        check_output_path(args.json, "--json", (".json",))
    quiet_progress = args.no_progress

    def log(msg: str) -> None:
        if not quiet_progress:
            print(f"[bench] {msg}", file=sys.stderr, flush=True)

    t_final, n_batch, repeats, slow_repeats, law_calls = (
        args.t_final,
        args.n_batch,
        args.repeats,
        args.slow_repeats,
        args.law_calls,
    )
    if args.quick:
        t_final, n_batch, repeats, slow_repeats, law_calls = 0.2, 64, 2, 1, 10_000
    dt = 1e-3
    n = int(round(t_final / dt))
    if n < 1 or abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise CLIError(f"--t-final must be a whole number of milliseconds, got {t_final!r}")
    skip = set(args.skip)

    log("importing and compiling (from the cache when it exists)")
    import dipc

    from .. import engine, kernels
    from ..batch import simulate_batch
    from ..simulate import simulate

    plant = dipc.DIPCParams()
    ctrl = dipc.DBSMC()
    P = plant.as_array()
    x0 = np.array([0.0, 0.0, math.pi / 12, 0.0, 0.1, 0.0])
    zeros = np.zeros(n)
    grid = np.arange(n + 1) * dt

    # reference ZOH trajectory (compiled) and warm-up of the compiled paths
    xs_ref, _, _, code, _ = engine.simulate_one(ctrl, x0, plant, n, dt, 1, zeros, None, None)
    simulate_batch(ctrl, x0, t_final=t_final, dt=dt, n_runs=2)

    def closed_loop(t, x):
        return np.array(kernels.derivative(x, ctrl(t, x), P))

    results: dict[str, float] = {}
    info: dict[str, float] = {}  # printed, not in --json: the continuous-controller variants, batch lanes=1
    info_repeats: dict[str, int] = {}
    notes_info: dict[str, str] = {}
    deviation: dict[str, float] = {}
    notes: dict[str, str] = {}

    def zoh_loop(step):
        """The 1 kHz ZOH loop with ``step(k, x, u) -> x(t_k+1)`` integrating one held interval."""
        x = x0.copy()
        xs = np.empty((n + 1, 6))
        xs[0] = x
        for k in range(n):
            x = step(k, x, ctrl(k * dt, x.copy()))
            xs[k + 1] = x
        return xs

    if "python-control" not in skip:
        try:
            import control
        except ImportError:
            notes["python-control"] = "not installed (pip install 'dipc[bench]')"
            log("python-control not installed: skipped")
        else:
            plant_sys = control.nlsys(
                lambda t, x, u, params: np.array(kernels.derivative(x, u[0], P)),
                None,
                inputs=1,
                states=6,
                outputs=6,
                name="dipc_plant",
            )
            loop_sys = control.nlsys(
                lambda t, x, u, params: closed_loop(t, x), None, inputs=0, states=6, outputs=6, name="dipc_dbsmc"
            )
            out = {}

            def pc_step(k, x, u):
                r = control.input_output_response(
                    plant_sys, [k * dt, (k + 1) * dt], u, x, solve_ivp_method="RK45", solve_ivp_kwargs={"rtol": 1e-8}
                )
                return r.states[:, -1]

            def pc():
                out["r"] = zoh_loop(pc_step)

            def pc_cont():
                out["c"] = control.input_output_response(
                    loop_sys, grid, 0.0, x0, solve_ivp_method="RK45", solve_ivp_kwargs={"rtol": 1e-8}
                ).states.T

            results["python-control"] = _median_time(pc, slow_repeats, "python-control (ZOH)", log)
            deviation["python-control"] = float(np.max(np.abs(out["r"] - xs_ref)[:, [2, 4]]))
            info["python-control, continuous u"] = _median_time(
                pc_cont, slow_repeats, "python-control (continuous)", log
            )
            deviation["python-control, continuous u"] = float(np.max(np.abs(out["c"] - xs_ref)[:, [2, 4]]))

    if "solve_ivp" not in skip:
        from scipy.integrate import solve_ivp

        out = {}

        def si_step(k, x, u):
            r = solve_ivp(
                lambda t, y: np.array(kernels.derivative(y, u, P)), (k * dt, (k + 1) * dt), x, method="RK45", rtol=1e-8
            )
            return r.y[:, -1]

        def si():
            out["r"] = zoh_loop(si_step)

        def si_cont():
            out["c"] = solve_ivp(closed_loop, (0.0, grid[-1]), x0, method="RK45", rtol=1e-8, t_eval=grid).y.T

        results["solve_ivp"] = _median_time(si, slow_repeats, "solve_ivp (ZOH)", log)
        deviation["solve_ivp"] = float(np.max(np.abs(out["r"] - xs_ref)[:, [2, 4]]))
        info["solve_ivp, continuous u"] = _median_time(si_cont, slow_repeats, "solve_ivp (continuous)", log)
        deviation["solve_ivp, continuous u"] = float(np.max(np.abs(out["c"] - xs_ref)[:, [2, 4]]))

    if "numpy" not in skip:
        out = {}

        def npy():
            out["r"] = simulate(ctrl, x0, params=plant, t_final=t_final, dt=dt, method="numpy")

        results["numpy"] = _median_time(npy, slow_repeats, "numpy", log)
        deviation["numpy"] = float(np.max(np.abs(out["r"].x - xs_ref)[:, [2, 4]]))

    if "compiled" not in skip:
        reps = max(repeats, 5)  # a few ms each: more repeats for a stable median

        def comp():
            engine.simulate_one(ctrl, x0, plant, n, dt, 1, zeros, None, None)

        results["compiled"] = _median_time(comp, reps * 5, "compiled", lambda m: None)
        log(f"compiled: {reps * 5} runs")
        deviation["compiled"] = 0.0

    if "compiled-batch" not in skip:
        out = {}

        def bat():
            out["r"] = simulate_batch(ctrl, x0, t_final=t_final, dt=dt, n_runs=n_batch)

        def bat1():
            out["r1"] = simulate_batch(ctrl, x0, t_final=t_final, dt=dt, n_runs=n_batch, lanes=1)

        # the lock-step lanes (the default) and one run at a time, alternating, on the same runs
        simulate_batch(ctrl, x0, t_final=t_final, dt=dt, n_runs=2, lanes=1)
        t_lanes, t_one = [], []
        for i in range(repeats):
            t_lanes.append(_median_time(bat, 1, f"compiled-batch (N={n_batch}) {i + 1}/{repeats}", log))
            t_one.append(_median_time(bat1, 1, f"compiled-batch, lanes=1 (N={n_batch}) {i + 1}/{repeats}", log))
        results["compiled-batch"] = statistics.median(t_lanes) / n_batch
        deviation["compiled-batch"] = float(np.max(np.abs(out["r"].x_final - xs_ref[-1])[:, [2, 4]]))
        m1 = "compiled-batch, lanes=1"
        info[m1] = statistics.median(t_one) / n_batch
        info_repeats[m1] = repeats
        deviation[m1] = float(np.max(np.abs(out["r1"].x_final - xs_ref[-1])[:, [2, 4]]))
        notes_info[m1] = "one run at a time, not SIMD; not in --json"

    rows = []
    for m in METHODS:
        if m in results:
            s = results[m]
            rows.append(
                {"method": m, "median_s_per_trajectory": s, "ns_per_step": s / n * 1e9, "traj_steps_per_s": n / s}
            )

    # ---- controller cost per evaluation
    log("controller cost per evaluation")
    states = np.ascontiguousarray(xs_ref[:: max(1, n // 1000)])
    controllers = [("dbsmc", ctrl), ("lqr", dipc.LQR()), ("smc", dipc.SMC()), ("none", dipc.NoControl())]
    law_rows = []
    for name, c in controllers:
        comp_s = min(engine.law_cost(c, states, law_calls) for _ in range(3))
        m_py = min(len(states), 2000)
        t0 = time.perf_counter()
        for i in range(m_py):
            c(0.0, states[i])
        py_s = (time.perf_counter() - t0) / m_py
        law_rows.append((name, comp_s, py_s))

    # ---- report
    import numba

    print(
        f"dipc bench: DB-SMC closed loop, nominal plant, x0=(0, 0, pi/12, 0, 0.1, 0), {n * dt:g} s at 1 kHz "
        f"({n} RK4 steps); numba {numba.__version__}, {numba.get_num_threads()} threads"
    )
    print(
        f"{'method':<29} {'median/traj':>12} {'ns/step':>12} {'traj-steps/s':>14} {'repeats':>8} "
        f"{'max|dphi| vs ZOH':>17}"
    )
    reps_of = {
        "python-control": slow_repeats,
        "solve_ivp": slow_repeats,
        "numpy": slow_repeats,
        "compiled": max(repeats, 5) * 5,
        "compiled-batch": repeats,
    }
    for r in rows:
        m = r["method"]
        print(
            f"{m:<29} {_fmt_time(r['median_s_per_trajectory']):>12} {r['ns_per_step']:>12.1f} "
            f"{r['traj_steps_per_s']:>14.3e} {reps_of[m]:>8} {deviation[m]:>17.2e}"
        )
    for m, s in info.items():
        print(
            f"{m:<29} {_fmt_time(s):>12} {s / n * 1e9:>12.1f} {n / s:>14.3e} {info_repeats.get(m, slow_repeats):>8} "
            f"{deviation[m]:>17.2e}   ({notes_info.get(m, 'not a ZOH loop; not in --json')})"
        )
    for m, why in notes.items():
        print(f"{m:<29} skipped: {why}")
    if "compiled-batch" in results:
        print(
            f"(compiled-batch: N = {n_batch} trajectories per call, time per trajectory = call time / N; "
            f"lock-step lanes of {engine.LANES} runs, SIMD across runs)"
        )
        m1 = "compiled-batch, lanes=1"
        print(
            f"compiled-batch lanes speed-up: {info[m1] / results['compiled-batch']:.2f}x vs {m1} "
            f"(the two alternate, {repeats} calls each)"
        )
    for fast in ("compiled", "compiled-batch"):
        if fast not in results:
            continue
        ratios = [f"{results[m] / results[fast]:,.1f}x vs {m}" for m in METHODS if m in results and m != fast]
        print(f"{fast} speed-up: " + ", ".join(ratios))
    print()
    print("controller cost per evaluation (states along the DB-SMC trajectory)")
    print(
        f"{'controller':<10} {'compiled':>10} {'share 1 kHz':>12} {'share 10 kHz':>13} {'python call':>12} "
        f"{'share 1 kHz':>12} {'share 10 kHz':>13}"
    )
    for name, comp_s, py_s in law_rows:
        print(
            f"{name:<10} {_fmt_time(comp_s):>10} {comp_s / 1e-3:>12.4%} {comp_s / 1e-4:>13.4%} "
            f"{_fmt_time(py_s):>12} {py_s / 1e-3:>12.2%} {py_s / 1e-4:>13.2%}"
        )
    if args.quick:
        print("(--quick: tiny sizes, the numbers are not meaningful)")

    if args.json:
        atomic_write(args.json, lambda fh: fh.write(json.dumps(rows, indent=2) + "\n"))
        log(f"wrote {args.json}")
    return 0
