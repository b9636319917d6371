"""A tuning problem (search space + cost + scenario set + run settings) and its evaluation:
a whole population of candidates is one run set (:func:`population_runset`, candidates x
scenarios), run as one :func:`dipc.simulate_batch` call on this machine, or cut into chunks
on a Dask cluster (``client``, :func:`dipc.sweeps.execute`) with the same numbers."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..sweeps.output import col
from ..sweeps.runner import execute
from ..sweeps.runset import DIST_NAMES, RunSet
from ..tables import metric_names
from .costs import Cost
from .scenarios import ScenarioSet
from .space import SearchSpace

__all__ = ["Problem", "Evaluation", "evaluate", "population_runset"]


@dataclass(frozen=True)
class Problem:
    """What one tuning run optimises: ``space`` (which controller, which parameters, the bounds),
    ``cost``, ``scenarios`` and the run settings shared by every scenario."""

    space: SearchSpace
    cost: Cost
    scenarios: ScenarioSet
    dt: float = 1e-3
    substeps: int = 1
    u_max: float | None = None
    track_limit: float | None = None

    def describe(self) -> dict[str, Any]:
        """Everything that defines the problem, for the record and for the resume check."""
        return {
            "controller": self.space.controller,
            "base": {k: v for k, v in self.space.base.params_dict().items() if k not in ("K", "S")},
            "bounds": {p.name: [p.low, p.high, "log" if p.log else "linear"] for p in self.space.params},
            "cost": self.cost.name,
            "weights": self.cost.weights(),
            "scenarios": len(self.scenarios),
            "scenario_seed": self.scenarios.seed,
            "t_final": self.scenarios.t_final,
            "dt": self.dt,
            "substeps": self.substeps,
            "u_max": self.u_max,
            "track_limit": self.track_limit,
        }


@dataclass(frozen=True)
class Evaluation:
    """Costs of ``P`` candidates: ``cost (P,)``, ``rejected (P,)``, ``failed (P,)`` (failed
    scenarios; -1 when rejected), ``per_run (P, S)`` (NaN rows for rejected candidates) and
    ``failed_runs (P, S)`` (True where a scenario's run failed)."""

    cost: np.ndarray
    rejected: np.ndarray
    failed: np.ndarray
    per_run: np.ndarray
    failed_runs: np.ndarray


def population_runset(problem: Problem, controllers: Sequence) -> RunSet:
    """The runs of ``controllers`` over the scenario set, candidate-major: run ``i S + s`` is
    controller ``i`` on scenario ``s`` (its initial state, plant, disturbance, realism and seed)."""
    sc = problem.scenarios
    S, A = len(sc), len(controllers)
    scen = np.tile(np.arange(S), A)
    dist = np.array([[getattr(d, n) for n in DIST_NAMES] for d in sc.disturbances], dtype=np.float64)
    return RunSet(
        controllers=tuple(controllers),
        names=tuple(f"candidate{i}" for i in range(A)),
        ctrl=np.repeat(np.arange(A), S),
        x0=sc.x0s[scen],
        plants=tuple(sc.params),
        plant=scen,
        t_final=sc.t_final,
        dt=problem.dt,
        substeps=problem.substeps,
        u_max=problem.u_max,
        track_limit=problem.track_limit,
        disturbance=dist[scen],
        seeds=np.asarray(sc.seeds)[scen],
        realisms=tuple(sc.realisms),
        realism=scen,
    )


@renamed_keywords(client="scheduler")
def evaluate(
    problem: Problem,
    candidates: Sequence[Mapping[str, float]],
    *,
    progress: bool = False,
    scheduler: Any = None,
    chunk_size: int | None = None,
) -> Evaluation:
    """Cost of every candidate (parameter dicts): the admissible ones over the whole scenario set,
    the rejected ones (:meth:`SearchSpace.violation`) without simulation.

    Without ``scheduler`` the admissible candidates' runs are one batch call on this machine; with
    a ``distributed.Client`` (or a scheduler the sweeps take, :func:`dipc.sweeps.runner.execute`)
    they are cut into chunks of ``chunk_size`` runs (default: one candidate's scenario set) run on
    its workers and gathered, with the same numbers.  ``client=`` is the deprecated name of
    ``scheduler=`` (one release)."""
    sc = problem.scenarios
    S, P = len(sc), len(candidates)
    cost = np.empty(P)
    rejected = np.zeros(P, dtype=bool)
    failed = np.full(P, -1, dtype=np.int64)
    per_run = np.full((P, S), np.nan)
    failed_runs = np.zeros((P, S), dtype=bool)
    admitted: list[int] = []
    ctrls = []
    for i, values in enumerate(candidates):
        v, ctrl = problem.space.violation(values)
        if ctrl is None:
            rejected[i] = True
            cost[i] = problem.cost.rejected(v)
        else:
            admitted.append(i)
            ctrls.append(ctrl)
    if admitted:
        rs = population_runset(problem, ctrls)
        chunk = len(rs) if scheduler is None else (chunk_size or S)
        res = execute(rs, chunk_size=chunk, scheduler=scheduler, progress=progress, desc="evaluate")
        code = col(res, "code").astype(np.int64)
        metrics = {m: col(res, m) for m in metric_names()}
        A = len(admitted)
        j = problem.cost.per_run(code, col(res, "t_fail"), metrics, sc.t_final).reshape(A, S)
        idx = np.array(admitted)
        per_run[idx] = j
        cost[idx] = j.mean(axis=1)
        failed_runs[idx] = code.reshape(A, S) != 0
        failed[idx] = failed_runs[idx].sum(axis=1)
    return Evaluation(cost=cost, rejected=rejected, failed=failed, per_run=per_run, failed_runs=failed_runs)
