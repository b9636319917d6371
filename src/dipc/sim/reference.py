"""The high-accuracy reference run: the numpy loop of :func:`dipc.simulate` with ``solve_ivp`` for
each control period (:class:`SolveIVP`) instead of the kernels' RK4.

One zero-order-hold loop (:func:`dipc.sim.loop.simulate_numpy`) serves both: the same sampling,
saturation, disturbance and failure checks; only the integration of a period differs, and the
vector field: :func:`dipc.model.dynamics` (the matrix form, ``numpy.linalg.solve``), an
implementation independent of the kernels' elimination.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from ..model import dynamics
from ..params import DIPCParams
from ..tasks import DEFAULT_TASK
from .arguments import FLOATS_PER_SAMPLE, check_controller, check_run, check_storage, sample_disturbance
from .loop import simulate_numpy
from .result import SimResult, run_result

__all__ = ["simulate_reference", "SolveIVP"]


class SolveIVP:
    """An integrator of :func:`dipc.sim.loop.simulate_numpy` (see :class:`dipc.sim.loop.RK4`):
    ``scipy.integrate.solve_ivp`` from ``k dt`` to ``(k + 1) dt`` on :func:`dipc.model.dynamics`
    with ``method`` (default DOP853), ``rtol`` and ``atol``; its ``name`` is the method in lower case.

    The ideal loop only (no :class:`dipc.Realism`); no flush of tiny components (the RK4's guard
    against slow subnormal arithmetic).  A failed solve is a ``RuntimeError`` naming the time.
    """

    def __init__(self, params: DIPCParams, dt: float, rtol: float = 1e-12, atol: float = 1e-12, method="DOP853"):
        self.params, self.dt, self.rtol, self.atol, self.method = params, dt, rtol, atol, method
        self.name = method.lower()

    def period(self, x, ucmd, dk, k, real=None) -> np.ndarray:
        if real is not None:
            raise ValueError("SolveIVP integrates the ideal loop only (realism=None)")
        from scipy.integrate import solve_ivp  # noqa: PLC0415  (kept out of `import dipc`)

        ua, params, dt = ucmd + dk, self.params, self.dt
        sol = solve_ivp(
            lambda _t, y: dynamics(y, ua, params),
            (k * dt, (k + 1) * dt),
            x,
            method=self.method,
            rtol=self.rtol,
            atol=self.atol,
        )
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at t={k * dt}: {sol.message}")
        return sol.y[:, -1]


def simulate_reference(
    controller: Callable[[float, np.ndarray], float] | None,
    x0,
    *,
    params: DIPCParams | None = None,
    t_final: float = 10.0,
    dt: float = 1e-3,
    disturbance=None,
    u_max: float | None = None,
    track_limit: float | None = None,
    task: str = DEFAULT_TASK,
    seed: int | None = None,
    rtol: float = 1e-12,
    atol: float = 1e-12,
) -> SimResult:
    """High-accuracy reference: the ZOH loop of :func:`simulate` (same defaults, same failure
    check), each control period integrated by DOP853 (``scipy.integrate.solve_ivp``).

    Uses :func:`dipc.model.dynamics` (matrix form, ``numpy.linalg.solve``) as the vector field,
    an implementation independent of the kernels' elimination.  ``settings["integrator"]`` is
    ``"dop853"``, with ``rtol`` and ``atol``.  It is :func:`dipc.sim.loop.simulate_numpy` with the
    integrator :class:`SolveIVP`; arguments as :func:`dipc.simulate` (one sample per period).
    """
    run = check_run(params, x0, t_final, dt, u_max=u_max, track_limit=track_limit, task=task, seed=seed)
    check_storage((run.n + 2) * FLOATS_PER_SAMPLE + run.n, "shorten t_final")
    d = np.empty(0) if disturbance is None else sample_disturbance(disturbance, np.arange(run.n) * dt, run.seed, dt)
    controller = check_controller(controller)
    step = SolveIVP(run.params, dt, rtol=rtol, atol=atol)
    rows = simulate_numpy(
        controller, run.x, run.params, run.n, dt, 1, d, run.u_max, run.track_limit, fall_angle=run.fall_angle,
        integrator=step,
    )  # fmt: skip
    res = run_result(controller, run, dt, "numpy", rows, integrator=step.name)
    return dataclasses.replace(res, settings={**res.settings, "rtol": rtol, "atol": atol})
