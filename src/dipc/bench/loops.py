"""The timed closed loops of ``dipc bench``: the same closed loop timed five ways, the long run,
and each controller's cost per evaluation (the sweep and tuning rows: :mod:`dipc.bench.studies`).

The closed loop: nominal plant (Table 1), DB-SMC with its defaults, the paper's initial state
(:data:`dipc.tables.PAPER_X0`), 10 s, control at 1 kHz (``dt = 1 ms``, one RK4 step per period).

Methods (the ``--json`` row names, :data:`METHODS`):

``python-control``
    The same sampled-data loop: every 1 ms the DB-SMC is evaluated (dipc's Python law) and held,
    and ``control.input_output_response`` of a ``control.nlsys`` of the plant (dipc's Python
    kernels as its update function, one input) integrates the held interval, RK45,
    ``rtol = 1e-8`` (default ``atol``).  python-control has no zero-order hold between a
    continuous plant and a sampled static controller, so this per-interval loop is the faithful
    ZOH; its trajectory equals dipc's to integration accuracy (the deviation column).
``solve_ivp``
    The same per-interval ZOH loop with ``scipy.integrate.solve_ivp`` (RK45, ``rtol = 1e-8``).

Both are also timed on the *continuous* closed loop ``F(x, DBSMC(t, x))`` in one call (a
closed-loop ``nlsys`` update function / one ``solve_ivp`` with ``t_eval`` = the grid): far
fewer calls, but a different system (the controller is not sampled at 1 kHz; the deviation
from the ZOH trajectory shows it).  They are extra rows, not in ``--json``.

``numpy``
    ``dipc.simulate(..., backend="numpy")``: the readable Python ZOH + RK4 loop.
``compiled``
    ``dipc.engine.simulate_one`` (what ``dipc.simulate`` uses): the same loop, compiled.
``compiled-realistic``
    The compiled single run with every effect of ``docs/realism.md`` on at once
    (:data:`REALISTIC_FRICTION` in the plant, :func:`realistic`: actuator lag 5 ms, delay 2 ms,
    sensor noise, differenced and low-pass filtered velocities, seed 1), single runs alternating
    with the ideal compiled run (:func:`dipc.bench.paired_times`), recording what that run records
    (state, force, command).  It prints the ratio of the two sides' fastest runs (why the fastest
    runs and these records: ``docs/performance.md``) with the median of the pairs' ratios, then the same with the
    measured states recorded as well (``dipc.simulate``'s default).  Its time column is the
    median of its runs, as for every row; its deviation column is the realism's effect on the
    trajectory, not an error.
``compiled-batch``
    ``dipc.simulate_batch`` of N copies (default 10^4), summaries only, on all cores, in
    lock-step lanes (SIMD across runs).  Alternating with it, the same batch with ``lanes=1``
    (each run on its own) is timed as an extra row, with the ratio.

A long run (:func:`time_long_run`, not in ``--json``): the compiled single run of the DB-SMC
from ``phi1 = 0.1`` over :data:`LONG_RUN_T` = 10^4 s, whose state decays towards zero, against
:data:`LONG_RUN_PIECES` = 10 runs of 10^3 s from the same start: the same number of steps.
Before the flush of tiny states (:data:`dipc.kernels.TINY_STATE`) the long run reached subnormal
numbers after some 2000 s and took about 30 times as long; now the ratio is about 1.

``ns_per_step`` is the time per trajectory divided by its control periods (RK4 steps for dipc's
paths) for every method, so the rows compare; ``traj_steps_per_s`` is trajectories x steps per
second of wall time.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

from ..tables import STATE_INDEX, paper_x0
from .model import (
    DT,
    LANES_ONE,
    LONG_RUN_PIECES,
    LONG_RUN_T,
    REALISTIC_FRICTION,
    REALISTIC_ROW,
    BenchReport,
    BenchSettings,
    LawCost,
    Log,
    LongRun,
    Timing,
    median_time,
    paired_times,
    steps_of,
)
from .user_law import time_user_law, time_user_law_batch

__all__ = ["Loop", "TIMERS", "law_costs", "realistic", "time_long_run"]

#: Columns of the angles, whose largest deviation from the ZOH reference each row reports.
_ANGLES = [STATE_INDEX["phi1"], STATE_INDEX["phi2"]]


def time_long_run(t_final: float = LONG_RUN_T, pieces: int = LONG_RUN_PIECES, log: Log | None = None) -> LongRun:
    """Time the DB-SMC from ``phi1 = 0.1`` (the issue-14 case) over ``t_final`` in one compiled run and
    in ``pieces`` runs of ``t_final / pieces`` (two samples stored per run: ``record_every``)."""
    import dipc

    x0 = np.zeros(len(STATE_INDEX))
    x0[STATE_INDEX["phi1"]] = 0.1
    ctrl = dipc.DBSMC()

    def run(tf: float) -> None:
        dipc.simulate(ctrl, x0, t_final=tf, dt=DT, record_every=steps_of(tf), backend="compiled")

    run(1.0)  # compile / load
    piece = t_final / pieces
    long_s = median_time(lambda: run(t_final), 1, f"long run ({t_final:g} s)", log)
    pieces_s = median_time(lambda: [run(piece) for _ in range(pieces)], 1, f"{pieces} runs of {piece:g} s", log)
    return LongRun(float(t_final), int(pieces), long_s, pieces_s)


class Loop:
    """The benchmark's closed loop: the plant, the controller, the grid and the compiled reference."""

    def __init__(self, n: int):
        import dipc

        self.n = n
        self.plant = dipc.DIPCParams()
        self.ctrl = dipc.DBSMC()
        self.P = self.plant.as_array()
        self.x0 = paper_x0()
        self.zeros = np.zeros(n)
        self.grid = np.arange(n + 1) * DT
        self.xs_ref = self.simulate_compiled()

    def simulate_compiled(self) -> np.ndarray:
        from .. import engine

        return engine.simulate_one(self.ctrl, self.x0, self.plant, self.n, DT, 1, self.zeros, None, None)[0]

    def deviation(self, xs: np.ndarray) -> float:
        """Largest angle deviation of a trajectory from the reference."""
        return float(np.max(np.abs(xs - self.xs_ref)[:, _ANGLES]))

    def final_deviation(self, x_final: np.ndarray) -> float:
        return float(np.max(np.abs(x_final - self.xs_ref[-1])[:, _ANGLES]))

    def derivative(self, x, u) -> np.ndarray:
        from .. import kernels

        return np.array(kernels.derivative(x, u, self.P))

    def closed_loop(self, t, x) -> np.ndarray:
        """The continuous closed loop ``F(x, DBSMC(t, x))`` (not sampled)."""
        return self.derivative(x, self.ctrl(t, x))

    def zoh(self, step: Callable[[int, np.ndarray, float], np.ndarray]) -> np.ndarray:
        """The 1 kHz ZOH loop with ``step(k, x, u) -> x(t_k+1)`` integrating one held interval."""
        x = self.x0.copy()
        xs = np.empty((self.n + 1, 6))
        xs[0] = x
        for k in range(self.n):
            x = step(k, x, self.ctrl(k * DT, x.copy()))
            xs[k + 1] = x
        return xs


def _time_python_control(loop: Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    try:
        import control
    except ImportError:
        rep.skipped["python-control"] = "not installed (pip install 'dipc[bench]')"
        log("python-control not installed: skipped")
        return
    plant_sys = control.nlsys(
        lambda t, x, u, params: loop.derivative(x, u[0]), None, inputs=1, states=6, outputs=6, name="dipc_plant"
    )
    loop_sys = control.nlsys(
        lambda t, x, u, params: loop.closed_loop(t, x), None, inputs=0, states=6, outputs=6, name="dipc_dbsmc"
    )
    ivp = {"solve_ivp_method": "RK45", "solve_ivp_kwargs": {"rtol": 1e-8}}
    out: dict[str, np.ndarray] = {}

    def step(k, x, u):
        return control.input_output_response(plant_sys, [k * DT, (k + 1) * DT], u, x, **ivp).states[:, -1]

    def zoh():
        out["r"] = loop.zoh(step)

    def continuous():
        out["c"] = control.input_output_response(loop_sys, loop.grid, 0.0, loop.x0, **ivp).states.T

    t = median_time(zoh, s.slow_repeats, "python-control (ZOH)", log)
    rep.rows.append(Timing("python-control", t, s.slow_repeats, loop.deviation(out["r"])))
    t = median_time(continuous, s.slow_repeats, "python-control (continuous)", log)
    rep.extra.append(
        Timing(
            "python-control, continuous u",
            t,
            s.slow_repeats,
            loop.deviation(out["c"]),
            "not a ZOH loop; not in --json",
        )
    )


def _time_solve_ivp(loop: Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    from scipy.integrate import solve_ivp

    out: dict[str, np.ndarray] = {}

    def step(k, x, u):
        return solve_ivp(lambda t, y: loop.derivative(y, u), (k * DT, (k + 1) * DT), x, method="RK45", rtol=1e-8).y[
            :, -1
        ]

    def zoh():
        out["r"] = loop.zoh(step)

    def continuous():
        out["c"] = solve_ivp(
            loop.closed_loop, (0.0, loop.grid[-1]), loop.x0, method="RK45", rtol=1e-8, t_eval=loop.grid
        ).y.T

    t = median_time(zoh, s.slow_repeats, "solve_ivp (ZOH)", log)
    rep.rows.append(Timing("solve_ivp", t, s.slow_repeats, loop.deviation(out["r"])))
    t = median_time(continuous, s.slow_repeats, "solve_ivp (continuous)", log)
    rep.extra.append(
        Timing("solve_ivp, continuous u", t, s.slow_repeats, loop.deviation(out["c"]), "not a ZOH loop; not in --json")
    )


def _time_numpy(loop: Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    from ..sim import simulate

    out = {}

    def run():
        out["r"] = simulate(loop.ctrl, loop.x0, params=loop.plant, t_final=loop.n * DT, dt=DT, backend="numpy")

    t = median_time(run, s.slow_repeats, "numpy", log)
    rep.rows.append(Timing("numpy", t, s.slow_repeats, loop.deviation(out["r"].x)))


def _time_compiled(loop: Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    t = median_time(loop.simulate_compiled, s.compiled_repeats)
    log(f"compiled: {s.compiled_repeats} runs")
    rep.rows.append(Timing("compiled", t, s.compiled_repeats, 0.0))


def realistic():
    """The realism of the ``compiled-realistic`` row."""
    from ..realism import Realism

    return Realism(
        tau_u=0.005, delay=0.002, noise_std=(1e-4, 0.0, 1e-4, 0.0, 1e-4, 0.0), velocity="diff", velocity_cutoff=100.0
    )


def _time_realistic(loop: Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """Every effect on (friction, lag, delay, noise, differenced velocities) against the ideal
    compiled run: single runs alternating, 10 groups of ``compiled_repeats / 5`` pairs
    (:func:`paired_times`), the realistic run recording what the ideal run records (the state, the
    force, the command: the printed ratio); then the same with its measured states recorded as well."""
    from .. import engine

    plant = loop.plant.replace(**REALISTIC_FRICTION)
    real = realistic()

    def run_real(measured: bool = False):
        args = (loop.ctrl, loop.x0, plant, loop.n, DT, 1, loop.zeros, None, None, real, 1)
        return engine.simulate_one(*args, measured=measured)[0]

    # compile / load, and the trajectory of the deviation column; the timed runs drop their result
    # at once, as the ideal row's do (holding it while the next run allocates made the allocator
    # hand out fresh pages: 100-200 page faults per run, about 10 ns per step)
    xs_real = run_real()
    per = max(1, s.compiled_repeats // 5)
    pairs = paired_times(run_real, loop.simulate_compiled, 10, per, lambda m: log(f"compiled-realistic: {m}"))
    rep.rows.append(Timing(REALISTIC_ROW, pairs.median("a"), 10 * per, loop.deviation(xs_real)))
    rep.realistic = pairs
    rep.realistic_measured = paired_times(
        lambda: run_real(True),
        loop.simulate_compiled,
        10,
        per,
        lambda m: log(f"compiled-realistic, measured states too: {m}"),
    )


def _time_batch(loop: Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """The lock-step lanes (the default) and one run at a time, alternating, on the same runs."""
    from ..sim.batch import simulate_batch

    out = {}
    args = {"t_final": loop.n * DT, "dt": DT, "n_runs": s.n_batch}

    def lanes():
        out["r"] = simulate_batch(loop.ctrl, loop.x0, **args)

    def one():
        out["r1"] = simulate_batch(loop.ctrl, loop.x0, lanes=1, **args)

    simulate_batch(loop.ctrl, loop.x0, t_final=loop.n * DT, dt=DT, n_runs=2, lanes=1)  # compile / load
    t_lanes, t_one = [], []
    for i in range(s.repeats):
        t_lanes.append(median_time(lanes, 1, f"compiled-batch (N={s.n_batch}) {i + 1}/{s.repeats}", log))
        t_one.append(median_time(one, 1, f"compiled-batch, lanes=1 (N={s.n_batch}) {i + 1}/{s.repeats}", log))
    rep.rows.append(
        Timing(
            "compiled-batch",
            statistics.median(t_lanes) / s.n_batch,
            s.repeats,
            loop.final_deviation(out["r"].x_final),
        )
    )
    rep.extra.append(
        Timing(
            LANES_ONE,
            statistics.median(t_one) / s.n_batch,
            s.repeats,
            loop.final_deviation(out["r1"].x_final),
            "one run at a time, not SIMD; not in --json",
        )
    )


TIMERS = {
    "python-control": _time_python_control,
    "solve_ivp": _time_solve_ivp,
    "numpy": _time_numpy,
    "compiled": _time_compiled,
    REALISTIC_ROW: _time_realistic,
    "compiled-batch": _time_batch,
    "compiled-user-law": time_user_law,
    "compiled-batch-user-law": time_user_law_batch,
}


def law_costs(loop: Loop, calls: int) -> list[LawCost]:
    """Each controller's cost per evaluation, on states along the DB-SMC trajectory."""
    import dipc

    from .. import engine

    states = np.ascontiguousarray(loop.xs_ref[:: max(1, loop.n // 1000)])
    out = []
    for name, c in (("dbsmc", loop.ctrl), ("lqr", dipc.LQR()), ("smc", dipc.SMC()), ("none", dipc.NoControl())):
        compiled = min(engine.law_cost(c, states, calls) for _ in range(3))
        m = min(len(states), 2000)
        t0 = time.perf_counter()
        for i in range(m):
            c(0.0, states[i])
        out.append(LawCost(name, compiled, (time.perf_counter() - t0) / m))
    return out
