"""The closed-loop simulator: zero-order-hold control, fixed-step RK4 plant, failure as data.

Timing: the controller is sampled at ``t_k = k * dt`` for ``k = 0 .. n-1`` with
``n = round(t_final / dt)`` (an integer count, never ``while t < t_final``); its output is held
over ``[t_k, t_k+1)``, during which the plant is integrated by ``substeps`` RK4 steps of
``dt / substeps``.  The disturbance ``d(t)`` is sampled at the same instants and held likewise.
The force applied over ``[t_k, t_k+1)`` is::

    u_applied = clip(u_cmd, -u_max, u_max) + d(t_k)

(saturation limits the actuator command; the disturbance is an additive force on the cart,
u_applied = u + d).  After every sample the state is checked (:func:`dipc.kernels.failure_code`):
non-finite -> ``diverged``; ``|phi1|`` or ``|phi2|`` > pi/2 -> ``fell`` (reason
``pendulum_fell``); ``|x0|`` > ``track_limit`` -> ``fell`` (reason ``left_track``).  The arrays
then stop at the first failing state.  Once per control period, state components below
:data:`dipc.kernels.TINY_STATE` (1e-80) in magnitude are set to zero, so that a run decaying for
thousands of seconds never computes with (slow) subnormal numbers (every 64th period, :data:`dipc.kernels.FLUSH_EVERY`); no run of a normal horizon
comes near that size, and its results are unchanged bit for bit.

Two backends run the same loop with the same kernels: the readable numpy loop
(:func:`dipc.sim.loop.simulate_numpy`, which never imports the compiled engine) and the compiled
engine (:mod:`dipc.engine`, loaded at the first compiled run).  :func:`dipc.simulate_reference`
(:mod:`dipc.sim.reference`) is the numpy loop with ``solve_ivp`` for each period.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable

import numpy as np

from ..params import DIPCParams
from ..realism import Realism
from ..tasks import DEFAULT_TASK
from .arguments import (
    FLOATS_PER_SAMPLE,
    Note,
    RunArgs,
    check_backend,
    check_controller,
    check_run,
    check_storage,
    sample_disturbance,
)
from .loop import simulate_numpy
from .result import SimResult, run_result

__all__ = ["simulate"]

_STORAGE_HINT = "store every K-th sample with record_every=K (dipc simulate --record-every K), or shorten t_final"


def _engine():
    """The compiled engine, or ``None`` where it cannot be imported (then ``backend="auto"`` is numpy)."""
    try:
        from .. import engine  # noqa: PLC0415  (loaded at the first compiled run)
    except ImportError:
        return None
    return engine


def _compiles(engine, controller, backend) -> bool:
    """Whether numba compiles ``controller``'s law; with ``backend="auto"`` a law that does not
    falls back to the numpy loop with a :class:`dipc.sim.arguments.Note` (``"compiled"``: ``ValueError``)."""
    try:
        engine.engine_of(controller)
    except engine.LawCompileError as exc:
        if backend == "compiled":
            raise ValueError(f"backend='compiled': {exc}") from None
        if not controller.law.jit:  # a Python callable: the numpy path is what it asked for
            return False
        warnings.warn(
            f"{exc}; running on the numpy path instead, hundreds of times slower per step "
            "(dipc bench: the rows numpy and compiled)",
            Note,
            stacklevel=3,
        )
        return False
    return True


def simulate(
    controller: Callable[[float, np.ndarray], float] | None,
    x0,
    *,
    params: DIPCParams | None = None,
    t_final: float = 10.0,
    dt: float = 1e-3,
    substeps: int = 1,
    disturbance=None,
    u_max: float | None = None,
    track_limit: float | None = None,
    task: str = DEFAULT_TASK,
    seed: int | None = None,
    record_every: int = 1,
    backend: str = "auto",
    method: str | None = None,
    realism: Realism | None = None,
) -> SimResult:
    """Simulate the closed loop ``x_dot = F(x, u)`` under ``controller``.

    Parameters
    ----------
    controller : callable ``(t, x) -> u`` or None
        Sampled every ``dt`` and zero-order held.  ``None`` means ``u = 0``.
    x0 : array_like, shape (6,)
        Initial state, paper order [m, m/s, rad, rad/s, rad, rad/s].
    params : DIPCParams, optional
        The plant (default: Table 1).  A dipc controller keeps its own design model.
    t_final : float
        Horizon [s], a whole number of ``dt`` (default 10).
    dt : float
        Control period [s] (default 0.001).
    substeps : int
        RK4 steps per control period (default 1).
    disturbance : None, callable ``d(t)``, array of ``round(t_final/dt)`` samples, or KernelDisturbance
        Additive actuator force [N], sampled at the control instants and held.  A
        :class:`dipc.sim.KernelDisturbance` gives the samples that :func:`dipc.simulate_batch`
        applies to a run with the same ``seed``.
    u_max : float, optional
        Actuator saturation ``|u_cmd| <= u_max`` [N] before the disturbance is added.
    track_limit : float, optional
        The run ``fell`` (reason ``left_track``) when ``|x0|`` exceeds it [m].
    task : {"balance", "swingup"}
        How the run is judged (:mod:`dipc.tasks`): ``"balance"`` (default) fails when a pendulum
        passes pi/2 from upright; ``"swingup"`` has no fall check (the track limit and the
        divergence check stay).  Recorded in ``settings["task"]``.
    seed : int, optional
        The run's 64-bit noise seed, what ``seeds[i]`` is for run ``i`` of
        :func:`dipc.simulate_batch` (whose ``seed=S`` derives ``seeds = derive_seeds(S, N)``):
        ``simulate(..., seed=seeds[i])`` is that run, for the noise of a ``KernelDisturbance``
        and of ``realism``'s sensor alike.  A run with noise (a ``KernelDisturbance`` or a
        ``realism`` with ``noise_std > 0``) needs one, as in :func:`dipc.simulate_batch`
        (``ValueError`` naming ``seed``); a run without noise ignores it.  Recorded in the result.
    record_every : int
        Store every ``record_every``-th sample and the last one (default 1: every sample), so
        that long runs fit in memory; the run itself steps every ``dt`` as always.  Metrics of the
        result (:func:`dipc.analysis.metrics.run_metrics`) are then those of the stored samples;
        :func:`dipc.simulate_batch` gives the metrics of every sample at any horizon.
    backend : {"auto", "compiled", "numpy"}
        ``"numpy"``: the readable Python loop (:func:`dipc.sim.loop.simulate_numpy`).  ``"compiled"``:
        :mod:`dipc.engine` (dipc controllers only).  ``"auto"``: compiled when the controller is
        one of dipc's (or None) and the engine can be imported, else numpy.  Both give the same
        numbers (tested to 1e-12, in practice bitwise).
    method : str, optional
        Deprecated name of ``backend`` (one release, with a ``DeprecationWarning``).
    realism : Realism, optional
        Actuator lag and slew limit, measurement delay, sensor noise, quantisation and velocity
        estimation (``docs/realism.md``; default: none, the paper's ideal loop).  The controller
        sees the measurement; ``x``, the metrics and the failure checks are the true state, and
        ``u`` is the force applied at each sample.  The measurement is ``SimResult.y``.

    Returns
    -------
    SimResult
        A fall or divergence is reported in ``status``/``reason``, not raised.

    Raises
    ------
    ValueError
        On bad arguments, and for a run that would store more than
        :data:`dipc.sim.arguments.MAX_STORED_FLOATS` floats (the message names the argument).
    """
    run = check_run(params, x0, t_final, dt, substeps=substeps, record_every=record_every, u_max=u_max,
                    track_limit=track_limit, task=task, seed=seed)  # fmt: skip
    backend = check_backend(backend, method)
    controller = check_controller(controller)
    _check_realism(realism, run, dt)
    extra = 0 if disturbance is None else run.n
    check_storage((run.n // run.record_every + 2) * FLOATS_PER_SAMPLE + extra, _STORAGE_HINT)
    d = np.empty(0) if disturbance is None else sample_disturbance(disturbance, np.arange(run.n) * dt, run.seed, dt)
    engine = None if backend == "numpy" else _engine()
    compiled = engine is not None and engine.supports(controller) and _compiles(engine, controller, backend)
    if backend == "compiled" and not compiled:
        why = "the compiled engine cannot be imported" if engine is None else "it needs a controller with a dipc.Law"
        raise ValueError(f"backend='compiled': {why} (or None); a plain Python callable runs with backend='numpy'")
    loop = engine.simulate_one if compiled else simulate_numpy
    noise_seed = 0 if run.seed is None else run.seed  # no noise drawn without a seed (checked above)
    rows = loop(
        controller, run.x, run.params, run.n, dt, run.substeps, d, run.u_max, run.track_limit, realism, noise_seed,
        run.record_every, fall_angle=run.fall_angle,
    )  # fmt: skip
    res = run_result(controller, run, dt, "compiled" if compiled else "numpy", rows)
    changes = {}
    if rows[5] is not None:
        changes["y"] = rows[5]
    if realism is not None and not realism.is_ideal:
        changes["settings"] = {**res.settings, "realism": realism.to_dict()}
    return dataclasses.replace(res, **changes) if changes else res


def _check_realism(realism, run: RunArgs, dt) -> None:
    """``realism``: ``None`` or a :class:`dipc.Realism` whose delay fits ``dt`` and the run, with a
    seed where it has noise."""
    if realism is not None and not isinstance(realism, Realism):
        raise ValueError(f"realism must be a dipc.Realism, got {type(realism).__name__}")
    if realism is not None:
        realism.delay_periods(dt, run.n)  # the delay against dt and the run, before anything runs
        if run.seed is None and realism.has_noise:
            raise ValueError("seed is required for realism with noise_std > 0 (the sensor noise's seed)")
