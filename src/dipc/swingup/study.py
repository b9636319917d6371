"""``dipc swingup``: plan at the user's limits, plan the tracked trajectory with a margin, close the
loop, and write the plan, the run, the summary, the figures, a GIF and a report.

The margin: a minimum-time plan rides the force limit and the track's end, which leaves the
feedback nothing.  The loop tracks a plan made at ``margin`` (default 0.8) times ``u_max`` and
``track_limit`` and itself saturates at the full ``u_max`` on the full track; the minimum time
at the user's limits is planned too and reported as ``optimal_time``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..controllers.swingup import SwingUp, make_catcher, write_plan
from ..params import DIPCParams
from ..tasks import HANGING_X0
from .plan import SwingUpPlan, open_loop_check, plan_swingup

__all__ = ["SwingUpStudy", "run_swingup", "write_swingup", "DEFAULT_U_MAX", "DEFAULT_TRACK_LIMIT", "DEFAULT_MARGIN"]

#: The default force limit [N] and track half-length [m] (the Gym env's 32 N and 1 m, rounded).
DEFAULT_U_MAX = 30.0
DEFAULT_TRACK_LIMIT = 1.0
#: The fraction of the limits the tracked plan uses (see the module docstring).
DEFAULT_MARGIN = 0.8
#: The closed loop runs this long after the plan ends [s] (the catch settles).
SETTLE_S = 4.0


@dataclass(frozen=True)
class SwingUpStudy:
    """The plan at the user's limits (``optimal``), the tracked plan, the controller, the closed-loop run."""

    optimal: SwingUpPlan
    tracked: SwingUpPlan
    controller: SwingUp
    run: object
    open_loop: dict
    margin: float
    settings: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """``summary.json``: the optimal time at the limits, the solver, the tracked plan, the closed loop."""
        from ..tasks import wrap_angles

        end = wrap_angles(self.run.x[-1])
        return {
            "optimal_time": self.optimal.duration,
            "solver_status": self.optimal.best.status,
            "solve_wall_s": self.optimal.solve_wall_s,
            "u_max": self.optimal.u_max,
            "track_limit": self.optimal.track_limit,
            "du_max": self.optimal.du_max,
            "objective": self.optimal.objective,
            "homotopy_classes": self.optimal.summary()["homotopy_classes"],
            "margin": self.margin,
            "tracked_plan": {k: v for k, v in self.tracked.summary().items() if k != "homotopy_classes"},
            "open_loop": self.open_loop,
            "catch": self.controller.catch_name,
            "status": self.run.status,
            "success": bool(self.success),
            "final_state": end.tolist(),
            **self.settings,
        }

    @property
    def success(self) -> bool:
        """Upright at rest at ``t_final`` within the sweeps' bands (:class:`dipc.sweeps.Success`)."""
        from ..sweeps.success import Success

        code = np.array([0 if self.run.status == "ok" else 1])
        return bool(Success().evaluate(code, self.run.x[-1][None, :])[0])


def run_swingup(params: DIPCParams | None = None, start=HANGING_X0, *, u_max: float = DEFAULT_U_MAX,
                track_limit: float = DEFAULT_TRACK_LIMIT, du_max: float | None = None, objective: str = "time",
                duration: float | None = None, margin: float = DEFAULT_MARGIN, catch: str = "lqr",
                catch_settings: dict | None = None, model: DIPCParams | None = None, dt: float = 1e-3, t_final: float | None = None,
                realism=None, seed: int | None = None, segments: int = 40, backend: str = "auto",
                verbose: bool = False) -> SwingUpStudy:  # fmt: skip
    """Plan, track and catch (see the module docstring); ``model``: the design model (default ``params``);
    ``catch``: ``lqr``, ``dbsmc``, ``smc``, another controller's name or ``file.py:attr``, with its
    parameters ``catch_settings`` (``{name: text}``), or a controller object."""
    from ..sim import simulate  # noqa: PLC0415

    params = DIPCParams() if params is None else params
    model = params if model is None else model
    if not (math.isfinite(margin) and 0 < margin <= 1):
        raise ValueError(f"margin must be in (0, 1], got {margin!r}")
    make_catcher(catch, catch_settings, model)  # a bad catch fails before the plan is solved
    kw = {
        "du_max": du_max,
        "objective": objective,
        "duration": duration,
        "dt": dt,
        "segments": segments,
        "verbose": verbose,
    }
    optimal = plan_swingup(model, start, u_max=u_max, track_limit=track_limit, **kw)
    tracked = optimal
    if margin < 1:
        tracked = plan_swingup(model, start, u_max=margin * u_max, track_limit=margin * track_limit,
                               **{**kw, "du_max": None if du_max is None else margin * du_max})  # fmt: skip
    ctrl = SwingUp(trajectory=(tracked.t, tracked.x, tracked.u), catch=catch,
                   catch_settings=tuple((catch_settings or {}).items()), model=model)  # fmt: skip
    if t_final is None:
        t_final = math.ceil((tracked.duration + SETTLE_S) / dt - 1e-9) * dt
    run = simulate(ctrl, start, params=params, t_final=t_final, dt=dt, u_max=u_max, track_limit=track_limit,
                   task="swingup", realism=realism, seed=seed, backend=backend)  # fmt: skip
    settings = {"t_final": float(t_final), "dt": float(dt), "segments": int(segments), "start": list(map(float, start))}
    return SwingUpStudy(optimal, tracked, ctrl, run, open_loop_check(tracked, model), float(margin), settings)


def write_swingup(study: SwingUpStudy, out: str | Path, *, gif: bool = True) -> list[Path]:
    """Write ``plan.csv``, ``run.json``, ``summary.json``, ``run.png``, ``plan.png``, ``swingup.gif``
    (``gif``) and ``report.md`` into ``out``; returns the paths."""
    from ..io import atomic_write, json_safe, write_run
    from ..plotting import plot_run, save_figure

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tr = study.tracked
    paths = [out / n for n in ("plan.csv", "run.json", "summary.json", "run.png", "plan.png", "report.md")]
    write_plan(paths[0], tr.t, tr.x, tr.u)
    write_run(study.run, paths[1])
    summary = study.summary()
    atomic_write(paths[2], lambda fh: fh.write(json.dumps(json_safe(summary), indent=2) + "\n"))
    save_figure(plot_run([study.run], title="swing-up: closed loop"), paths[3])
    save_figure(plan_figure(study), paths[4])
    atomic_write(paths[5], lambda fh: fh.write(report_md(summary)))
    if gif:
        from ..animation import animate

        paths.append(out / "swingup.gif")
        animate([study.run], paths[-1], fps=20.0)
    return paths


def plan_figure(study: SwingUpStudy):
    """The tracked plan against the closed loop: cart, angles, force."""
    from ..plotting import new_figure

    fig, axes = new_figure(3, 1, figsize=(8, 7))
    axes = axes.reshape(-1)
    tr, run = study.tracked, study.run
    for ax, (i, label) in zip(axes[:2], ((0, "x0 [m]"), (None, "angles [rad]"))):
        if i is None:
            ax.plot(tr.t, tr.x[:, 2], "C0--", label="phi1 plan")
            ax.plot(tr.t, tr.x[:, 4], "C1--", label="phi2 plan")
            ax.plot(run.t, run.x[:, 2], "C0", label="phi1 loop")
            ax.plot(run.t, run.x[:, 4], "C1", label="phi2 loop")
        else:
            ax.plot(tr.t, tr.x[:, i], "k--", label="plan")
            ax.plot(run.t, run.x[:, i], "k", label="loop")
        ax.set_ylabel(label)
        ax.legend(loc="best", fontsize=8)
    axes[2].plot(tr.t, tr.u, "k--", label="plan")
    axes[2].plot(run.t, run.u, "k", lw=0.8, label="loop (applied)")
    axes[2].set_ylabel("u [N]")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(loc="best", fontsize=8)
    return fig


def report_md(s: dict) -> str:
    """``report.md``: the numbers of ``summary.json`` in a few lines."""
    lines = [
        "# Swing-up",
        "",
        f"- Minimum time at u_max = {s['u_max']:g} N, track_limit = {s['track_limit']:g} m: "
        f"**{s['optimal_time']:.3f} s** (IPOPT: {s['solver_status']}, {s['solve_wall_s']:.2f} s over "
        f"{len(s['homotopy_classes'])} solves).",
        f"- Tracked plan (margin {s['margin']:g}: u_max {s['tracked_plan']['u_max']:g} N, track "
        f"{s['tracked_plan']['track_limit']:g} m): {s['tracked_plan']['duration']:.3f} s.",
        f"- Open loop (the plan's force alone, RK4): ends {s['open_loop']['distance_from_plan_end']:.3g} "
        "from the plan's end state (the reason for the feedback).",
        f"- Closed loop (tracking, then {s['catch']}): status {s['status']}, success {s['success']}, final state "
        + ", ".join(f"{v:.3g}" for v in s["final_state"])
        + f" at t = {s['t_final']:g} s.",
        "",
        "| homotopy class | time [s] | IPOPT status | wall [s] |",
        "|---|---|---|---|",
    ]
    lines += [f"| {c['class']} | {c['time']:.3f} | {c['status']} | {c['wall_s']:.2f} |" for c in s["homotopy_classes"]]
    return "\n".join(lines) + "\n"
