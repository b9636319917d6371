"""The swing-up as one controller: a planned trajectory tracked by a time-varying LQR, then a catch.

The plan is a force and a state at every control period (``plan.csv`` of ``dipc swingup``, columns
:data:`PLAN_COLUMNS`, or arrays).  The tracking gains come from the finite-horizon discrete
Riccati recursion along the plan (:func:`tvlqr`): the design model linearised at each sample,
discretised with a zero-order hold at the plan's period, weights ``Q``, ``R`` of dipc's LQR
(:data:`dipc.controllers.lqr.DEFAULT_Q`, ``DEFAULT_R``), ending in the upright's discrete
Riccati solution.  The catch (``lqr``, ``dbsmc`` or ``smc``, designed on the same model) takes
over from the plan's last sample on, or earlier where ``w' S w <= level`` (``w``: the state with
its angles modulo 2 pi; ``S``: the continuous Riccati solution of the catch LQR); ``level`` is
the largest whose ellipsoid keeps both angles within ``catch_angle`` of upright.  The law is
:func:`dipc.kernels.swingup_law`; the whole manoeuvre runs in the compiled engine like any law::

    dipc simulate --controller swingup --set plan=plan.csv --task swingup --phi1 3.14159 --phi2 3.14159
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numba
import numpy as np
import scipy.linalg

from .. import kernels
from ..tables import STATE_NAMES
from .base import ControllerBase, ParamSpec
from .law import Law, python_function
from .lqr import DEFAULT_Q, DEFAULT_R, LQR

__all__ = [
    "SwingUp",
    "CATCHES",
    "PLAN_COLUMNS",
    "read_plan",
    "write_plan",
    "tvlqr",
    "jacobians",
    "catch_set",
    "catch_law",
    "make_catcher",
]

#: The stabilisers the swing-up hands over to, by their code in the parameter vector.
CATCHES = ("lqr", "dbsmc", "smc")
#: The columns of a plan file: time [s], the state (paper order), the force [N].
PLAN_COLUMNS = ("t", *STATE_NAMES, "u")


def read_plan(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, x, u)`` of a plan CSV (:data:`PLAN_COLUMNS`, a uniform time grid from 0); ``ValueError`` naming ``plan``."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"plan: no file {path}")
    with open(p, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    if tuple(header) != PLAN_COLUMNS:
        raise ValueError(f"plan: {path} must have the columns {','.join(PLAN_COLUMNS)}, got {','.join(header)}")
    try:
        data = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise ValueError(f"plan: {path} is not numeric: {exc}") from None
    return check_plan(data[:, 0], data[:, 1:7], data[:, 7])


def write_plan(path, t, x, u) -> None:
    """Write a plan CSV (:data:`PLAN_COLUMNS`, full precision)."""
    data = np.column_stack([t, x, u])
    np.savetxt(path, data, delimiter=",", header=",".join(PLAN_COLUMNS), comments="", fmt="%.17g")


def check_plan(t, x, u):
    """The plan's arrays checked: at least 2 samples, finite, ``t`` uniform from 0."""
    t, x, u = (np.array(a, dtype=np.float64) for a in (t, x, u))
    if t.ndim != 1 or t.size < 2 or x.shape != (t.size, 6) or u.shape != (t.size,):
        raise ValueError(f"plan: needs t (M,), x (M, 6), u (M,) with M >= 2, got {t.shape}, {x.shape}, {u.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
        raise ValueError("plan: not finite")
    dt = t[1] - t[0]
    if t[0] != 0.0 or dt <= 0 or np.max(np.abs(np.diff(t) - dt)) > 1e-9 * max(1.0, t[-1]):
        raise ValueError("plan: t must start at 0 and step uniformly")
    return t, x, u


def catch_set(model, catch_angle: float) -> tuple[np.ndarray, float]:
    """``(S, level)`` where a swing-up hands over: ``S`` the Riccati solution of dipc's LQR on
    ``model`` and the largest ``level`` whose ellipsoid ``w' S w <= level`` keeps both angles within
    ``catch_angle`` [rad] (``max |w_i| = sqrt(level (S^-1)_ii)`` on the ellipsoid)."""
    S = LQR(model=model).design.S
    Si = np.linalg.inv(S)
    return S, float(min(catch_angle**2 / Si[i, i] for i in (2, 4)))


def _field(X, U, model) -> np.ndarray:
    """``F(x, u)`` (M, 6) of the samples ``X`` (M, 6), ``U`` (M,): the kernels' own arithmetic on arrays
    (sample by sample where the model has Coulomb friction, whose kernel is scalar)."""
    P = model.as_array()
    F = model.friction() if model.has_friction else None
    if F is not None and np.any(F[3:] != 0.0):
        return np.array([kernels.derivative_f(tuple(x), float(u), P, F) for x, u in zip(X, U)])
    s1, c1, s2, c2 = np.sin(X[:, 2]), np.cos(X[:, 2]), np.sin(X[:, 4]), np.cos(X[:, 4])
    cols = tuple(X[:, i] for i in range(6))
    out = kernels.derivative_t(cols, U, P, s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2, F)
    return np.column_stack([np.broadcast_to(np.asarray(v, dtype=np.float64), U.shape) for v in out])


def jacobians(X, U, model, h: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` ((M, 6, 6), (M, 6, 1)) of ``x_dot = F(x, u)`` of ``model`` at the samples ``(X, U)``
    ((M, 6), (M,)), by central differences of the kernels."""
    X = np.atleast_2d(np.asarray(X, dtype=np.float64))
    U = np.atleast_1d(np.asarray(U, dtype=np.float64))
    A = np.empty((X.shape[0], 6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        A[:, :, j] = (_field(X + e, U, model) - _field(X - e, U, model)) / (2 * h)
    B = ((_field(X, U + h, model) - _field(X, U - h, model)) / (2 * h))[:, :, None]
    return A, B


def _zoh(A, B, dt):
    """The zero-order-hold discretisation of each ``(A, B)`` (stacked) at period ``dt``."""
    M = np.zeros(A.shape[:-2] + (7, 7))
    M[..., :6, :6], M[..., :6, 6:] = A, B
    E = scipy.linalg.expm(M * dt)
    return E[..., :6, :6], E[..., :6, 6:]


def tvlqr(x, u, dt, model, Q=DEFAULT_Q, R=DEFAULT_R) -> np.ndarray:
    """Gains ``K`` (M, 6) of the finite-horizon discrete LQR along the plan ``(x, u)`` at period ``dt``,
    ending in the upright's discrete Riccati solution (``u_k = u_ref,k - K_k (x_k - x_ref,k)``)."""
    Qm, Rm = np.diag(np.asarray(Q, float)), np.array([[float(R)]])
    A0, B0 = _zoh(*jacobians(np.zeros(6), 0.0, model), dt)
    S = scipy.linalg.solve_discrete_are(A0[0], B0[0], Qm, Rm)
    Ads, Bds = _zoh(*jacobians(x, u, model), dt)
    K = np.empty((x.shape[0], 6))
    for k in range(x.shape[0] - 1, -1, -1):
        Ad, Bd = Ads[k], Bds[k]
        BS = Bd.T @ S
        Kk = np.linalg.solve(Rm + BS @ Bd, BS @ Ad)
        K[k] = Kk[0]
        S = Qm + Ad.T @ S @ (Ad - Bd @ Kk)
        S = 0.5 * (S + S.T)
    return K


@dataclass(frozen=True)
class SwingUp(ControllerBase):
    """Plan tracking by a time-varying LQR, then a catch (see the module docstring)."""

    name: ClassVar[str] = "swingup"
    description: ClassVar[str] = "swing-up: a plan (dipc swingup) tracked by a time-varying LQR, then a catch"
    law: ClassVar[Law] = Law(kernels.swingup_law, name="swingup", description="plan tracking, then a catch")
    specs: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("plan", "", "plan CSV of dipc swingup (t, the state, u at the control period)", kind="text"),
        ParamSpec("catch", "", "stabiliser after the plan: lqr, dbsmc, smc, or a law (file.py:attr)", kind="text"),
        ParamSpec("catch_angle", "rad", "the catch takes over inside the LQR level set within this angle"),
    )

    plan: str | None = None
    trajectory: tuple = field(default=(), compare=False, repr=False)
    catch: Any = "lqr"
    catch_angle: float = 0.2
    catch_settings: tuple = ()
    gains: np.ndarray = field(init=False, default=None, compare=False, repr=False)
    _catcher: Any = field(init=False, default=None, compare=False, repr=False)

    def _validate(self) -> None:
        if not (np.isfinite(self.catch_angle) and 0 < self.catch_angle <= np.pi / 2):
            raise ValueError(f"catch_angle must be in (0, pi/2] rad, got {self.catch_angle!r}")
        settings = tuple(sorted(dict(self.catch_settings).items()))
        object.__setattr__(self, "catch_settings", settings)
        object.__setattr__(self, "_catcher", make_catcher(self.catch, dict(settings), self.model))
        if self.catch not in CATCHES:
            object.__setattr__(self, "law", catch_law(self._catcher.law))
        if self.trajectory:
            traj = check_plan(*self.trajectory)
        elif self.plan is not None:
            traj = read_plan(self.plan)
        else:
            raise ValueError("plan: the swing-up needs its plan (plan=plan.csv of dipc swingup, or trajectory=)")
        object.__setattr__(self, "trajectory", traj)
        t, x, u = traj
        object.__setattr__(self, "gains", tvlqr(x, u, t[1] - t[0], self.model))

    def catcher(self):
        """The stabiliser after the plan (for a name, designed on the same model)."""
        return self._catcher

    @property
    def catch_name(self) -> str:
        """The catch as records name it: ``lqr``, ``dbsmc``, ``smc``, or the user's law's name."""
        return self.catch if isinstance(self.catch, str) else str(getattr(self._catcher, "name", self.catch))

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state.pop("law", None)  # a composition of functions: rebuilt from the catch where unpickled
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        if self.catch not in CATCHES:
            object.__setattr__(self, "law", catch_law(self._catcher.law))

    def level(self) -> tuple[np.ndarray, float]:
        """``(S, level)`` of the switch (:func:`catch_set`)."""
        return catch_set(self.model, self.catch_angle)

    def _pack(self) -> np.ndarray:
        t, x, u = self.trajectory
        c = self.catcher().packed()
        S, level = self.level()
        code = CATCHES.index(self.catch) if self.catch in CATCHES else len(CATCHES)
        head = [t.size, t[1] - t[0], float(code), level, c.size]
        return np.concatenate([np.array(head, float), S.reshape(-1), c, x.reshape(-1), u, self.gains.reshape(-1)])

    @property
    def duration(self) -> float:
        """The plan's length [s]."""
        return float(self.trajectory[0][-1])

    def params_dict(self) -> dict[str, Any]:
        return {
            "plan": self.plan,
            "catch": self.catch_name,
            **({"catch_settings": dict(self.catch_settings)} if self.catch_settings else {}),
            "catch_angle": self.catch_angle,
            "plan_duration": self.duration,
            "plan_samples": int(self.trajectory[0].size),
            "model": self.model.to_dict(),
        }

    def gain_at_upright(self) -> np.ndarray:
        """The catch's gain (the law at the upright, after the plan)."""
        return self.catcher().gain_at_upright()

    @classmethod
    def from_settings(cls, settings: dict[str, str], model=None) -> SwingUp:
        """``--set plan=FILE``, ``catch=NAME`` (``lqr``, ``dbsmc``, ``smc``, a registered controller or
        ``file.py:attr``), ``catch_angle=RAD`` and ``catch.PARAM=VALUE`` (the catch's own parameters)."""
        valid = {s.name for s in cls.specs}
        catch_settings = {k[len("catch.") :]: v for k, v in settings.items() if k.startswith("catch.")}
        for key in settings:
            if key not in valid and not key.startswith("catch."):
                raise ValueError(
                    f"unknown parameter {key!r} for controller 'swingup'; valid: {', '.join(sorted(valid))}, catch.PARAM"
                )
        kw: dict[str, Any] = {k: str(settings[k]) for k in ("plan", "catch") if k in settings}
        if "catch_angle" in settings:
            try:
                kw["catch_angle"] = float(settings["catch_angle"])
            except ValueError:
                raise ValueError(f"catch_angle must be a number, got {settings['catch_angle']!r}") from None
        if model is not None:
            kw["model"] = model
        return cls(catch_settings=tuple(catch_settings.items()), **kw)


def make_catcher(catch, settings: dict | None = None, model=None):
    """The catch controller of a swing-up: a name made on ``model`` with ``settings``, or a controller
    given as it is; ``ValueError`` naming ``catch``."""
    from .registry import make_controller  # noqa: PLC0415  (the registry imports this module)

    settings = dict(settings or {})
    if isinstance(catch, str):
        if catch in ("swingup", "energy"):
            raise ValueError(f"catch: {catch!r} is a swing-up, not a stabiliser")
        if catch in CATCHES and settings:
            raise ValueError(f"catch: the built-in {catch!r} takes no parameters here (use a law of your own)")
        try:
            return make_controller(catch, settings, model)
        except ValueError as exc:
            raise ValueError(f"catch: {exc}") from None
    if settings:
        raise ValueError("catch: parameters (catch_settings) are for a catch given by name")
    law = getattr(catch, "law", None)
    if not isinstance(law, Law) or not callable(getattr(catch, "packed", None)):
        raise ValueError(f"catch: must be a name or a dipc controller (with .law and .packed()), got {catch!r}")
    return catch


@functools.lru_cache(maxsize=64)
def catch_law(law: Law) -> Law:
    """The swing-up's law with ``law`` as its catch (:func:`dipc.kernels.swingup_law_with`): compiled
    with the catch inlined where ``law`` compiles, on the numpy path with the catch's Python function;
    its :attr:`~dipc.Law.key` includes the catch's."""
    py = kernels.swingup_law_with(python_function(law.fn))
    name, description = f"swingup+{law.name}", f"plan tracking, then the catch {law.name}"
    if not law.jit:
        return Law(py, name=name, description=description, jit=False, parts=(law,))
    compiled = law.fn if isinstance(law.fn, numba.core.registry.CPUDispatcher) else numba.njit(law.fn)
    fn = kernels.swingup_law_with(compiled)
    fn.py_func = py  # what python_function(fn) gives: the numpy path runs the catch's own Python
    return Law(fn, name=name, description=description, parts=(law,))
