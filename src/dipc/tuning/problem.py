"""A tuning problem (search space + cost + scenario set + run settings) and its evaluation:
a whole population of candidates is one :func:`dipc.batch.simulate_batch` call."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..batch import simulate_batch, stack_controllers
from .costs import Cost
from .scenarios import ScenarioSet
from .space import SearchSpace

__all__ = ["Problem", "Evaluation", "evaluate"]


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


def evaluate(problem: Problem, candidates: Sequence[Mapping[str, float]], *, progress: bool = False) -> Evaluation:
    """Cost of every candidate (parameter dicts): the admissible ones over the whole scenario set
    in one batch call, the rejected ones (:meth:`SearchSpace.violation`) without simulation."""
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
        kinds, packed = stack_controllers(ctrls)
        A = len(admitted)
        res = simulate_batch(
            (np.repeat(kinds, S), np.repeat(packed, S, axis=0)),
            np.tile(sc.x0s, (A, 1)),
            params=list(sc.params) * A,
            t_final=sc.t_final,
            dt=problem.dt,
            substeps=problem.substeps,
            disturbance=list(sc.disturbances) * A,
            realism=list(sc.realisms) * A,
            u_max=problem.u_max,
            track_limit=problem.track_limit,
            seeds=np.tile(sc.seeds, A),
            progress=progress,
        )
        j = problem.cost.per_run(res.code, res.t_fail, res.metrics, sc.t_final).reshape(A, S)
        idx = np.array(admitted)
        per_run[idx] = j
        cost[idx] = j.mean(axis=1)
        failed_runs[idx] = res.code.reshape(A, S) != 0
        failed[idx] = failed_runs[idx].sum(axis=1)
    return Evaluation(cost=cost, rejected=rejected, failed=failed, per_run=per_run, failed_runs=failed_runs)
