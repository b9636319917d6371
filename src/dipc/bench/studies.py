"""The study rows of ``dipc bench`` (printed, not in ``--json``).

``roa``
    ``dipc roa``'s default grid (101 x 101 of phi1, phi2 in [-0.5, 0.5] rad) at the bench horizon,
    one controller at a time, through the sweep runner: the seconds per grid.
``tune``
    The real tuning problem of ``dipc tune --controller lqr --cost itae`` with its defaults (the
    50-scenario set of scenario seed 0, the LQR start, CMA-ES seed 0) at the bench horizon (10 s by
    default, the tuner's): :data:`TUNE_GENERATIONS` CMA-ES generations after the start, through
    :func:`dipc.tuning.tune` (history written to a temporary directory, as ``dipc tune`` does),
    after one evaluation of the same set over a short horizon (compile / load).  It reports the
    seconds per evaluation and their projection to :data:`TUNE_BUDGET` evaluations (the development
    target of issue 12, :data:`TUNE_TARGET_S`, not printed: 2000 evaluations over 50 scenarios in 2 minutes).
    The projection assumes the later generations cost what the first ones do (runs that fail end
    early, so a population that fails less costs more).  ``--quick``: 5 scenarios, one generation.
"""

from __future__ import annotations

import tempfile
import time

from .model import BenchReport, BenchSettings, Log, Timing, TuneTiming

__all__ = ["time_roa", "time_tune", "TUNE_BUDGET", "TUNE_TARGET_S", "TUNE_GENERATIONS", "TUNE_SCENARIOS"]

#: The tuning row's projection: ``TUNE_BUDGET`` evaluations over ``TUNE_SCENARIOS`` scenarios; the
#: development target (issue 12, not printed): in ``TUNE_TARGET_S``.
TUNE_BUDGET = 2000
TUNE_SCENARIOS = 50
TUNE_TARGET_S = 120.0
#: CMA-ES generations timed after the start (the LQR's default population is 9: 1 + 4 x 9 evaluations).
TUNE_GENERATIONS = 4


def time_roa(s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """The ``roa`` row (module docstring); an 11 x 11 grid with ``--quick``."""
    import dipc

    from ..sweeps import roa_grid

    shape = (11, 11) if s.quick else (101, 101)
    for name, c in (("dbsmc", dipc.DBSMC()), ("lqr", dipc.LQR()), ("smc", dipc.SMC())):
        log(f"roa {shape[0]}x{shape[1]} ({name})")
        t0 = time.perf_counter()
        roa_grid({name: c}, shape=shape, t_final=s.t_final)
        wall = time.perf_counter() - t0
        note = f"{wall:.2f} s for the grid; not in --json"
        rep.extra.append(Timing(f"roa {shape[0]}x{shape[1]} ({name})", wall / (shape[0] * shape[1]), 1, 0.0, note))


def _problem(scenarios: int, t_final: float):
    """``dipc tune --controller lqr --cost itae``'s problem with ``scenarios`` and ``t_final``."""
    import dipc

    from ..tuning import Cost, Problem, make_scenarios, make_space

    return Problem(make_space(dipc.LQR()), Cost("itae"), make_scenarios(scenarios, 0, t_final=t_final))


def time_tune(s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """The ``tune`` row (module docstring): sets ``rep.tune`` and adds its printed row."""
    from ..tuning import evaluate, tune

    scenarios, generations = (5, 1) if s.quick else (TUNE_SCENARIOS, TUNE_GENERATIONS)
    warm = _problem(scenarios, min(s.t_final, 0.05))
    evaluate(warm, [warm.space.start()])  # compile / load every lane the scenario set uses
    problem = _problem(scenarios, s.t_final)
    budget = 1 + generations * _default_popsize(problem)
    log(f"tune lqr itae: {budget} evaluations over {scenarios} scenarios")
    with tempfile.TemporaryDirectory(prefix="dipc-bench-tune-") as out:
        t0 = time.perf_counter()
        result = tune(problem, budget, out, seed=0, progress=False)
        wall = time.perf_counter() - t0
    gens = max(r["generation"] for r in result.rows)
    tt = TuneTiming("lqr", "itae", scenarios, s.t_final, len(result.rows), gens, wall)
    rep.tune = tt
    proj = tt.projected(TUNE_BUDGET)
    note = (
        f"{tt.per_evaluation * 1e3:.1f} ms per evaluation ({tt.evaluations} in {gens} generations, {wall:.2f} s); "
        f"{TUNE_BUDGET} evaluations in {proj:.1f} s; not in --json"
    )
    runs = tt.evaluations * scenarios
    rep.extra.append(Timing(f"tune lqr itae ({scenarios} scenarios)", wall / runs, tt.evaluations, 0.0, note))


def _default_popsize(problem) -> int:
    """cma's default population for the problem's search space (``4 + 3 ln n``), as ``dipc tune`` uses."""
    import cma

    space = problem.space
    return int(cma.CMAEvolutionStrategy(space.to_unit(space.start()).tolist(), 0.25, {"verbose": -9}).popsize)
