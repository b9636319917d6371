"""The data of ``dipc bench``: its settings, the rows it measures and the report that holds them
(the timings themselves: :mod:`dipc.bench.loops`, :mod:`dipc.bench.studies`)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "METHODS",
    "STUDIES",
    "SKIP_NAMES",
    "VECTOR_ENV_ROW",
    "REALISTIC_FRICTION",
    "REALISTIC_ROW",
    "USER_LAW_BASELINE",
    "USER_LAW_ROWS",
    "DT",
    "LANES_ONE",
    "Log",
    "steps_of",
    "BenchSettings",
    "Timing",
    "LawCost",
    "BenchReport",
    "LONG_RUN_T",
    "LONG_RUN_PIECES",
    "LongRun",
    "TuneTiming",
    "median_time",
    "run_times",
    "REALISTIC_TARGET",
    "Paired",
    "paired_times",
]

METHODS: tuple[str, ...] = (
    "python-control",
    "solve_ivp",
    "numpy",
    "compiled",
    "compiled-realistic",
    "compiled-batch",
    "compiled-user-law",
    "compiled-batch-user-law",
)
#: The built-in law the user-law rows are compared with, in the same run (their extra rows).
USER_LAW_BASELINE = "lqr"
#: The rows of the LQR law written as a user would (``examples/user_lqr.py``).
USER_LAW_ROWS = ("compiled-user-law", "compiled-batch-user-law")
#: The friction of the realistic row's plant (fields of DIPCParams).
REALISTIC_FRICTION = {"b0": 0.5, "b1": 0.002, "b2": 0.002, "cf0": 0.3, "cf1": 0.001, "cf2": 0.001}
REALISTIC_ROW = "compiled-realistic"
#: The realistic row's development target (issue 10, not printed by ``dipc bench``): at most this many
#: times the ideal step, by the ratio of the two sides' fastest runs (:meth:`Paired.fastest_ratio`,
#: ``docs/performance.md``).
REALISTIC_TARGET = 1.5
#: The control period of the benchmark [s] (1 kHz).
DT = 1e-3
LANES_ONE = "compiled-batch, lanes=1"
#: Memory per run of a summaries-only batch (final state, metrics, inputs) [bytes], an upper bound.
_BATCH_BYTES_PER_RUN = 1024

#: The study rows (timed after the methods, printed only; not in ``--json``), also names for ``skip``.
STUDIES: tuple[str, ...] = ("roa", "tune")
#: The Gymnasium vector env's row (:mod:`dipc.bench.vector_env`; in ``--json`` with keys of its own).
VECTOR_ENV_ROW = "vector-env"
#: What ``skip`` / ``dipc bench --skip`` may name.
SKIP_NAMES: tuple[str, ...] = (*METHODS, *STUDIES, VECTOR_ENV_ROW)

Log = Callable[[str], None]


def steps_of(t_final: float, dt: float = DT) -> int:
    """Control periods in ``t_final``; a ValueError naming ``t_final`` unless it is a whole number of
    ``dt`` and the trajectory fits :func:`dipc.config.check_run_size`."""
    from ..config import check_run_size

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
        from ..config import MAX_RUN_BYTES

        steps_of(self.t_final)
        if self.n_batch * _BATCH_BYTES_PER_RUN > MAX_RUN_BYTES:
            raise ValueError(
                f"n_batch: {self.n_batch} runs would hold {self.n_batch * _BATCH_BYTES_PER_RUN / 2**30:.3g} GiB of "
                f"summaries; the limit is {MAX_RUN_BYTES / 2**30:g} GiB (at most {MAX_RUN_BYTES // _BATCH_BYTES_PER_RUN} runs)"
            )
        unknown = sorted(set(self.skip) - set(SKIP_NAMES))
        if unknown:
            raise ValueError(f"skip: unknown method(s) {', '.join(unknown)}; choose from {', '.join(SKIP_NAMES)}")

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
    #: The realistic row's alternating runs with the ideal compiled run (:func:`paired_times`; its
    #: ratio: :meth:`Paired.fastest_ratio`).
    realistic: Paired | None = None
    #: The same with the realistic run's measured states recorded as well (printed under that ratio).
    realistic_measured: Paired | None = None
    numba_version: str = ""
    threads: int = 0
    long_run: LongRun | None = None
    tune: TuneTiming | None = None
    #: The vector-env row (a :class:`dipc.bench.vector_env.VectorEnvTiming`), or None.
    vector_env: Any = None

    def row(self, method: str) -> Timing | None:
        return next((r for r in self.rows + self.extra if r.method == method), None)

    def json_rows(self) -> list[dict[str, Any]]:
        rows = [r.json_row(self.n_steps) for r in self.rows]
        return rows + ([] if self.vector_env is None else self.vector_env.json_rows())

    def speedups(self, fast: str) -> list[tuple[str, float]]:
        """``(method, time of method / time of fast)`` for every other row of :data:`METHODS` (but the
        realistic row: :attr:`realistic`)."""
        f = self.row(fast)
        own = (fast, REALISTIC_ROW, *USER_LAW_ROWS)  # those have their own ratios
        others = [r for r in self.rows if r.method not in own]
        return [] if f is None else [(r.method, r.seconds / f.seconds) for r in others]

    def user_law_ratios(self) -> list[tuple[str, float]]:
        """``(row, time of the user's law / time of the built-in LQR in the same run)`` of the user-law rows."""
        out = []
        for row, extra in zip(
            USER_LAW_ROWS, (f"compiled ({USER_LAW_BASELINE})", f"compiled-batch ({USER_LAW_BASELINE})")
        ):
            a, b = self.row(row), self.row(extra)
            if a is not None and b is not None:
                out.append((row, a.seconds / b.seconds))
        return out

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


def run_times(fn: Callable[[], Any], repeats: int, label: str = "", log: Log | None = None) -> list[float]:
    """Wall times of ``repeats`` calls of ``fn`` [s]."""
    times = []
    for i in range(repeats):
        if log is not None:
            log(f"{label}: run {i + 1}/{repeats}")
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


@dataclass(frozen=True)
class Paired:
    """Run times [s] of two functions ``a`` and ``b`` timed as alternating pairs, in groups
    (:func:`paired_times`): ``a[g][j]`` and ``b[g][j]`` are the wall times of pair ``j`` of group
    ``g``, ``a_cpu`` and ``b_cpu`` the CPU times of the thread in the same runs."""

    a: list[list[float]]
    b: list[list[float]]
    a_cpu: list[list[float]]
    b_cpu: list[list[float]]

    def runs(self, side: str) -> list[float]:
        """Every run time of ``side`` (``"a"``, ``"b"``, ``"a_cpu"`` or ``"b_cpu"``), group after group."""
        return [t for g in getattr(self, side) for t in g]

    def fastest_ratio(self) -> float:
        """``min(a) / min(b)``: the ratio of the two sides' fastest runs (the realistic row's
        ratio, ``docs/performance.md``)."""
        return min(self.runs("a")) / min(self.runs("b"))

    def pair_ratios(self) -> list[float]:
        """``a / b`` of each pair, group after group."""
        return [x / y for x, y in zip(self.runs("a"), self.runs("b"), strict=True)]

    def median_ratio(self) -> float:
        """The median of :meth:`pair_ratios`."""
        return statistics.median(self.pair_ratios())

    def group_ratios(self) -> list[float]:
        """The median pair ratio of each group (their spread shows a busy machine)."""
        return [
            statistics.median(x / y for x, y in zip(ga, gb, strict=True)) for ga, gb in zip(self.a, self.b, strict=True)
        ]

    def median(self, side: str) -> float:
        """The median wall time of side ``"a"`` or ``"b"``."""
        return statistics.median(self.runs(side))


def paired_times(a: Callable[[], Any], b: Callable[[], Any], groups: int, per: int, log: Log | None = None) -> Paired:
    """Time ``a`` and ``b`` one run after the other, ``per`` pairs in each of ``groups`` groups, the
    order flipped from pair to pair (``a b``, ``b a``, ...): the two runs of a pair see the machine
    in the same state, and neither side always runs first."""
    out: dict[str, list[list[float]]] = {k: [] for k in ("a", "b", "a_cpu", "b_cpu")}
    fns = {"a": a, "b": b}
    m = 0
    for g in range(groups):
        if log is not None:
            log(f"group {g + 1}/{groups} of {per} pairs")
        for k in out.values():
            k.append([])
        for _ in range(per):
            for side in ("a", "b") if m % 2 == 0 else ("b", "a"):
                c0, t0 = time.thread_time(), time.perf_counter()
                fns[side]()
                t1, c1 = time.perf_counter(), time.thread_time()
                out[side][-1].append(t1 - t0)
                out[side + "_cpu"][-1].append(c1 - c0)
            m += 1
    return Paired(**out)


def median_time(fn: Callable[[], Any], repeats: int, label: str = "", log: Log | None = None) -> float:
    """Median wall time of ``repeats`` calls of ``fn`` [s]."""
    return statistics.median(run_times(fn, repeats, label, log))


@dataclass(frozen=True)
class TuneTiming:
    """A few CMA-ES generations of a tuning problem: ``evaluations`` (candidates, the start included)
    in ``generations`` generations over ``scenarios`` scenarios of ``t_final`` s took ``wall`` s."""

    controller: str
    cost: str
    scenarios: int
    t_final: float
    evaluations: int
    generations: int
    wall: float

    @property
    def per_evaluation(self) -> float:
        return self.wall / self.evaluations

    def projected(self, evaluations: int) -> float:
        """The time of ``evaluations`` at this rate [s]."""
        return self.per_evaluation * evaluations
