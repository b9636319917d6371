"""The studies of the paper's sections 4-6: their definitions and their runs.

Every number the reproduction reports comes from the runs built here (see
``docs/reproduction.md`` for the design and why each choice was made).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..analysis.metrics import metric_names, run_metrics
from ..analysis.summary import VELOCITY_BANDS
from ..controllers import DBSMC, LQR, SMC
from ..controllers.lqr import DEFAULT_Q, DEFAULT_R
from ..disturbances import DISTURBANCES, make_disturbance
from ..disturbances import describe as describe_disturbance
from ..params import DIPCParams
from ..sim import SimResult, simulate
from ..tables import DEFAULT_BANDS, PAPER_X0

__all__ = [
    "Config",
    "Run",
    "STUDIES",
    "CONTROLLER_LABELS",
    "make_controller",
    "plan",
    "run_all",
    "NOMINAL_X0",
    "SETTLING_BANDS",
    "VELOCITY_BANDS",
    "ic_case",
    "mass_case",
    "metrics_columns",
    "metrics_row",
]

#: The paper's initial state (section 4): :data:`dipc.tables.PAPER_X0`.
NOMINAL_X0: tuple[float, ...] = PAPER_X0
#: Settling bands of the position signals (docs/metrics.md defaults); those of the velocities,
#: used for the paper's velocity claims, are :data:`dipc.analysis.summary.VELOCITY_BANDS`.
SETTLING_BANDS: dict[str, float] = dict(DEFAULT_BANDS)

#: Controller labels of the reproduction and what they are.
CONTROLLER_LABELS: dict[str, str] = {
    "dbsmc": "DB-SMC, paper gains (sec. 4), boundary layer Delta = 5",
    "dbsmc-sign": "DB-SMC, eq. (25) as printed: pure sign() (Delta = 0)",
    "lqr": "LQR, Bryson-rule Q, R (docs/controllers.md)",
    "smc": "classical SMC (Ackermann surface, boundary layer)",
}

STUDIES: tuple[str, ...] = ("nominal", "mass", "ic", "disturbance", "lqr-weights")

#: LQR weightings of the Table 2 sensitivity: name -> (Q diagonal, R).
LQR_WEIGHTINGS: dict[str, tuple[tuple[float, ...], float]] = {
    "default": (DEFAULT_Q, DEFAULT_R),
    "R*10": (DEFAULT_Q, DEFAULT_R * 10.0),
    "R/10": (DEFAULT_Q, DEFAULT_R / 10.0),
    "Q_x0*25": ((DEFAULT_Q[0] * 25.0,) + tuple(DEFAULT_Q[1:]), DEFAULT_R),
}


def make_controller(label: str, model: DIPCParams | None = None, weighting: str = "default"):
    """The controller behind a label, designed on ``model`` (default: Table 1)."""
    model = DIPCParams() if model is None else model
    if label == "dbsmc":
        return DBSMC(model=model)
    if label == "dbsmc-sign":
        return DBSMC(model=model, Delta=0.0)
    if label == "lqr":
        q, r = LQR_WEIGHTINGS[weighting]
        return LQR(model=model, Q=q, R=r)
    if label == "smc":
        return SMC(model=model)
    raise ValueError(f"unknown controller label {label!r}; choose from {', '.join(CONTROLLER_LABELS)}")


@dataclass(frozen=True)
class Config:
    """Everything that defines a reproduction (``quick`` shrinks it for tests)."""

    quick: bool = False
    seed: int = 0
    dt: float = 1e-3
    t_sim: float = 30.0
    t_table: float = 20.0
    horizons: tuple[float, ...] = (5.0, 10.0, 20.0, 30.0)
    mass_factors: tuple[float, ...] = (0.5, 0.8, 1.2, 1.5)
    ic_phi1: tuple[float, ...] = (math.pi / 12, math.pi / 10, math.pi / 8)
    ic_phi2: tuple[float, ...] = (0.1, 0.15)
    disturbances: tuple[str, ...] = tuple(DISTURBANCES)
    weightings: tuple[str, ...] = tuple(LQR_WEIGHTINGS)
    comparison: tuple[str, ...] = ("dbsmc", "lqr", "smc")

    @classmethod
    def make(cls, quick: bool = False, seed: int = 0) -> Config:
        if not quick:
            return cls(quick=False, seed=seed)
        return cls(
            quick=True,
            seed=seed,
            t_sim=10.0,
            t_table=10.0,
            horizons=(5.0, 10.0),
            mass_factors=(0.5, 1.5),
            ic_phi1=(math.pi / 12, math.pi / 8),
            weightings=("default", "R*10"),
        )

    def describe(self) -> dict[str, Any]:
        return {
            "quick": self.quick,
            "seed": self.seed,
            "dt": self.dt,
            "t_sim": self.t_sim,
            "t_table": self.t_table,
            "horizons": list(self.horizons),
            "mass_factors": list(self.mass_factors),
            "ic_phi1": list(self.ic_phi1),
            "ic_phi2": list(self.ic_phi2),
            "disturbances": {name: describe_disturbance(name) for name in self.disturbances},
            "lqr_weightings": list(self.weightings),
        }


@dataclass
class Run:
    """One simulated run of a study (``result`` filled by :func:`run_all`)."""

    study: str
    controller: str
    case: str
    x0: tuple[float, ...]
    plant: DIPCParams
    weighting: str = "default"
    disturbance: str | None = None
    info: dict[str, Any] = field(default_factory=dict)
    result: SimResult | None = None
    metrics: dict[str, Any] | None = None

    @property
    def key(self) -> tuple[str, str, str]:
        return (self.study, self.controller, self.case)


_PI_NAMES = {12: "pi/12", 10: "pi/10", 8: "pi/8"}


def angle_name(v: float) -> str:
    for k, name in _PI_NAMES.items():
        if abs(v - math.pi / k) < 1e-12:
            return name
    return f"{v:.4g}"


def ic_case(phi1: float, phi2: float) -> str:
    return f"phi1={angle_name(phi1)} phi2={phi2:g}"


def mass_case(which: str, factor: float) -> str:
    return f"{which}*{factor:g}"


def _scaled_plant(which: str, factor: float) -> DIPCParams:
    p = DIPCParams()
    names = ("m_c", "m_p1", "m_p2") if which == "all" else (which,)
    return p.replace(**{n: getattr(p, n) * factor for n in names})


def plan(cfg: Config) -> list[Run]:
    """All runs of the reproduction, in a fixed order."""
    nominal = DIPCParams()
    runs: list[Run] = []
    for c in ("dbsmc", "dbsmc-sign", "lqr", "smc"):
        runs.append(Run("nominal", c, "nominal", NOMINAL_X0, nominal))
    for c in cfg.comparison:
        runs.append(Run("mass", c, "nominal", NOMINAL_X0, nominal, info={"mass": "none", "factor": 1.0}))
        for which in ("m_c", "m_p1", "m_p2", "all"):
            for f in cfg.mass_factors:
                runs.append(
                    Run(
                        "mass",
                        c,
                        mass_case(which, f),
                        NOMINAL_X0,
                        _scaled_plant(which, f),
                        info={"mass": which, "factor": f},
                    )
                )
    for c in cfg.comparison:
        for p1 in cfg.ic_phi1:
            for p2 in cfg.ic_phi2:
                runs.append(
                    Run("ic", c, ic_case(p1, p2), (0.0, 0.0, p1, 0.0, p2, 0.0), nominal, info={"phi1": p1, "phi2": p2})
                )
    for c in cfg.comparison:
        runs.append(Run("disturbance", c, "none", NOMINAL_X0, nominal, info={"profile": "none"}))
        for name in cfg.disturbances:
            runs.append(Run("disturbance", c, name, NOMINAL_X0, nominal, disturbance=name, info={"profile": name}))
    for w in cfg.weightings:
        runs.append(Run("lqr-weights", "lqr", w, NOMINAL_X0, nominal, weighting=w))
    return runs


def execute(run: Run, cfg: Config) -> Run:
    """Simulate one run (the controller keeps its nominal design model) and measure it."""
    controller = make_controller(run.controller, DIPCParams(), run.weighting)
    d = None
    seed = None
    if run.disturbance is not None:
        seed = cfg.seed
        d = make_disturbance(run.disturbance, cfg.t_sim, cfg.dt, seed=seed)
    run.result = simulate(
        controller, np.array(run.x0), params=run.plant, t_final=cfg.t_sim, dt=cfg.dt, disturbance=d, seed=seed
    )
    run.metrics = run_metrics(run.result, SETTLING_BANDS, VELOCITY_BANDS)
    return run


def run_all(cfg: Config, progress: Callable | None = None) -> list[Run]:
    """Execute :func:`plan` (``progress(iterable, total=, desc=)`` wraps the loop if given)."""
    runs = plan(cfg)
    it = progress(runs, total=len(runs), desc="dipc reproduce: runs") if progress else runs
    for r in it:
        execute(r, cfg)
    return runs


def metrics_columns() -> list[str]:
    return ["study", "controller", "case", "status", "t_fail", "t_end"] + metric_names(
        tuple(SETTLING_BANDS), tuple(VELOCITY_BANDS)
    )


def metrics_row(run: Run) -> dict[str, Any]:
    """One row of ``metrics.csv`` (undefined values as ``None``)."""
    r = run.result
    row: dict[str, Any] = {
        "study": run.study,
        "controller": run.controller,
        "case": run.case,
        "status": r.status,
        "t_fail": r.t_fail,
        "t_end": float(r.t[-1]),
    }
    row.update(run.metrics)
    return row


def find(runs: list[Run], study: str, controller: str, case: str) -> Run:
    for r in runs:
        if r.key == (study, controller, case):
            return r
    raise KeyError((study, controller, case))
