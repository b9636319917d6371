"""The closed-loop simulator: zero-order-hold control, fixed-step RK4 plant, failure as data.

Timing: the controller is sampled at ``t_k = k * dt`` for ``k = 0 .. n-1`` with
``n = round(t_final / dt)`` (an integer count, never ``while t < t_final``); its output is held
over ``[t_k, t_k+1)``, during which the plant is integrated by ``substeps`` RK4 steps of
``dt / substeps``.  The disturbance ``d(t)`` is sampled at the same instants and held likewise.
The force applied over ``[t_k, t_k+1)`` is::

    u_applied = clip(u_cmd, -u_max, u_max) + d(t_k)

(saturation limits the actuator command; the disturbance is an additive force on the cart,
u_applied = u + d).  After every sample the state is checked: non-finite -> ``diverged``;
``|phi1|`` or ``|phi2|`` > pi/2 or ``|x0|`` > ``track_limit`` -> ``fell``.  The arrays then stop
at the first failing state.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import kernels
from .model import STATE_NAMES, as_state
from .params import DIPCParams
from .realism import Realism

__all__ = [
    "SimResult",
    "simulate",
    "simulate_reference",
    "STATUS_OK",
    "STATUS_FELL",
    "STATUS_DIVERGED",
    "FALL_ANGLE",
    "controller_info",
    "sample_disturbance",
    "RealismLoop",
]

STATUS_OK = "ok"
STATUS_FELL = "fell"
STATUS_DIVERGED = "diverged"
#: A pendulum beyond this angle from upright [rad] counts as fallen.
FALL_ANGLE = kernels.FALL_ANGLE


@dataclass(frozen=True)
class SimResult:
    """One closed-loop run.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times [s], ``t[k] = k * dt``.
    x : ndarray, shape (N, 6)
        States at ``t`` in the paper's order.
    u : ndarray, shape (N,)
        Force applied [N] over ``[t[k], t[k] + dt)`` (after saturation, with the disturbance).
        The last entry is the force the controller would apply at the final state (on failure,
        the force held when the failure was detected).
    u_cmd : ndarray, shape (N,)
        The controller's command before saturation and disturbance.
    status : str
        ``"ok"``, ``"fell"`` or ``"diverged"``.
    message : str
        Human-readable reason of the status.
    t_fail : float or None
        Time of the first failing sample.
    controller : str
        Controller name.
    controller_params : dict
        Its reported parameters.
    params : DIPCParams
        The plant simulated.
    settings : dict
        Integration settings (``dt``, ``substeps``, ``t_final``, ``method``, ``u_max``,
        ``track_limit``).
    seed : int or None
        Seed of the disturbance, if any.
    y : ndarray, shape (N, 6), or None
        With a :class:`dipc.Realism` sensor effect: the measurement the controller used at each
        sample (delayed, noisy, quantised, estimated velocities); ``x`` stays the true state.
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    u: NDArray[np.float64]
    u_cmd: NDArray[np.float64]
    status: str
    message: str
    t_fail: float | None
    controller: str
    controller_params: dict[str, Any]
    params: DIPCParams
    settings: dict[str, Any]
    seed: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    y: NDArray[np.float64] | None = None

    @property
    def success(self) -> bool:
        return self.status == STATUS_OK

    def column(self, name: str) -> NDArray[np.float64]:
        """One state column by name (``"x0"``, ``"phi1_dot"``, ...) or ``"u"``/``"t"``."""
        if name == "t":
            return self.t
        if name == "u":
            return self.u
        return self.x[:, STATE_NAMES.index(name)]

    def metadata(self) -> dict[str, Any]:
        from . import __version__

        return {
            "dipc_version": __version__,
            "plant": self.params.to_dict(),
            "controller": {"name": self.controller, "params": self.controller_params},
            "integration": dict(self.settings),
            "seed": self.seed,
            "message": self.message,
            "t_fail": self.t_fail,
            **self.extra,
        }

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of a run: arrays ``t, x0, ..., u``, ``status``, ``metadata``."""
        out: dict[str, Any] = {"t": self.t.tolist()}
        for i, name in enumerate(STATE_NAMES):
            out[name] = self.x[:, i].tolist()
        out["u"] = self.u.tolist()
        if self.y is not None:  # the measurement the controller saw (realism), under new keys
            for i, name in enumerate(STATE_NAMES):
                out[f"measured_{name}"] = self.y[:, i].tolist()
        out["status"] = self.status
        out["metadata"] = self.metadata()
        return out


def controller_info(controller: Callable) -> tuple[str, dict[str, Any]]:
    """Name and parameters of a controller (dipc's own, or any callable)."""
    if controller is None:
        return "none", {}
    name = getattr(controller, "name", None) or getattr(controller, "__name__", type(controller).__name__)
    params = controller.params_dict() if hasattr(controller, "params_dict") else {}
    return str(name), params


def sample_disturbance(disturbance, t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Disturbance samples at ``t``: ``None`` -> zeros; an array of len(t); or a callable ``d(t)``."""
    if disturbance is None:
        return np.zeros_like(t)
    if callable(disturbance):
        d = np.array([float(disturbance(float(tk))) for tk in t])
    else:
        d = np.asarray(disturbance, dtype=np.float64).reshape(-1)
        if d.shape != t.shape:
            raise ValueError(f"disturbance array must have {t.size} samples (one per control period), got {d.size}")
    if not np.all(np.isfinite(d)):
        raise ValueError("disturbance must be finite at every sample")
    return d


def _check_settings(t_final, dt, substeps, u_max, track_limit) -> int:
    for name, v in (("t_final", t_final), ("dt", dt)):
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    n = int(round(t_final / dt))
    if n < 1:
        raise ValueError(f"t_final ({t_final}) must be at least one control period dt ({dt})")
    if abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise ValueError(f"t_final ({t_final}) must be a whole number of control periods dt ({dt})")
    if not (isinstance(substeps, (int, np.integer)) and substeps >= 1):
        raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
    for name, v in (("u_max", u_max), ("track_limit", track_limit)):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive finite number or None, got {v!r}")
    return n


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
    seed: int | None = None,
    method: str = "auto",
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
    disturbance : None, callable ``d(t)`` or array of ``round(t_final/dt)`` samples
        Additive actuator force [N], sampled at the control instants and held.
    u_max : float, optional
        Actuator saturation ``|u_cmd| <= u_max`` [N] before the disturbance is added.
    track_limit : float, optional
        The run ``fell`` when ``|x0|`` exceeds it [m].
    seed : int, optional
        Recorded in the metadata (the seed that generated ``disturbance``); with ``realism``
        noise, the seed of the sensor noise (default 0; :mod:`dipc.kernels.sensor`).
    method : {"auto", "numpy", "compiled"}
        ``"numpy"``: the readable Python loop.  ``"compiled"``: :mod:`dipc.engine` (dipc
        controllers only).  ``"auto"``: compiled when the controller is one of dipc's and the
        engine is importable, else numpy.  Both give the same numbers (tested to 1e-12).
    realism : Realism, optional
        Actuator lag and slew limit, measurement delay, sensor noise, quantisation and velocity
        estimation (``docs/realism.md``; default: none, the paper's ideal loop).  The controller
        sees the measurement; ``x``, the metrics and the failure checks are the true state, and
        ``u`` is the force applied at each sample.  The measurement is ``SimResult.y``.

    Returns
    -------
    SimResult
        A fall or divergence is reported in ``status``, not raised.

    Raises
    ------
    ValueError
        On bad arguments (the message names the argument).
    """
    params = DIPCParams() if params is None else params
    if not isinstance(params, DIPCParams):
        raise ValueError(f"params must be a DIPCParams, got {type(params).__name__}")
    x = as_state(x0, "x0")
    n = _check_settings(t_final, dt, substeps, u_max, track_limit)
    if controller is not None and not callable(controller):
        raise ValueError(f"controller must be callable (t, x) -> u, got {type(controller).__name__}")
    if method not in ("auto", "numpy", "compiled"):
        raise ValueError(f"method must be 'auto', 'numpy' or 'compiled', got {method!r}")
    if realism is not None and not isinstance(realism, Realism):
        raise ValueError(f"realism must be a dipc.Realism, got {type(realism).__name__}")
    if realism is not None:
        realism.packed(dt, substeps, n)  # validates the delay against dt and the run
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    noise_seed = 0 if seed is None else int(seed)
    t = np.arange(n + 1) * dt
    d = sample_disturbance(disturbance, t[:-1])
    name, cparams = controller_info(controller)
    settings = {
        "method": "rk4",
        "dt": dt,
        "substeps": int(substeps),
        "t_final": float(n * dt),
        "u_max": u_max,
        "track_limit": track_limit,
    }
    if realism is not None and not realism.is_ideal:
        settings["realism"] = realism.to_dict()

    use_compiled = False
    if method != "numpy":
        from . import engine  # noqa: PLC0415  (imports numba lazily)

        use_compiled = engine.supports(controller)
        if method == "compiled" and not use_compiled:
            raise ValueError("method='compiled' needs one of dipc's controllers (or None)")
    if use_compiled:
        from . import engine

        xs, us, ucs, code, n_ok, ys = engine.simulate_one(
            controller, x, params, n, dt, substeps, d, u_max, track_limit, realism, noise_seed
        )
        settings["engine"] = "compiled"
    else:
        xs, us, ucs, code, n_ok, ys = _simulate_numpy(
            controller, x, params, n, dt, substeps, d, u_max, track_limit, realism, noise_seed
        )
        settings["engine"] = "numpy"
    status, message = _STATUS_OF_CODE[code]
    if code == 0:
        message = f"completed {n} control periods"
    t_fail = None if code == 0 else float(t[n_ok])
    last = n_ok + 1
    return SimResult(
        t=t[:last],
        x=xs[:last],
        u=us[:last],
        u_cmd=ucs[:last],
        status=status,
        message=message,
        t_fail=t_fail,
        controller=name,
        controller_params=cparams,
        params=params,
        settings=settings,
        seed=seed,
        y=None if ys is None else ys[:last],
    )


_STATUS_OF_CODE = {
    0: (STATUS_OK, ""),
    1: (STATUS_FELL, "a pendulum fell beyond pi/2 from upright"),
    2: (STATUS_FELL, "the cart left the track"),
    3: (STATUS_DIVERGED, "state became non-finite"),
}


def _code(x, track_limit) -> int:
    """:func:`dipc.kernels.failure_code`, shared with the engine."""
    return kernels.failure_code(x, -1.0 if track_limit is None else track_limit)


def _rk4_step(x, u, P, h):
    """One RK4 step (:func:`dipc.kernels.rk4_step`, shared with the engine) as an array."""
    return np.array(kernels.rk4_step(x, u, P, h))


class _Loop:
    """The non-ideal parts of the numpy loop (the same kernels, in the same order, as
    :func:`dipc.engine.single.run_one`): the sensor with its delay buffer, and the actuator."""

    def __init__(self, realism, x, n, dt, substeps, seed):
        self.rp = realism.packed(dt, substeps, n)
        self.act = self.rp[kernels.RL_ACT] != 0.0
        self.sens = self.rp[kernels.RL_SENSE] != 0.0
        self.nd = int(self.rp[kernels.RL_DELAY])
        self.buf = np.empty((self.nd + 1, 6))
        self.mem = kernels.sense_init(x)
        self.dt = dt
        with np.errstate(over="ignore"):  # SplitMix64's uint64 arithmetic wraps by design
            self.sseed = kernels.sensor_seed(np.uint64(seed))
        self.u_state = 0.0  # the applied force before the first command: at rest

    def observe(self, k, x):
        """What the controller sees at sample ``k``: the measurement of sample ``max(k - d, 0)``."""
        if not self.sens:
            return x
        with np.errstate(over="ignore"):
            y, self.mem = kernels.sense(x, k, self.dt, self.rp, self.sseed, self.mem)
        self.buf[k % (self.nd + 1)] = y
        return self.buf[max(k - self.nd, 0) % (self.nd + 1)].copy()

    def forces(self, ucmd, h):
        """The applied force at the stage times ``0, h/2, h`` of one RK4 step (and the state after)."""
        rp = self.rp
        u1 = self.u_state
        u2 = kernels.actuator_at(u1, ucmd, 0.5 * h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EH])
        u4 = kernels.actuator_at(u1, ucmd, h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EF])
        self.u_state = u4
        return u1, u2, u4


#: The sensor and actuator state of the numpy loop, public for drivers that step the loop one
#: period at a time with the same kernels (the Gymnasium environment, :mod:`dipc.gym`).
RealismLoop = _Loop


def _simulate_numpy(controller, x, params, n, dt, substeps, d, u_max, track_limit, realism=None, seed=0):
    """Reference Python loop. Returns ``(xs, u, u_cmd, code, k_last, y)`` (``y``: the measured
    states the controller saw, or None without a sensor effect)."""
    P = params.as_array()
    F = params.friction() if params.has_friction else None
    real = None if realism is None or realism.is_ideal else _Loop(realism, x, n, dt, substeps, seed)
    act = real is not None and real.act
    xs = np.empty((n + 1, 6))
    us = np.empty(n + 1)
    ucs = np.empty(n + 1)
    ys = np.full((n + 1, 6), np.nan) if real is not None and real.sens else None
    xs[0] = x
    h = dt / substeps
    code = _code(x, track_limit)
    if code:
        us[0] = ucs[0] = 0.0
        return xs, us, ucs, code, 0, ys
    umax = -1.0 if u_max is None else u_max
    for k in range(n):
        tk = k * dt
        y = x if real is None else real.observe(k, x)
        if ys is not None:
            ys[k] = y
        uc = 0.0 if controller is None else float(controller(tk, y.copy()))
        ucmd = kernels.saturate(uc, umax)
        if act:  # the force lags the command; the disturbance adds to the applied force
            dist = 0.0 + d[k]
            ua = real.u_state + dist
        else:
            ua = ucmd + d[k]
        ucs[k] = uc
        us[k] = ua
        if not math.isfinite(ua):
            xs[k + 1] = np.nan
            us[k + 1] = ua
            ucs[k + 1] = uc
            return xs, us, ucs, 3, k + 1, ys
        for _ in range(substeps):
            if act:
                u1, u2, u4 = real.forces(ucmd, h)
                x = np.array(kernels.rk4_step3(x, u1 + dist, u2 + dist, u4 + dist, P, F, h))
            else:
                x = np.array(kernels.rk4_step3(x, ua, ua, ua, P, F, h))
        xs[k + 1] = x
        code = _code(x, track_limit)
        if code:
            us[k + 1] = ua
            ucs[k + 1] = uc
            return xs, us, ucs, code, k + 1, ys
    y = x if real is None else real.observe(n, x)
    if ys is not None:
        ys[n] = y
    uc = 0.0 if controller is None else float(controller(n * dt, y.copy()))
    ua = real.u_state if act else kernels.saturate(uc, umax)
    ucs[n] = uc
    us[n] = ua + (d[-1] if n > 0 else 0.0)
    return xs, us, ucs, 0, n, ys


def simulate_reference(
    controller: Callable[[float, np.ndarray], float] | None,
    x0,
    *,
    params: DIPCParams | None = None,
    t_final: float = 1.0,
    dt: float = 1e-3,
    disturbance=None,
    u_max: float | None = None,
    rtol: float = 1e-12,
    atol: float = 1e-12,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """High-accuracy reference: the same ZOH loop, each period integrated by DOP853.

    Uses :func:`dipc.model.dynamics` (matrix form, ``numpy.linalg.solve``) as the vector field,
    an implementation independent of the kernels' Cholesky solve.

    Returns
    -------
    t : ndarray, shape (n+1,)
    x : ndarray, shape (n+1, 6)
    """
    from scipy.integrate import solve_ivp  # noqa: PLC0415  (kept out of `import dipc`)

    from .model import dynamics

    params = DIPCParams() if params is None else params
    x = as_state(x0, "x0")
    n = _check_settings(t_final, dt, 1, u_max, None)
    t = np.arange(n + 1) * dt
    d = sample_disturbance(disturbance, t[:-1])
    xs = np.empty((n + 1, 6))
    xs[0] = x
    for k in range(n):
        uc = 0.0 if controller is None else float(controller(t[k], x.copy()))
        ua = (uc if u_max is None else min(max(uc, -u_max), u_max)) + d[k]
        sol = solve_ivp(
            lambda _t, y, ua=ua: dynamics(y, ua, params), (t[k], t[k + 1]), x, method="DOP853", rtol=rtol, atol=atol
        )
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at t={t[k]}: {sol.message}")
        x = sol.y[:, -1]
        xs[k + 1] = x
    return t, xs
