"""The benchmark behind ``dipc bench``: the same closed loop timed five ways, plus each controller's
cost per evaluation.  The command parses its options, calls :func:`run_bench` and prints the
:class:`BenchReport`; every loop and every timing lives here.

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
    sensor noise, differenced and low-pass filtered velocities, seed 1), alternating with the ideal
    compiled run; the ratio of the two medians is printed (target: at most 1.5).  Its deviation
    column is the realism's effect on the trajectory, not an error.
``compiled-batch``
    ``dipc.batch.simulate_batch`` of N copies (default 10^4), summaries only, on all cores, in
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
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .tables import STATE_INDEX, paper_x0

__all__ = [
    "METHODS",
    "DT",
    "BenchSettings",
    "Timing",
    "LawCost",
    "BenchReport",
    "run_bench",
    "median_time",
    "steps_of",
    "realistic",
    "REALISTIC_FRICTION",
    "REALISTIC_ROW",
    "LONG_RUN_T",
    "LONG_RUN_PIECES",
    "LongRun",
    "time_long_run",
]

METHODS: tuple[str, ...] = ("python-control", "solve_ivp", "numpy", "compiled", "compiled-realistic", "compiled-batch")
#: The friction of the realistic row's plant (fields of DIPCParams).
REALISTIC_FRICTION = {"b0": 0.5, "b1": 0.002, "b2": 0.002, "cf0": 0.3, "cf1": 0.001, "cf2": 0.001}
REALISTIC_ROW = "compiled-realistic"
#: The control period of the benchmark [s] (1 kHz).
DT = 1e-3
#: Columns of the angles, whose largest deviation from the ZOH reference each row reports.
_ANGLES = [STATE_INDEX["phi1"], STATE_INDEX["phi2"]]
LANES_ONE = "compiled-batch, lanes=1"
#: Memory per run of a summaries-only batch (final state, metrics, inputs) [bytes], an upper bound.
_BATCH_BYTES_PER_RUN = 1024

Log = Callable[[str], None]


def steps_of(t_final: float, dt: float = DT) -> int:
    """Control periods in ``t_final``; a ValueError naming ``t_final`` unless it is a whole number of
    ``dt`` and the trajectory fits :func:`dipc.config.check_run_size`."""
    from .config import check_run_size

    return int(check_run_size(t_final, dt, labels={"t_final": "t_final", "dt": "dt"}, given={"t_final"}).periods)


@dataclass(frozen=True)
class BenchSettings:
    """Sizes of one benchmark (:meth:`quick` for a smoke test whose numbers mean nothing)."""

    t_final: float = 10.0
    n_batch: int = 10_000
    repeats: int = 5
    slow_repeats: int = 3
    law_calls: int = 1_000_000
    skip: frozenset[str] = frozenset()
    quick: bool = False

    @classmethod
    def make_quick(cls, skip=frozenset()) -> BenchSettings:
        return cls(
            t_final=0.2, n_batch=64, repeats=2, slow_repeats=1, law_calls=10_000, skip=frozenset(skip), quick=True
        )

    def check(self) -> None:
        """ValueError naming the setting unless the sizes are usable (before any work)."""
        from .config import MAX_RUN_BYTES

        steps_of(self.t_final)
        if self.n_batch * _BATCH_BYTES_PER_RUN > MAX_RUN_BYTES:
            raise ValueError(
                f"n_batch: {self.n_batch} runs would hold {self.n_batch * _BATCH_BYTES_PER_RUN / 2**30:.3g} GiB of "
                f"summaries; the limit is {MAX_RUN_BYTES / 2**30:g} GiB (at most {MAX_RUN_BYTES // _BATCH_BYTES_PER_RUN} runs)"
            )
        unknown = sorted(set(self.skip) - set(METHODS))
        if unknown:
            raise ValueError(f"skip: unknown method(s) {', '.join(unknown)}; choose from {', '.join(METHODS)}")

    @property
    def n_steps(self) -> int:
        return steps_of(self.t_final)

    @property
    def compiled_repeats(self) -> int:
        """Single compiled runs take a few ms: 5 x max(5, repeats) of them for a stable median."""
        return max(self.repeats, 5) * 5


@dataclass(frozen=True)
class Timing:
    """One timed method: median seconds per trajectory, and its largest angle deviation [rad] from
    the compiled ZOH reference (for a batch: of the final states)."""

    method: str
    seconds: float
    repeats: int
    deviation: float
    note: str = ""

    def ns_per_step(self, n: int) -> float:
        return self.seconds / n * 1e9

    def traj_steps_per_s(self, n: int) -> float:
        return n / self.seconds

    def json_row(self, n: int) -> dict[str, Any]:
        return {
            "method": self.method,
            "median_s_per_trajectory": self.seconds,
            "ns_per_step": self.ns_per_step(n),
            "traj_steps_per_s": self.traj_steps_per_s(n),
        }


@dataclass(frozen=True)
class LawCost:
    """A controller's cost per evaluation [s]: compiled (one timed loop) and as a Python call."""

    controller: str
    compiled_s: float
    python_s: float


@dataclass
class BenchReport:
    """What :func:`run_bench` measured: the :data:`METHODS` rows (in ``--json``), extra rows
    (printed only), the methods skipped and why, and the controllers' costs."""

    settings: BenchSettings
    n_steps: int
    rows: list[Timing] = field(default_factory=list)
    extra: list[Timing] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)
    laws: list[LawCost] = field(default_factory=list)
    lanes: int = 0
    realistic_ratio: float | None = None
    numba_version: str = ""
    threads: int = 0
    long_run: LongRun | None = None

    def row(self, method: str) -> Timing | None:
        return next((r for r in self.rows + self.extra if r.method == method), None)

    def json_rows(self) -> list[dict[str, Any]]:
        return [r.json_row(self.n_steps) for r in self.rows]

    def speedups(self, fast: str) -> list[tuple[str, float]]:
        """``(method, time of method / time of fast)`` for every other row of :data:`METHODS` (but the
        realistic row: :attr:`realistic_ratio`)."""
        f = self.row(fast)
        others = [r for r in self.rows if r.method not in (fast, REALISTIC_ROW)]  # that one has its own ratio
        return [] if f is None else [(r.method, r.seconds / f.seconds) for r in others]

    def lanes_speedup(self) -> float | None:
        a, b = self.row("compiled-batch"), self.row(LANES_ONE)
        return None if a is None or b is None else b.seconds / a.seconds


#: Horizon of the long decaying run [s] and the number of pieces it is compared with.
LONG_RUN_T = 1e4
LONG_RUN_PIECES = 10


@dataclass(frozen=True)
class LongRun:
    """One compiled run of ``t_final`` against ``pieces`` runs of ``t_final / pieces`` [s each]."""

    t_final: float
    pieces: int
    long_s: float
    pieces_s: float

    @property
    def ratio(self) -> float:
        """Time of the long run / time of the pieces (1: no slow-down as the state decays)."""
        return self.long_s / self.pieces_s

    @property
    def ns_per_step(self) -> tuple[float, float]:
        n = steps_of(self.t_final)
        return self.long_s / n * 1e9, self.pieces_s / n * 1e9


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


def median_time(fn: Callable[[], Any], repeats: int, label: str = "", log: Log | None = None) -> float:
    """Median wall time of ``repeats`` calls of ``fn`` [s]."""
    times = []
    for i in range(repeats):
        if log is not None:
            log(f"{label}: run {i + 1}/{repeats}")
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


class _Loop:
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
        from . import engine

        return engine.simulate_one(self.ctrl, self.x0, self.plant, self.n, DT, 1, self.zeros, None, None)[0]

    def deviation(self, xs: np.ndarray) -> float:
        """Largest angle deviation of a trajectory from the reference."""
        return float(np.max(np.abs(xs - self.xs_ref)[:, _ANGLES]))

    def final_deviation(self, x_final: np.ndarray) -> float:
        return float(np.max(np.abs(x_final - self.xs_ref[-1])[:, _ANGLES]))

    def derivative(self, x, u) -> np.ndarray:
        from . import kernels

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


def _time_python_control(loop: _Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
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


def _time_solve_ivp(loop: _Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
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


def _time_numpy(loop: _Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    from .simulate import simulate

    out = {}

    def run():
        out["r"] = simulate(loop.ctrl, loop.x0, params=loop.plant, t_final=loop.n * DT, dt=DT, backend="numpy")

    t = median_time(run, s.slow_repeats, "numpy", log)
    rep.rows.append(Timing("numpy", t, s.slow_repeats, loop.deviation(out["r"].x)))


def _time_compiled(loop: _Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    t = median_time(loop.simulate_compiled, s.compiled_repeats)
    log(f"compiled: {s.compiled_repeats} runs")
    rep.rows.append(Timing("compiled", t, s.compiled_repeats, 0.0))


def realistic():
    """The realism of the ``compiled-realistic`` row."""
    from .realism import Realism

    return Realism(
        tau_u=0.005, delay=0.002, noise_std=(1e-4, 0.0, 1e-4, 0.0, 1e-4, 0.0), velocity="diff", velocity_cutoff=100.0
    )


def _time_realistic(loop: _Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """Every effect on (friction, lag, delay, noise, differenced velocities), alternating with the
    ideal compiled run (10 pairs of ``compiled_repeats / 5`` runs each)."""
    from . import engine

    plant = loop.plant.replace(**REALISTIC_FRICTION)
    real = realistic()
    out = {}

    def run_real():
        out["r"] = engine.simulate_one(loop.ctrl, loop.x0, plant, loop.n, DT, 1, loop.zeros, None, None, real, 1)

    run_real()  # compile / load
    per = max(1, s.compiled_repeats // 5)
    t_real, t_ideal = [], []
    for i in range(10):
        log(f"compiled-realistic: pair {i + 1}/10")
        t_real.append(median_time(run_real, per))
        t_ideal.append(median_time(loop.simulate_compiled, per))
    tr, ti = statistics.median(t_real), statistics.median(t_ideal)
    rep.rows.append(Timing(REALISTIC_ROW, tr, 10 * per, loop.deviation(out["r"][0])))
    rep.realistic_ratio = tr / ti


def _time_batch(loop: _Loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """The lock-step lanes (the default) and one run at a time, alternating, on the same runs."""
    from .batch import simulate_batch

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


_TIMERS = {
    "python-control": _time_python_control,
    "solve_ivp": _time_solve_ivp,
    "numpy": _time_numpy,
    "compiled": _time_compiled,
    REALISTIC_ROW: _time_realistic,
    "compiled-batch": _time_batch,
}


def law_costs(loop: _Loop, calls: int) -> list[LawCost]:
    """Each controller's cost per evaluation, on states along the DB-SMC trajectory."""
    import dipc

    from . import engine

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


def _time_roa(s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """``dipc roa``'s default grid (101 x 101 of phi1, phi2 in [-0.5, 0.5] rad) at the bench horizon,
    one controller at a time, through the sweep runner: target <= 5 s per controller on 2 cores."""
    import dipc

    from .sweeps import roa_grid

    shape = (11, 11) if s.quick else (101, 101)
    for name, c in (("dbsmc", dipc.DBSMC()), ("lqr", dipc.LQR()), ("smc", dipc.SMC())):
        log(f"roa {shape[0]}x{shape[1]} ({name})")
        t0 = time.perf_counter()
        roa_grid({name: c}, shape=shape, t_final=s.t_final)
        wall = time.perf_counter() - t0
        note = f"{wall:.2f} s for the grid; target <= 5 s on 2 cores; not in --json"
        rep.extra.append(Timing(f"roa {shape[0]}x{shape[1]} ({name})", wall / (shape[0] * shape[1]), 1, 0.0, note))


def run_bench(settings: BenchSettings, log: Log | None = None) -> BenchReport:
    """Time every method of :data:`METHODS` not in ``settings.skip``, then the controllers' costs.

    ``log(message)`` receives progress messages.  Raises ValueError (naming the setting) on bad
    settings, before any work.
    """
    log = log or (lambda _msg: None)
    settings.check()
    n = settings.n_steps
    log("importing and compiling (from the cache when it exists)")
    import numba

    from . import engine
    from .batch import simulate_batch

    loop = _Loop(n)
    simulate_batch(loop.ctrl, loop.x0, t_final=n * DT, dt=DT, n_runs=2)  # warm-up of the batch path
    rep = BenchReport(settings, n, lanes=engine.LANES, numba_version=numba.__version__, threads=numba.get_num_threads())
    for method in METHODS:
        if method not in settings.skip:
            _TIMERS[method](loop, settings, rep, log)
    if "compiled" not in settings.skip:
        rep.long_run = time_long_run(200.0 if settings.quick else LONG_RUN_T, LONG_RUN_PIECES, log)
    log("controller cost per evaluation")
    rep.laws = law_costs(loop, settings.law_calls)
    _time_roa(settings, rep, log)
    return rep
