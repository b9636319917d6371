"""The CMA-ES loop (``cma`` package) with its history and resume.

CMA-ES searches the unit cube of :class:`~dipc.tuning.space.SearchSpace` (``bounds = [0, 1]``,
cma's default ``BoundTransform``: every sampled point is inside the box), from the start
controller's values, with step size ``sigma0`` (a fraction of each parameter's range, or of its
decades on a log scale).  Evaluation 1 is the start itself; then each generation's population is
evaluated in one batch call (:func:`dipc.tuning.problem.evaluate`) until ``budget`` evaluations
(the last generation is cut to fit) or until cma's own stopping rules fire.

Resume: ``DIR/tune.json`` records the problem and the optimiser settings, ``DIR/history.csv``
every evaluation.  A run started with the same settings replays the history -- the optimiser is
asked for the same populations (seeded: cma's ``seed`` option is ``seed + 1``, since cma takes 0 as
"random") and told the recorded costs, checking that each asked point equals the recorded one --
then evaluates only what is missing.  So an interrupted run resumes where it stopped, a larger
``budget`` continues a finished one, and the same seed gives the same history.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from .files import read_history, read_json, write_history, write_json
from .problem import Problem, evaluate

__all__ = ["TuneResult", "tune", "optimiser_settings"]


@dataclass(frozen=True)
class TuneResult:
    """History rows (dicts: evaluation, generation, cost, best_cost, rejected, failed, params), the
    best row, how many evaluations this call ran (``new``), and why it stopped."""

    rows: list[dict[str, Any]]
    best: dict[str, Any]
    new: int
    stop: str


def optimiser_settings(seed: int, popsize: int | None, sigma0: float) -> dict[str, Any]:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**31 - 1:
        raise ValueError(f"seed must be an integer in [0, 2^31 - 1), got {seed!r}")
    if popsize is not None and (isinstance(popsize, bool) or not isinstance(popsize, (int, np.integer)) or popsize < 2):
        raise ValueError(f"popsize must be an integer >= 2, got {popsize!r}")
    if not (isinstance(sigma0, (int, float)) and math.isfinite(sigma0) and 0 < sigma0 <= 1):
        raise ValueError(f"sigma0 must be in (0, 1], got {sigma0!r}")
    return {"optimiser": "cma.CMAEvolutionStrategy", "seed": int(seed), "popsize": popsize, "sigma0": float(sigma0)}


def _check_settings(out: Path, settings: dict[str, Any]) -> None:
    path = out / "tune.json"
    if path.exists():
        old = read_json(path)
        if old != settings:
            diff = sorted(k for k in set(old) | set(settings) if old.get(k) != settings.get(k))
            raise ValueError(
                f"out_dir: {out} holds a tuning run with other settings ({', '.join(diff)}); use another out_dir"
            )


def _same(a: dict[str, float], b: dict[str, float]) -> bool:
    return all(math.isclose(a[k], b[k], rel_tol=1e-12, abs_tol=1e-300) for k in a)


@renamed_keywords(client="scheduler")
def tune(
    problem: Problem,
    budget: int,
    out_dir: str | Path,
    *,
    seed: int = 0,
    popsize: int | None = None,
    sigma0: float = 0.25,
    progress: bool = True,
    on_generation: Callable[[list[dict[str, Any]]], None] | None = None,
    scheduler: Any = None,
    chunk_size: int | None = None,
) -> TuneResult:
    """Tune ``problem`` with CMA-ES to ``budget`` evaluations, recording (and resuming) in ``out_dir``.

    ``scheduler`` (a ``distributed.Client``, or a scheduler the sweeps take) runs each population on
    its Dask workers in chunks of ``chunk_size`` runs (:func:`dipc.tuning.problem.evaluate`); the
    history is the same.  ``client=`` is the deprecated name of ``scheduler=`` (one release)."""
    import cma

    from ..progress import progress as bar_of

    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
        raise ValueError(f"budget must be a positive integer, got {budget!r}")
    opt = optimiser_settings(seed, popsize, sigma0)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out_dir: {out} is not a directory")
    settings = {"problem": problem.describe(), **opt}
    settings = _roundtrip(settings)
    _check_settings(out, settings)
    space = problem.space
    hist_path = out / "history.csv"
    try:
        old = read_history(hist_path, space.names) if hist_path.exists() else []
    except ValueError as exc:
        raise ValueError(f"out_dir: {exc}; use another out_dir") from None
    if len(old) > budget:
        raise ValueError(f"budget: {out} already holds {len(old)} evaluations, more than budget {budget}")
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "tune.json", settings)

    rows: list[dict[str, Any]] = []
    new = 0
    bar = bar_of(None, total=budget, desc=f"tune {space.controller}", enabled=progress)

    def record(gen: int, cands: list[dict[str, float]]) -> list[float]:
        """Costs of ``cands`` (generation ``gen``, cut to the budget): recorded ones replayed, the
        rest evaluated in one batch call."""
        nonlocal new
        cands = cands[: budget - len(rows)]
        known = max(0, min(len(cands), len(old) - len(rows)))
        fresh: list[dict[str, Any]] = []
        for i, c in enumerate(cands[:known]):
            r = old[len(rows) + i]
            if r["generation"] != gen or not _same(r["params"], c):
                raise ValueError(
                    f"out_dir: {hist_path} does not follow from these settings (row {r['evaluation']}); use another out_dir"
                )
            fresh.append({"cost": r["cost"], "rejected": r["rejected"], "failed": r["failed"]})
        todo = cands[known:]
        if todo:
            ev = evaluate(problem, todo, scheduler=scheduler, chunk_size=chunk_size)
            fresh += [
                {"cost": float(j), "rejected": bool(rj), "failed": int(f)}
                for j, rj, f in zip(ev.cost, ev.rejected, ev.failed)
            ]
            new += len(todo)
        for c, r in zip(cands, fresh):
            best = min(r["cost"], rows[-1]["best_cost"]) if rows else r["cost"]
            rows.append({"evaluation": len(rows) + 1, "generation": gen, **r, "best_cost": best, "params": dict(c)})
        bar.update(len(cands))
        bar.set_postfix(best=f"{rows[-1]['best_cost']:.4g}", refresh=False)
        if todo:
            write_history(hist_path, rows, space.names)
            if on_generation is not None:
                on_generation(rows)
        return [r["cost"] for r in fresh]

    stop = "budget"
    try:
        record(0, [space.start()])
        es = cma.CMAEvolutionStrategy(
            space.to_unit(space.start()).tolist(),
            opt["sigma0"],
            {"bounds": [0.0, 1.0], "seed": opt["seed"] + 1, "verbose": -9, **({"popsize": popsize} if popsize else {})},
        )
        gen = 0
        while len(rows) < budget:
            if es.stop():
                stop = "cma: " + ", ".join(f"{k}" for k in es.stop())
                break
            gen += 1
            Z = es.ask()
            cands = [space.from_unit(z) for z in Z]
            costs = record(gen, cands)
            if len(costs) < len(Z):
                break
            es.tell(Z, costs)
    finally:
        bar.close()
    best = min(rows, key=lambda r: (r["cost"], r["evaluation"]))
    return TuneResult(rows=rows, best=best, new=new, stop=stop)


def _roundtrip(data: dict[str, Any]) -> dict[str, Any]:
    """As the JSON file will read back (tuples -> lists, ...), for the resume comparison."""
    import json

    return json.loads(json.dumps(data, sort_keys=True))
