"""The scored robustness benchmark, in the spirit of the dfki double-pendulum benchmark.

Every criterion sweeps one effect over 21 severities, from nominal (level 0) to severe; every
controller runs the same runs from the same base initial state (default the paper's) on the same
plant, and keeps its nominal design model.

=====================  ============================================================  ==========  ======
criterion              severity levels (21)                                          runs/level  kind
=====================  ============================================================  ==========  ======
``m_c`` ... ``J2``     ratio r = 10^(i/20) (1 to 10): the plant's parameter times    2           det.
                       r and times 1/r (a level succeeds when both runs do)
``force-noise``        white Gaussian force noise, std 0 to 100 N per 1-ms sample    10          stoch.
``saturation``         actuator limit u_max: none, then 40 N down to 2 N             1           det.
                       (geometric, 19 steps)
``perturbation``       three force pulses of height A U(0.5, 1) (random sign),       10          stoch.
                       width U(0.05, 0.1) s, one at a uniform time in each third of
                       [1 s, t_final / 2] (half the run is left to settle);
                       A from 0 to 500 N (:data:`PULSE_MAX`)
``initial-angle``      (phi1, phi2) = a (cos t, sin t), t ~ U(0, 2 pi), the rest     10          stoch.
                       of the state at 0; a from 0 to 0.8 rad
``friction-viscous``   unmodelled viscous friction k (20 N s/m on the cart,          1           det.
                       0.05 N m s/rad on each joint), k from 0 to 1
``friction-coulomb``   unmodelled Coulomb friction k (5 N on the cart, 0.01 N m      1           det.
                       on each joint), k from 0 to 1
``actuator-lag``       first-order lag of the force, tau_u from 0 to 0.1 s           1           det.
``measurement-noise``  Gaussian sensor noise, std s on x0, phi1, phi2 and 10 s       10          stoch.
                       on the rates (m, rad, m/s, rad/s), s from 0 to 0.04
``measurement-delay``  the controller sees the state of ``delay`` earlier,           1           det.
                       0 to 60 ms in whole control periods
=====================  ============================================================  ==========  ======

The friction and hardware criteria use the plant's friction fields and :class:`dipc.Realism`; the
controllers' design models stay friction-free and ideal.

Scores (as dfki): a deterministic criterion scores the fraction of its runs that succeed; a
stochastic one the fraction of its levels at which more than half of the 10 repetitions
succeed.  Overall: the mean over the criteria.  The critical severity of a criterion is the
severity of its first level that does not pass (every level below it passes); ``None`` when
every level passes.

Seeds: repetition ``r`` of level ``i`` of criterion number ``c`` uses
``SeedSequence([seed, c, i, r]).generate_state(1, uint64)[0]`` for every random draw of that run
(noise samples, pulse times and heights, the initial direction); the per-run CSV records it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..deprecation import renamed_keywords, warn_renamed
from ..params import DIPCParams
from ..tables import STATE_INDEX, paper_x0
from .output import named_controllers, success_of
from .result import SweepResult
from .runner import DEFAULT_CHUNK, execute
from .runset import DIST_NAMES, RunSet
from .success import DEFAULT_SWEEP_T_FINAL, Success

__all__ = [
    "CRITERIA",
    "QUICK_CRITERIA",
    "Criterion",
    "benchmark_runset",
    "benchmark",
    "benchmark_scores",
    "BenchmarkResult",
    "LEVELS",
]

LEVELS = 21
REPS = 10
#: Top of the perturbation criterion's pulse height [N].
PULSE_MAX = 500.0
MISMATCH = ("m_c", "m_p1", "m_p2", "L1", "L2", "J1", "J2")
FRICTION = ("friction-viscous", "friction-coulomb")
REALISM = ("actuator-lag", "measurement-noise", "measurement-delay")


@dataclass(frozen=True)
class Criterion:
    name: str
    unit: str
    levels: tuple[float, ...]
    reps: int
    stochastic: bool
    description: str


def _criteria(levels: int, reps: int) -> dict[str, Criterion]:
    i = np.arange(levels) / (levels - 1)
    out = {}
    for p in MISMATCH:
        out[p] = Criterion(p, f"plant {p} / model {p} (and its inverse)", tuple(10.0**i), 2, False, f"{p} mismatch")
    out["force-noise"] = Criterion(
        "force-noise", "force noise std [N]", tuple(100.0 * i), reps, True, "white force noise"
    )
    sat = [math.inf] + [40.0 * (2.0 / 40.0) ** (k / (levels - 2)) for k in range(levels - 1)]
    out["saturation"] = Criterion("saturation", "u_max [N] (first: none)", tuple(sat), 1, False, "actuator saturation")
    out["perturbation"] = Criterion(
        "perturbation", "pulse height A [N]", tuple(PULSE_MAX * i), reps, True, "3 force pulses"
    )
    out["initial-angle"] = Criterion(
        "initial-angle", "initial |(phi1, phi2)| [rad]", tuple(0.8 * i), reps, True, "initial angles"
    )
    out["friction-viscous"] = Criterion(
        "friction-viscous", "k (b0 = 20 k, b1 = b2 = 0.05 k)", tuple(i), 1, False, "viscous friction"
    )
    out["friction-coulomb"] = Criterion(
        "friction-coulomb", "k (cf0 = 5 k, cf1 = cf2 = 0.01 k)", tuple(i), 1, False, "Coulomb friction"
    )
    out["actuator-lag"] = Criterion("actuator-lag", "tau_u [s]", tuple(0.1 * i), 1, False, "actuator lag")
    out["measurement-noise"] = Criterion(
        "measurement-noise", "sensor noise std s", tuple(0.04 * i), reps, True, "sensor noise"
    )
    out["measurement-delay"] = Criterion(
        "measurement-delay", "delay [s]", tuple(0.06 * i), 1, False, "measurement delay"
    )
    return out


#: The criteria of the full benchmark (21 levels, 10 repetitions of the stochastic ones).
CRITERIA: dict[str, Criterion] = _criteria(LEVELS, REPS)
#: ``--quick``: 6 levels over the same ranges, 3 repetitions (for CI; not the benchmark's numbers).
QUICK_CRITERIA: dict[str, Criterion] = _criteria(6, 3)


def _seed(seed: int, c: int, i: int, r: int) -> np.uint64:
    return np.random.SeedSequence([int(seed), c, i, r]).generate_state(1, np.uint64)[0]


def _cases(crit: Criterion, c_index: int, seed: int, base: DIPCParams, x_base, t_final: float, dt: float):
    """Yield ``(level, rep, seed or None, plant, x0, u_max, noise_std, pulses (3, 3), realism or None)`` per run."""
    from ..realism import Realism

    zero_pulses = np.zeros((3, 3))
    for li, level in enumerate(crit.levels):
        for r in range(crit.reps):
            s = _seed(seed, c_index, li, r) if crit.stochastic else None
            plant, x0, u_max, noise, pulses, realism = base, x_base, math.inf, 0.0, zero_pulses, None
            if crit.name in MISMATCH:
                f = level if r == 0 else 1.0 / level
                ch = {crit.name: getattr(base, crit.name) * f}
                if crit.name in ("L1", "L2"):
                    rn = "r" + crit.name[1]
                    ch[rn] = getattr(base, rn) * f
                plant = base.replace(**ch)
            elif crit.name == "force-noise":
                noise = level
            elif crit.name == "saturation":
                u_max = level
            elif crit.name == "perturbation":
                rng = np.random.default_rng(s)
                span = (t_final / 2.0 - 1.0) / 3.0
                if span <= 0.1:
                    raise ValueError(
                        "t_final: the perturbation criterion needs t_final > 2.6 s (pulses in [1 s, t_final / 2])"
                    )
                t_on = 1.0 + span * (np.arange(3) + rng.random(3))
                width = 0.05 + 0.05 * rng.random(3)
                height = level * (0.5 + 0.5 * rng.random(3)) * rng.choice([-1.0, 1.0], 3)
                pulses = np.column_stack([t_on, width, height])
            elif crit.name == "initial-angle":
                th = 2.0 * math.pi * np.random.default_rng(s).random()
                x0 = np.zeros(6)
                x0[STATE_INDEX["phi1"]] = level * math.cos(th)
                x0[STATE_INDEX["phi2"]] = level * math.sin(th)
            elif crit.name == "friction-viscous":
                plant = base.replace(b0=20.0 * level, b1=0.05 * level, b2=0.05 * level)
            elif crit.name == "friction-coulomb":
                plant = base.replace(cf0=5.0 * level, cf1=0.01 * level, cf2=0.01 * level)
            elif crit.name == "actuator-lag":
                realism = Realism(tau_u=level)
            elif crit.name == "measurement-noise":
                realism = Realism(noise_std=(level, 10 * level, level, 10 * level, level, 10 * level))
            elif crit.name == "measurement-delay":
                realism = Realism(delay=round(level / dt) * dt)
            yield li, r, s, plant, x0, u_max, noise, pulses, realism


def benchmark_runset(
    controllers,
    *,
    criteria=None,
    seed: int = 0,
    x0=None,
    params=None,
    t_final: float = DEFAULT_SWEEP_T_FINAL,
    u_max: float | None = None,
    base_realism=None,
    **settings,
) -> tuple[RunSet, dict]:
    """The run set (controller-major) and the per-case table (criterion, level, rep, seed, ...).

    ``u_max`` (optional) limits the force of every run; the saturation criterion's levels then
    apply below it (``min(u_max, level)``).  ``base_realism`` (a :class:`dipc.Realism`) applies to
    every run but those of the hardware criteria, which set their own."""
    crits = dict(criteria or CRITERIA)
    base = params or DIPCParams()
    x_base = paper_x0() if x0 is None else np.asarray(x0, dtype=np.float64).reshape(6)
    table = {k: [] for k in ("criterion", "level", "severity", "rep", "seed")}
    plants, x0s, umax, dist, pulses, realisms = [], [], [], [], [], []
    dt = float(settings.get("dt", 1e-3))
    names_all = list(CRITERIA)
    for cname, crit in crits.items():
        c_index = names_all.index(cname) if cname in names_all else len(names_all)
        for li, r, s, plant, x, u, noise, pl, rl in _cases(crit, c_index, seed, base, x_base, t_final, dt):
            table["criterion"].append(cname)
            table["level"].append(li)
            table["severity"].append(crit.levels[li])
            table["rep"].append(r)
            table["seed"].append(None if s is None else int(s))
            plants.append(plant)
            x0s.append(x)
            umax.append(u)
            d = np.zeros(len(DIST_NAMES))
            d[DIST_NAMES.index("noise_std")] = noise
            dist.append(d)
            pulses.append(pl)
            realisms.append(rl)
    n = len(plants)
    real_kw = {}
    if any(r is not None for r in realisms) or base_realism is not None:
        from ..realism import Realism

        ideal = base_realism or Realism()
        objs = [ideal if r is None else r for r in realisms]
        real_kw = {
            "realisms": tuple(objs),
            "realism": np.tile(np.arange(n, dtype=np.int64), len(named_controllers(controllers)[0])),
        }
    ctrls, names = named_controllers(controllers)
    k = len(ctrls)
    umax_a = np.array(umax) if u_max is None else np.minimum(np.array(umax), float(u_max))
    seeds = np.array([0 if s is None else s for s in table["seed"]], dtype=np.uint64)
    rs = RunSet(
        controllers=ctrls,
        names=names,
        ctrl=np.repeat(np.arange(k, dtype=np.int64), n),
        x0=np.tile(np.array(x0s), (k, 1)),
        plants=tuple(plants),
        plant=np.tile(np.arange(n, dtype=np.int64), k),
        t_final=t_final,
        u_max=np.tile(np.where(np.isinf(umax_a), 1e12, umax_a), k),
        disturbance=np.tile(np.array(dist), (k, 1)),
        pulses=np.tile(np.array(pulses), (k, 1, 1)),
        seeds=np.tile(seeds, k),
        **real_kw,
        **settings,
    )
    return rs, table


@dataclass(frozen=True, eq=False)
class BenchmarkResult(SweepResult):
    """Outcome of the benchmark: ``results`` (one row per run, :meth:`column` typed), ``success``
    ``(N,)``, :meth:`per_controller`, ``table`` (each case's criterion, level, severity, seed),
    ``criteria`` (the :class:`Criterion` of each robustness criterion run) and
    ``success_criterion`` (the :class:`Success` that judged the runs; ``criterion``: its
    deprecated name); :meth:`summary` the scores (``docs/run-results.md``)."""

    runset: RunSet
    table: dict
    criteria: dict
    results: np.ndarray
    success: np.ndarray
    success_criterion: Success

    @property
    def cases(self) -> int:
        return len(self.table["criterion"])

    def summary(self) -> dict:
        """The scores per controller (:func:`benchmark_scores`), what ``scores.json`` holds."""
        return benchmark_scores(self)

    def scores(self) -> dict:
        """Deprecated name of :meth:`summary` (one release, with a ``DeprecationWarning``)."""
        warn_renamed("BenchmarkResult.scores()", ".summary()")
        return self.summary()


def benchmark_scores(res: BenchmarkResult) -> dict:
    """Per controller: per criterion the score, the pass flag and success fraction of each level,
    the critical severity; and the overall score (mean over the criteria)."""
    n = res.cases
    crit_col = np.array(res.table["criterion"])
    level_col = np.array(res.table["level"])
    out = {}
    for i, name in enumerate(res.runset.names):
        ok = res.success[i * n : (i + 1) * n]
        per = {}
        for cname, crit in res.criteria.items():
            m = crit_col == cname
            frac = [float(ok[m & (level_col == li)].mean()) for li in range(len(crit.levels))]
            if crit.stochastic:
                passed = [f > 0.5 for f in frac]
                score = float(np.mean(passed))
            else:
                passed = [f == 1.0 for f in frac]
                score = float(ok[m].mean())
            first_fail = next((li for li, p in enumerate(passed) if not p), None)
            per[cname] = {
                "score": score,
                "fraction": frac,
                "passed": passed,
                "critical": None if first_fail is None else float(crit.levels[first_fail]),
            }
        overall = float(np.mean([c["score"] for c in per.values()]))
        out[name] = {"overall": overall, "criteria": per}
    return out


@renamed_keywords(out="out_dir", show_progress="progress")
def benchmark(
    controllers,
    *,
    quick: bool = False,
    criteria=None,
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
) -> BenchmarkResult:
    """Run the benchmark (``criteria``: names, default all of :data:`CRITERIA` or :data:`QUICK_CRITERIA`);
    ``out_dir`` a :class:`~dipc.sweeps.runner.SweepDir` to resume (``out=`` and ``show_progress=``
    are deprecated names of ``out_dir=`` and ``progress=``)."""
    pool = QUICK_CRITERIA if quick else CRITERIA
    names = list(pool) if criteria is None else list(criteria)
    for c in names:
        if c not in pool:
            raise ValueError(f"criteria: unknown criterion {c!r}; choose from {', '.join(pool)}")
    crits = {c: pool[c] for c in names}
    rs, table = benchmark_runset(
        controllers, criteria=crits, seed=seed, x0=x0, params=params, t_final=t_final, **settings
    )
    results = execute(
        rs, out_dir=out_dir, chunk_size=chunk_size, scheduler=scheduler, progress=progress, desc="benchmark"
    )
    crit = success or Success()
    return BenchmarkResult(rs, table, crits, results, success_of(results, crit), crit)
