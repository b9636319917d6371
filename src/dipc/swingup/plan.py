"""Plan a swing-up: the minimum-time (or minimum-effort) trajectory within the limits, searched
over the ways the links can swing, checked in open loop, resampled at the control period."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..params import DIPCParams
from ..tasks import HANGING_X0
from .collocation import Collocation, Solution, casadi_dynamics

__all__ = [
    "SwingUpPlan",
    "NoSwingUp",
    "plan_swingup",
    "nearest_limits",
    "homotopy_guesses",
    "resample",
    "open_loop_check",
]

#: The guesses of each homotopy class: initial duration [s] and the first cart excursion (a
#: fraction of the track, its sign the direction the cart moves first).
GUESSES = ((1.0, 0.5), (1.0, -0.5), (2.0, 0.5), (2.0, -0.5))


class NoSwingUp(ValueError):
    """No swing-up was found within the limits (the message says the solver's status)."""


@dataclass(frozen=True)
class SwingUpPlan:
    """The best plan (:class:`Solution` ``best``), every solve (``candidates``), the limits, and the
    plan at the control period ``dt``: ``t`` (M,), ``x`` (M, 6), ``u`` (M,)."""

    best: Solution
    candidates: tuple
    u_max: float
    track_limit: float
    du_max: float | None
    objective: str
    dt: float
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    solve_wall_s: float = 0.0

    @property
    def duration(self) -> float:
        """The plan's length [s]: the optimal time of a minimum-time plan."""
        return float(self.best.T)

    def summary(self) -> dict:
        """The numbers of ``summary.json``: the time, the solver's status and wall time, the limits, every solve."""
        return {
            "duration": self.duration,
            "solver_status": self.best.status,
            "solve_wall_s": self.solve_wall_s,
            "u_max": self.u_max,
            "track_limit": self.track_limit,
            "du_max": self.du_max,
            "objective": self.objective,
            "max_defect": self.best.defect,
            "homotopy_classes": [
                {"class": c.label, "time": c.T, "status": c.status, "converged": c.converged, "wall_s": c.wall_s}
                for c in self.candidates
            ],
        }


def homotopy_guesses(start, N: int, track: float):
    """``(label, goal, T0, x guess (2N+1, 6))`` for each way to swing up: each link turning towards
    ``+`` or ``-`` (ending at ``0`` or ``2 pi`` from ``pi``), each with the guesses of :data:`GUESSES`.
    From a start that is its own mirror image (both links hanging at rest, the cart at 0) the classes
    where the first link turns ``+`` are the mirror images of those where it turns ``-`` (the same
    time), and only the latter are solved."""
    s = np.linspace(0.0, 1.0, 2 * N + 1)
    smooth = 3 * s**2 - 2 * s**3
    for d1 in (-1,) if mirror_symmetric(start) else (-1, 1):
        for d2 in (-1, 1):
            goal = np.zeros(6)
            goal[2] = _up(start[2], d1)
            goal[4] = _up(start[4], d2)
            for T0, a in GUESSES:
                x = np.zeros((2 * N + 1, 6))
                for i in (0, 2, 4):
                    x[:, i] = start[i] + (goal[i] - start[i]) * smooth
                x[:, 0] += a * track * np.sin(2 * math.pi * s)
                label = f"phi1 {'+' if d1 > 0 else '-'} phi2 {'+' if d2 > 0 else '-'}"
                yield label, goal, T0, x


def mirror_symmetric(start) -> bool:
    """Whether ``start`` is its own mirror image ``x -> -x`` (angles modulo 2 pi)."""
    s = np.asarray(start, dtype=np.float64)
    hang = [
        abs(math.remainder(a - math.pi, 2 * math.pi)) < 1e-12 or abs(math.remainder(a, 2 * math.pi)) < 1e-12
        for a in s[[2, 4]]
    ]
    return bool(s[0] == 0 and s[1] == 0 and s[3] == 0 and s[5] == 0 and all(hang))


def _up(phi: float, direction: int) -> float:
    """The upright (a multiple of 2 pi) reached from ``phi`` turning towards ``direction``."""
    k = math.floor(phi / (2 * math.pi)) if direction < 0 else math.ceil(phi / (2 * math.pi))
    return 2 * math.pi * k if 2 * math.pi * k != phi else 2 * math.pi * (k + direction)


def plan_swingup(params: DIPCParams | None = None, start=HANGING_X0, *, u_max: float = 30.0,
                 track_limit: float = 1.0, du_max: float | None = None, objective: str = "time",
                 duration: float | None = None, dt: float = 1e-3, segments: int = 40,
                 warm_start=(), verbose: bool = False) -> SwingUpPlan:  # fmt: skip
    """Plan the swing-up from ``start`` to the upright at rest (the cart at 0) within the limits.

    Every homotopy class (the direction each link turns, :func:`homotopy_guesses`) is solved from
    its guesses; the plan is the best converged solve.  ``u_max`` [N], ``track_limit`` [m] (``|x0|``),
    ``du_max`` [N/s] (a slew limit, optional); ``objective`` ``"time"`` (minimum time) or
    ``"effort"`` (mean squared force over a fixed ``duration`` [s]); ``dt`` [s] the period of the
    resampled plan; ``segments`` the collocation's.  ``warm_start``: solutions (:class:`Solution`,
    e.g. a neighbouring plan's ``candidates``) solved from as well, each in its own class (a
    continuation in the limits: a plan at looser limits starts from one at tighter limits).
    :class:`NoSwingUp` when no solve converges.
    """
    params = DIPCParams() if params is None else params
    _check(u_max, track_limit, du_max, objective, duration, dt, segments)
    start = np.asarray(start, dtype=np.float64)
    if abs(start[0]) > track_limit:
        raise ValueError(f"start: the cart (x0 = {start[0]:g} m) is outside the track limit {track_limit:g} m")
    t0 = time.perf_counter()
    built: dict = {}
    found = []

    def program(goal) -> Collocation:
        """The NLP to ``goal``, built once per goal."""
        key = tuple(goal)
        if key not in built:
            built[key] = Collocation(params, start, goal, u_max=u_max, track_limit=track_limit, du_max=du_max,
                                     objective=objective, duration=duration, segments=segments, verbose=verbose)  # fmt: skip
        return built[key]

    for label, goal, T0, guess in homotopy_guesses(start, segments, track_limit):
        T_guess = T0 if duration is None else duration
        sol = program(goal).solve(
            np.linspace(0, T_guess, 2 * segments + 1), guess, np.zeros(2 * segments + 1), T_guess, label
        )
        found.append(sol)
    for w in warm_start:
        if not w.converged or np.max(np.abs(w.x[0] - start)) > 1e-9:
            continue
        goal = np.zeros(6)
        goal[2], goal[4] = w.x[-1][2], w.x[-1][4]
        s_new = np.linspace(0.0, 1.0, 2 * segments + 1)
        s_old = np.linspace(0.0, 1.0, w.x.shape[0])
        gx = np.column_stack([np.interp(s_new, s_old, w.x[:, i]) for i in range(6)])
        gu = np.interp(s_new, s_old, w.u)
        T_guess = w.T if duration is None else duration
        found.append(program(goal).solve(s_new * T_guess, gx, gu, T_guess, f"{w.label.split(' (')[0]} (warm)"))
    wall = time.perf_counter() - t0
    ok = [s for s in found if s.converged]
    if not ok:
        statuses = sorted({s.status for s in found})
        raise NoSwingUp(f"no swing-up found within u_max={u_max:g} N, track_limit={track_limit:g} m"
                        f"{'' if du_max is None else f', du_max={du_max:g} N/s'} (solver status: {', '.join(statuses)})")  # fmt: skip
    cost = (lambda s: s.T) if objective == "time" else (lambda s: float(np.mean(s.u**2)))
    best = min(ok, key=cost)
    t, x, u = resample(best, params, dt)
    return SwingUpPlan(
        best, tuple(found), float(u_max), float(track_limit), du_max, objective, float(dt), t, x, u, wall
    )


#: The factors on both limits that :func:`nearest_limits` tries, in order.
LIMIT_SCALES = (1.5, 2.0, 3.0)


def nearest_limits(params=None, start=HANGING_X0, *, u_max: float, track_limit: float, **kw):
    """The first of ``u_max`` and ``track_limit`` both times :data:`LIMIT_SCALES` at which
    :func:`plan_swingup` finds a swing-up, as ``(u_max, track_limit)``, or ``None``."""
    for f in LIMIT_SCALES:
        try:
            plan_swingup(params, start, u_max=f * u_max, track_limit=f * track_limit, **kw)
        except NoSwingUp:
            continue
        return f * u_max, f * track_limit
    return None


def _check(u_max, track_limit, du_max, objective, duration, dt, segments) -> None:
    for name, v in (("u_max", u_max), ("track_limit", track_limit), ("dt", dt)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number, got {v!r}")
    if du_max is not None and not (math.isfinite(du_max) and du_max > 0):
        raise ValueError(f"du_max must be a positive number, got {du_max!r}")
    if objective not in ("time", "effort"):
        raise ValueError(f"objective must be 'time' or 'effort', got {objective!r}")
    if objective == "effort" and (duration is None or not math.isfinite(duration) or duration <= 0):
        raise ValueError(f"duration: the effort objective needs a positive duration [s], got {duration!r}")
    if objective == "time" and duration is not None:
        raise ValueError("duration: only with objective='effort' (a minimum-time plan finds its own)")
    if isinstance(segments, bool) or int(segments) != segments or segments < 4:
        raise ValueError(f"segments must be an integer >= 4, got {segments!r}")


def resample(sol: Solution, params: DIPCParams, dt: float):
    """The solution at ``t = 0, dt, ..., <= T``: each segment's cubic Hermite state (its nodes and
    their derivatives, the collocation's own interpolant) and quadratic force (nodes and midpoint)."""
    f = casadi_dynamics(params)
    N = (sol.x.shape[0] - 1) // 2
    h = sol.T / N
    nodes_x, nodes_u = sol.x[0::2], sol.u[0::2]
    fx = np.array([np.array(f(nodes_x[k], nodes_u[k])).reshape(-1) for k in range(N + 1)])
    M = int(math.floor(sol.T / dt + 1e-9)) + 1
    t = np.arange(M) * dt
    seg = np.minimum((t / h).astype(int), N - 1)
    tau = (t - seg * h) / h
    h00, h10, h01, h11 = (
        2 * tau**3 - 3 * tau**2 + 1,
        tau**3 - 2 * tau**2 + tau,
        -2 * tau**3 + 3 * tau**2,
        tau**3 - tau**2,
    )
    x = (h00[:, None] * nodes_x[seg] + h10[:, None] * h * fx[seg] + h01[:, None] * nodes_x[seg + 1]
         + h11[:, None] * h * fx[seg + 1])  # fmt: skip
    u0, um, u1 = sol.u[2 * seg], sol.u[2 * seg + 1], sol.u[2 * seg + 2]
    u = u0 * (1 - tau) * (1 - 2 * tau) + um * 4 * tau * (1 - tau) + u1 * tau * (2 * tau - 1)
    return t, x, u


def open_loop_check(plan: SwingUpPlan, params: DIPCParams, substeps: int = 1) -> dict:
    """The plan's force applied in open loop (dipc's RK4 at the plan's period, zero-order hold):
    the end state and its distance from the plan's end (the reason the loop needs feedback)."""
    from ..sim import simulate  # noqa: PLC0415

    u = plan.u

    def force(t, _x):
        return float(u[min(int(round(t / plan.dt)), u.size - 1)])

    n = plan.t.size - 1
    res = simulate(force, plan.x[0], params=params, t_final=n * plan.dt, dt=plan.dt, substeps=substeps,
                   task="swingup", backend="numpy")  # fmt: skip
    end = res.x[-1]
    return {"end_state": end.tolist(), "distance_from_plan_end": float(np.linalg.norm(end - plan.x[-1])),
            "status": res.status}  # fmt: skip
