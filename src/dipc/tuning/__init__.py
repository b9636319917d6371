"""Gain tuning on the batch engine (``dipc tune``, ``docs/tuning.md``).

* :mod:`.space`: what is tuned per controller, the bounds and the law's constraints;
* :mod:`.costs`: the named costs (ITAE / IAE / ISE + effort + failure penalty);
* :mod:`.scenarios`: the documented, seeded scenario set;
* :mod:`.problem`: a tuning problem and its evaluation (one population = one batch call);
* :mod:`.cmaes`: the CMA-ES loop with history and resume;
* :mod:`.report`: a tuning run's ``report.md`` and cost curve;
* :mod:`.files`: history.csv, best.toml, tune.json;
* :mod:`.compare`, :mod:`.compare_md`: the tuned-against-tuned comparison (``docs/tuned-vs-tuned.md``).
"""

from __future__ import annotations

from .cmaes import TuneResult, tune
from .costs import COSTS, Cost
from .problem import Evaluation, Problem, evaluate
from .scenarios import GROUPS, ScenarioSet, make_scenarios
from .space import SPACES, TUNABLE, Param, SearchSpace, make_space

__all__ = [
    "COSTS",
    "Cost",
    "Evaluation",
    "GROUPS",
    "Param",
    "Problem",
    "SPACES",
    "ScenarioSet",
    "SearchSpace",
    "TUNABLE",
    "TuneResult",
    "evaluate",
    "make_scenarios",
    "make_space",
    "tune",
]
