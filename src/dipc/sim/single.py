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
(:func:`dipc.loop.simulate_numpy`, which never imports the compiled engine) and the compiled
engine (:mod:`dipc.engine`, loaded at the first compiled run).
"""

from __future__ import annotations

import dataclasses
import sys
import warnings
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .. import kernels
from ..controllers.law import Law
from ..model import as_state
from ..params import DIPCParams
from ..realism import Realism
from ..tables import FALL_ANGLE, Status
from ..tasks import DEFAULT_TASK, check_task, fall_angle
from .arguments import (
    Note,
    check_backend,
    check_count,
    check_horizon,
    check_limit,
    check_seed,
    check_storage,
    recorded_samples,
)
from .loop import RealismLoop, rk4_step, simulate_numpy
from .result import SimResult, controller_info

__all__ = [
    "SimResult",
    "simulate",
    "simulate_numpy",
    "simulate_reference",
    "STATUS_OK",
    "STATUS_FELL",
    "STATUS_DIVERGED",
    "FALL_ANGLE",
    "controller_info",
    "sample_disturbance",
    "rk4_step",
    "RealismLoop",
]

STATUS_OK = Status.OK.label
STATUS_FELL = Status.FELL.label
STATUS_DIVERGED = Status.DIVERGED.label
#: Per stored sample: the state (6), the applied force, the command and the time.
_FLOATS_PER_SAMPLE = 9
_STORAGE_HINT = "store every K-th sample with record_every=K (dipc simulate --record-every K), or shorten t_final"


def sample_disturbance(
    disturbance, t: NDArray[np.float64], seed: int | None = None, dt: float | None = None
) -> NDArray[np.float64]:
    """Disturbance samples at the control instants ``t``: ``None`` -> zeros; an array of ``len(t)``;
    a callable ``d(t)``; or a :class:`dipc.sim.KernelDisturbance`, generated as
    :func:`dipc.simulate_batch` generates it for a run with the same ``seed`` (``dt``: the control
    period, default ``t[1] - t[0]``)."""
    if disturbance is None:
        return np.zeros_like(t)
    inputs = sys.modules.get("dipc.sim.batch_inputs")  # a KernelDisturbance exists only once it is imported
    if inputs is not None and isinstance(disturbance, inputs.KernelDisturbance):
        if seed is None and disturbance.noise_std != 0.0:
            raise ValueError("seed is required for a disturbance with noise_std > 0")
        run_seed = 0 if seed is None else int(seed)
        if dt is None:
            dt = float(t[1] - t[0]) if t.size > 1 else 1.0
        from .. import engine  # noqa: PLC0415  (loaded with dipc.sim.batch_inputs)

        return engine.disturbance_series(disturbance.packed(), run_seed, t.size, float(dt))
    if callable(disturbance):
        d = np.array([float(disturbance(float(tk))) for tk in t])
    else:
        try:
            d = np.asarray(disturbance, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError("disturbance must be None, a callable d(t), samples or a KernelDisturbance") from None
        if d.shape != t.shape:
            raise ValueError(f"disturbance array must have {t.size} samples (one per control period), got {d.size}")
    if not np.all(np.isfinite(d)):
        raise ValueError("disturbance must be finite at every sample")
    return d


def _engine():
    """The compiled engine, or ``None`` where it cannot be imported (then ``backend="auto"`` is numpy)."""
    try:
        from .. import engine  # noqa: PLC0415  (loaded at the first compiled run)
    except ImportError:
        return None
    return engine


def _compiles(engine, controller, backend) -> bool:
    """Whether numba compiles ``controller``'s law; with ``backend="auto"`` a law that does not
    falls back to the numpy loop with a :class:`dipc.runargs.Note` (``"compiled"``: ``ValueError``)."""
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
        ``"numpy"``: the readable Python loop (:func:`simulate_numpy`).  ``"compiled"``:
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
        :data:`dipc.runargs.MAX_STORED_FLOATS` floats (the message names the argument).
    """
    params = DIPCParams() if params is None else params
    if not isinstance(params, DIPCParams):
        raise ValueError(f"params must be a DIPCParams, got {type(params).__name__}")
    x = as_state(x0, "x0")
    n = check_horizon(t_final, dt)
    substeps = check_count("substeps", substeps)
    record_every = check_count("record_every", record_every)
    u_max = check_limit("u_max", u_max)
    track_limit = check_limit("track_limit", track_limit)
    fall = fall_angle(check_task(task))
    seed = check_seed(seed)
    backend = check_backend(backend, method)
    if isinstance(controller, Law):
        controller = controller.controller()
    if controller is not None and not callable(controller):
        raise ValueError(f"controller must be callable (t, x) -> u, got {type(controller).__name__}")
    if realism is not None and not isinstance(realism, Realism):
        raise ValueError(f"realism must be a dipc.Realism, got {type(realism).__name__}")
    if realism is not None:
        realism.delay_periods(dt, n)  # the delay against dt and the run, before anything runs
        if seed is None and realism.has_noise:
            raise ValueError("seed is required for realism with noise_std > 0 (the sensor noise's seed)")
    extra = 0 if disturbance is None else n
    check_storage((n // record_every + 2) * _FLOATS_PER_SAMPLE + extra, _STORAGE_HINT)
    d = np.empty(0) if disturbance is None else sample_disturbance(disturbance, np.arange(n) * dt, seed, dt)

    engine = None if backend == "numpy" else _engine()
    compiled = engine is not None and engine.supports(controller) and _compiles(engine, controller, backend)
    if backend == "compiled" and not compiled:
        why = "the compiled engine cannot be imported" if engine is None else "it needs a controller with a dipc.Law"
        raise ValueError(f"backend='compiled': {why} (or None); a plain Python callable runs with backend='numpy'")
    run = engine.simulate_one if compiled else simulate_numpy
    noise_seed = 0 if seed is None else seed  # no noise drawn without a seed (checked above)
    xs, us, ucs, code, k_last, ys = run(
        controller, x, params, n, dt, substeps, d, u_max, track_limit, realism, noise_seed, record_every,
        fall_angle=fall,
    )  # fmt: skip
    res = _result(controller, params, n, dt, substeps, u_max, track_limit, seed, record_every, compiled,
                  xs, us, ucs, code, k_last, task)  # fmt: skip
    changes = {}
    if ys is not None:
        changes["y"] = ys
    if realism is not None and not realism.is_ideal:
        changes["settings"] = {**res.settings, "realism": realism.to_dict()}
    return dataclasses.replace(res, **changes) if changes else res


def _result(
    controller, params, n, dt, substeps, u_max, track_limit, seed, every, compiled, xs, us, ucs, code, k_last, task
):  # fmt: skip
    status = Status(code)
    m = recorded_samples(k_last, every)
    name, cparams = controller_info(controller)
    settings = {
        "integrator": "rk4",
        "backend": "compiled" if compiled else "numpy",
        "dt": dt,
        "substeps": int(substeps),
        "t_final": float(n * dt),
        "u_max": u_max,
        "track_limit": track_limit,
        "task": task,
        "record_every": int(every),
    }
    return SimResult(
        t=m * dt,
        x=xs[: m.size],
        u=us[: m.size],
        u_cmd=ucs[: m.size],
        status=status.label,
        message=f"completed {n} control periods" if status == Status.OK else status.message,
        t_fail=None if status == Status.OK else float(k_last * dt),
        controller=name,
        controller_params=cparams,
        params=params,
        settings=settings,
        seed=seed,
        code=status,
    )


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
    ``"dop853"``.
    """
    from scipy.integrate import solve_ivp  # noqa: PLC0415  (kept out of `import dipc`)

    from ..model import dynamics

    params = DIPCParams() if params is None else params
    if not isinstance(params, DIPCParams):
        raise ValueError(f"params must be a DIPCParams, got {type(params).__name__}")
    x = as_state(x0, "x0")
    n = check_horizon(t_final, dt)
    u_max = check_limit("u_max", u_max)
    track_limit = check_limit("track_limit", track_limit)
    fall = fall_angle(check_task(task))
    seed = check_seed(seed)
    check_storage((n + 2) * _FLOATS_PER_SAMPLE + n, "shorten t_final")
    d = sample_disturbance(disturbance, np.arange(n) * dt, seed, dt)
    xs, us, ucs = np.empty((n + 2, 6)), np.empty(n + 2), np.empty(n + 2)
    xs[0] = x
    code, k_last = kernels.failure_code(x, -1.0 if track_limit is None else track_limit, fall), 0
    us[0] = ucs[0] = 0.0
    uc = ua = 0.0
    for k in range(n if code == 0 else 0):
        uc = 0.0 if controller is None else float(controller(k * dt, x.copy()))
        ua = (uc if u_max is None else min(max(uc, -u_max), u_max)) + d[k]
        ucs[k], us[k] = uc, ua
        sol = solve_ivp(
            lambda _t, y, ua=ua: dynamics(y, ua, params),
            (k * dt, (k + 1) * dt),
            x,
            method="DOP853",
            rtol=rtol,
            atol=atol,
        )
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at t={k * dt}: {sol.message}")
        x = sol.y[:, -1]
        xs[k + 1], k_last = x, k + 1
        code = kernels.failure_code(x, -1.0 if track_limit is None else track_limit, fall)
        if code:
            break
    if code == 0:
        uc = 0.0 if controller is None else float(controller(n * dt, x.copy()))
        ua = (uc if u_max is None else min(max(uc, -u_max), u_max)) + d[-1]
    ucs[k_last], us[k_last] = uc, ua
    res = _result(controller, params, n, dt, 1, u_max, track_limit, seed, 1, False, xs, us, ucs, code, k_last, task)
    return _with_settings(res, integrator="dop853", rtol=rtol, atol=atol)


def _with_settings(res: SimResult, **changes) -> SimResult:
    return dataclasses.replace(res, settings={**res.settings, **changes})
