"""Monte Carlo: the fraction of uncertain plants (and initial states) each controller holds.

Draws (``numpy.random.default_rng(seed)``, one row of draws per run, the same rows for every
controller; every controller keeps its nominal design model):

=======================  ==============================================================================
option                   distribution
=======================  ==============================================================================
``mass=r``               ``m_c, m_p1, m_p2`` each times an independent ``U(1 - r, 1 + r)``
``length=r``             ``L1, L2`` each times ``U(1 - r, 1 + r)`` (the centre-of-mass distances
                         ``r1, r2`` with them: the links stay uniform)
``inertia=r``            ``J1, J2`` each times ``U(1 - r, 1 + r)``
``friction=(a, b)``      viscous ``b0, b1, b2`` each ``U(a, b)`` [N s/m, N m s/rad]
``x0_spread=s``          ``phi1, phi2`` each plus ``U(-s, s)`` rad around the base initial state
``lag=(a, b)``           actuator lag ``tau_u ~ U(a, b)`` s (:class:`dipc.Realism`)
``delay=(a, b)``         measurement delay ``U(a, b)`` s, rounded to whole control periods
``sensor_noise=(a, b)``  sensor noise std ``s ~ U(a, b)`` on ``x0, phi1, phi2`` and ``10 s`` on the
                         rates (the sensor noise itself seeded per case, the same for every controller)
=======================  ==============================================================================

The plant and state draws are taken in this fixed layout whatever the options (one row of 12
uniforms per case from ``default_rng(seed)``), the realism draws from ``default_rng([seed, 1])``
(3 per case), so a run's draws depend only on the seed and its index.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..deprecation import renamed_keywords
from ..params import DIPCParams
from ..tables import STATE_INDEX, paper_x0
from .output import REPORTED_METRICS, col, named_controllers, success_of
from .result import SweepResult
from .roa import realism_kw
from .runner import DEFAULT_CHUNK, execute
from .runset import RunSet
from .stats import wilson_interval
from .success import DEFAULT_SWEEP_T_FINAL, Success

__all__ = ["Uncertainty", "montecarlo_runset", "montecarlo", "MonteCarloResult"]

_DRAWN = ("m_c", "m_p1", "m_p2", "L1", "L2", "J1", "J2", "b0", "b1", "b2", "phi1", "phi2")


@dataclass(frozen=True)
class Uncertainty:
    """Relative half-widths of the uniform factors, the viscous-friction range and the angle spread."""

    mass: float = 0.0
    length: float = 0.0
    inertia: float = 0.0
    friction: tuple[float, float] | None = None
    x0_spread: float = 0.0
    lag: tuple[float, float] | None = None
    delay: tuple[float, float] | None = None
    sensor_noise: tuple[float, float] | None = None

    @property
    def has_realism(self) -> bool:
        return any(r is not None for r in (self.lag, self.delay, self.sensor_noise))

    def __post_init__(self) -> None:
        for name in ("mass", "length", "inertia"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 <= v < 1):
                raise ValueError(f"{name} must be in [0, 1), got {v!r}")
        if not (math.isfinite(self.x0_spread) and self.x0_spread >= 0):
            raise ValueError(f"x0_spread must be a non-negative number, got {self.x0_spread!r}")
        for name in ("friction", "lag", "delay", "sensor_noise"):
            r = getattr(self, name)
            if r is not None:
                a, b = r
                if not (math.isfinite(a) and math.isfinite(b) and 0 <= a <= b):
                    raise ValueError(f"{name} must be 0 <= A <= B, got {a!r},{b!r}")


def montecarlo_runset(
    controllers, *, n: int, uncertainty: Uncertainty, seed: int = 0, x0=None, params=None, realism=None, **settings
) -> tuple[RunSet, dict[str, np.ndarray]]:
    """The run set (controller-major) and the drawn values of each of the ``n`` cases."""
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    n = int(n)
    base = params or DIPCParams()
    x_base = paper_x0() if x0 is None else np.asarray(x0, dtype=np.float64).reshape(6)
    rng = np.random.default_rng(int(seed))
    u = rng.random((n, len(_DRAWN)))
    unc = uncertainty
    rel = {"m_c": unc.mass, "m_p1": unc.mass, "m_p2": unc.mass, "L1": unc.length, "L2": unc.length}
    rel |= {"J1": unc.inertia, "J2": unc.inertia}
    drawn: dict[str, np.ndarray] = {}
    for j, name in enumerate(_DRAWN[:7]):
        drawn[name] = getattr(base, name) * (1.0 + rel[name] * (2.0 * u[:, j] - 1.0))
    if unc.friction is not None:
        fa, fb = unc.friction
        for j, name in enumerate(("b0", "b1", "b2"), start=7):
            drawn[name] = fa + (fb - fa) * u[:, j]
    x0s = np.tile(x_base, (n, 1))
    for j, name in enumerate(("phi1", "phi2"), start=10):
        x0s[:, STATE_INDEX[name]] += unc.x0_spread * (2.0 * u[:, j] - 1.0)
        drawn[name] = x0s[:, STATE_INDEX[name]]
    plants = []
    for i in range(n):
        ch = {k: float(v[i]) for k, v in drawn.items() if k not in ("phi1", "phi2")}
        ch["r1"] = base.r1 * (ch["L1"] / base.L1)
        ch["r2"] = base.r2 * (ch["L2"] / base.L2)
        plants.append(base.replace(**ch))
    ctrls, names = named_controllers(controllers)
    k = len(ctrls)
    real = _realism_draws(unc, n, int(seed), float(settings.get("dt", 1e-3)), drawn)
    if real is None:
        realism_fields = realism_kw(realism, n, k, seed)
    else:
        if realism is not None:
            raise ValueError("montecarlo: give a shared realism or realism ranges, not both")
        from ..sim.batch import derive_seeds

        realism_fields = {
            "realisms": real,
            "realism": np.tile(np.arange(n, dtype=np.int64), k),
            "seeds": np.tile(derive_seeds(int(seed), n), k),
        }
    rs = RunSet(
        controllers=ctrls,
        names=names,
        ctrl=np.repeat(np.arange(k, dtype=np.int64), n),
        x0=np.tile(x0s, (k, 1)),
        plants=tuple(plants),
        plant=np.tile(np.arange(n, dtype=np.int64), k),
        **realism_fields,
        **settings,
    )
    return rs, drawn


def _realism_draws(unc: Uncertainty, n: int, seed: int, dt: float, drawn: dict) -> tuple | None:
    """Per-case :class:`dipc.Realism` from the realism ranges (None without any); adds the drawn values."""
    if not unc.has_realism:
        return None
    from ..realism import Realism

    u = np.random.default_rng([seed, 1]).random((n, 3))
    cols = {}
    for j, (name, r) in enumerate((("tau_u", unc.lag), ("delay", unc.delay), ("sensor_noise", unc.sensor_noise))):
        if r is not None:
            cols[name] = r[0] + (r[1] - r[0]) * u[:, j]
    if "delay" in cols:
        cols["delay"] = np.round(cols["delay"] / dt) * dt
    drawn.update(cols)
    out = []
    for i in range(n):
        kw = {}
        if "tau_u" in cols:
            kw["tau_u"] = float(cols["tau_u"][i])
        if "delay" in cols:
            kw["delay"] = float(cols["delay"][i])
        if "sensor_noise" in cols:
            s = float(cols["sensor_noise"][i])
            kw["noise_std"] = (s, 10 * s, s, 10 * s, s, 10 * s)
        out.append(Realism(**kw))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class MonteCarloResult(SweepResult):
    """Outcome of a Monte Carlo study of ``n`` cases per controller: ``results`` (one row per run,
    :meth:`column` typed), ``success`` ``(N,)``, :meth:`per_controller`, ``drawn`` (each case's
    draws), ``success_criterion`` (``criterion``: its deprecated name); :meth:`summary` the numbers
    of ``summary.json`` (``docs/run-results.md``)."""

    runset: RunSet
    drawn: dict[str, np.ndarray]
    results: np.ndarray
    success: np.ndarray  # (N,) bool
    success_criterion: Success
    n: int

    def summary(self) -> dict:
        """Per controller: successes, fraction, its 95 % Wilson interval, quantiles of the metrics."""
        out = {"criterion": self.success_criterion.to_dict(), "cases": self.n, "controllers": {}}
        for i, name in enumerate(self.runset.names):
            sl = self.per_controller(i)
            ok = self.success[sl]
            k = int(ok.sum())
            lo, hi = wilson_interval(k, self.n)
            stats = {}
            for m in REPORTED_METRICS:
                v = col(self.results[sl], m)[ok]
                v = v[np.isfinite(v)]
                stats[m] = (
                    {
                        "n": int(v.size),
                        "median": float(np.median(v)),
                        "q05": float(np.quantile(v, 0.05)),
                        "q95": float(np.quantile(v, 0.95)),
                    }
                    if v.size
                    else {"n": 0, "median": None, "q05": None, "q95": None}
                )
            out["controllers"][name] = {"successes": k, "fraction": k / self.n, "wilson95": [lo, hi], "metrics": stats}
        return out


@renamed_keywords(out="out_dir", show_progress="progress")
def montecarlo(
    controllers,
    *,
    n: int,
    uncertainty: Uncertainty,
    seed: int = 0,
    x0=None,
    params=None,
    success: Success | None = None,
    t_final: float = DEFAULT_SWEEP_T_FINAL,
    out_dir=None,
    scheduler=None,
    chunk_size: int = DEFAULT_CHUNK,
    progress: bool = False,
    **settings,
) -> MonteCarloResult:
    """Run the Monte Carlo study (see the module docstring); ``out_dir`` a :class:`SweepDir` to resume
    (``out=`` and ``show_progress=`` are deprecated names of ``out_dir=`` and ``progress=``)."""
    rs, drawn = montecarlo_runset(
        controllers, n=n, uncertainty=uncertainty, seed=seed, x0=x0, params=params, t_final=t_final, **settings
    )
    results = execute(
        rs, out_dir=out_dir, chunk_size=chunk_size, scheduler=scheduler, progress=progress, desc="montecarlo"
    )
    crit = success or Success()
    return MonteCarloResult(rs, drawn, results, success_of(results, crit), crit, int(n))
