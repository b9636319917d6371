"""The swing-up as a nonlinear program: Hermite-Simpson collocation on dipc's own model equations.

The vector field is :func:`dipc.kernels.derivative_t`, the function the compiled engine and the
numpy loop step with, evaluated on CasADi symbols (its arithmetic is plain Python; only the sines
and cosines are CasADi's), so the plan and the simulator cannot disagree on the physics (tested
against :func:`dipc.dynamics`).  The design model's viscous friction is in the plan; Coulomb
friction is not smooth and is refused.

Discretisation (separated Hermite-Simpson, ``N`` segments of ``h = T / N``): states and force at
the ``N + 1`` nodes and the ``N`` midpoints,

    x_m = (x_k + x_k+1) / 2 + h / 8 (f_k - f_k+1)
    x_k+1 - x_k = h / 6 (f_k + 4 f_m + f_k+1)

with ``|x0| <= track_limit`` and ``|u| <= u_max`` at every point and, with a slew limit,
``|u_j+1 - u_j| <= du_max h / 2`` between successive points.  Objective ``time``: ``T`` plus
``1e-3 T mean(u^2) / u_max^2`` (a small effort term that makes the bang-bang optimum unique
between switches); ``effort``: ``mean(u^2) / u_max^2`` at a fixed ``T``.  The variables are
scaled to order one (the track, ``pi``, ``10 rad/s``, ``u_max``) before IPOPT sees them.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..kernels import derivative_t
from ..params import DIPCParams

__all__ = ["casadi_dynamics", "Collocation", "Solution", "EFFORT_WEIGHT"]

#: Weight of the effort term in the minimum-time objective (see the module docstring).
EFFORT_WEIGHT = 1e-3


def _casadi():
    try:
        import casadi  # noqa: PLC0415  (an optional extra: dipc[swingup])
    except ImportError:
        raise ImportError("the swing-up planner needs CasADi: pip install 'dipc[swingup]'") from None
    return casadi


def casadi_dynamics(params: DIPCParams):
    """``f(x, u)`` as a :class:`casadi.Function` (6 + 1 -> 6) of the plant ``params`` with its viscous
    friction; a Coulomb coefficient is a ``ValueError`` (not smooth: the planner leaves it out)."""
    ca = _casadi()
    F = None
    if params.has_friction:
        F = tuple(float(v) for v in params.friction())
        if any(F[3:]):
            raise ValueError("model: the swing-up planner takes viscous friction only (cf0, cf1, cf2 must be 0)")
    x = ca.SX.sym("x", 6)
    u = ca.SX.sym("u")
    P = tuple(float(v) for v in params.as_array())
    s1, c1, s2, c2 = ca.sin(x[2]), ca.cos(x[2]), ca.sin(x[4]), ca.cos(x[4])
    xs = [x[i] for i in range(6)]
    dx = derivative_t(xs, u, P, s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2, F)
    return ca.Function("f", [x, u], [ca.vertcat(*dx)])


@dataclass(frozen=True)
class Solution:
    """One solve: ``T`` [s], the nodes and midpoints ``t`` (2N+1), states ``x`` (2N+1, 6), force ``u``
    (2N+1), IPOPT's ``status`` and whether it ``converged``, the wall time [s] and the largest
    collocation ``defect`` (in the scaled variables)."""

    T: float
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    status: str
    converged: bool
    wall_s: float
    defect: float
    label: str = ""


class Collocation:
    """The NLP for one set of limits, built once and solved from several initial guesses."""

    def __init__(self, params, start, goal, *, u_max, track_limit, du_max=None, objective="time",
                 duration=None, segments=60, tol=1e-8, max_iter=1000, verbose=False):  # fmt: skip
        ca = _casadi()
        self.N, self.start, self.goal = int(segments), np.asarray(start, float), np.asarray(goal, float)
        self.objective, self.u_max, self.track = objective, float(u_max), float(track_limit)
        M = 2 * self.N + 1
        self.scale = np.array([self.track, 10.0 * self.track, math.pi, 10.0, math.pi, 10.0])
        opti = ca.Opti()
        Z = opti.variable(6, M)  # scaled states at nodes (even columns) and midpoints (odd)
        V = opti.variable(1, M)  # scaled force
        T = opti.variable() if objective == "time" else float(duration)
        S = ca.DM(self.scale)
        X = ca.repmat(S, 1, M) * Z
        U = self.u_max * V
        f = casadi_dynamics(params).map(M)
        Fx = f(X, U) / ca.repmat(S, 1, M)  # scaled derivatives
        h = T / self.N
        k, m, k1 = slice(0, M - 1, 2), slice(1, M, 2), slice(2, M, 2)
        opti.subject_to(Z[:, m] == (Z[:, k] + Z[:, k1]) / 2 + h / 8 * (Fx[:, k] - Fx[:, k1]))
        opti.subject_to(Z[:, k1] - Z[:, k] == h / 6 * (Fx[:, k] + 4 * Fx[:, m] + Fx[:, k1]))
        opti.subject_to(Z[:, 0] == self.start / self.scale)
        opti.subject_to(Z[:, M - 1] == self.goal / self.scale)
        opti.subject_to(opti.bounded(-1.0, Z[0, :], 1.0))
        opti.subject_to(opti.bounded(-1.0, V, 1.0))
        if du_max is not None:
            step = float(du_max) / self.u_max * h / 2
            opti.subject_to(opti.bounded(-step, V[:, 1:] - V[:, :-1], step))
        w = np.ones(M) * 2.0
        w[1::2], w[0], w[-1] = 4.0, 1.0, 1.0  # Simpson weights: mean(u^2) = sum(w v^2) / (6 N)
        effort = ca.dot(ca.DM(w), (V * V).T) / (6 * self.N)
        if objective == "time":
            opti.subject_to(opti.bounded(0.2, T, 20.0))
            opti.minimize(T + EFFORT_WEIGHT * T * effort)
        else:
            opti.minimize(effort)
        plugin = {"expand": True, "print_time": False}
        solver = {"tol": tol, "max_iter": int(max_iter), "print_level": 5 if verbose else 0, "sb": "yes"}
        opti.solver("ipopt", plugin, solver)
        self._opti, self._Z, self._V, self._T, self._Fx = opti, Z, V, T, Fx

    def solve(self, guess_t, guess_x, guess_u, T0, label="") -> Solution:
        """Solve from a guess at the ``2N + 1`` points (``guess_x`` (2N+1, 6), ``guess_u`` (2N+1))."""
        opti = self._opti
        opti.set_initial(self._Z, (np.asarray(guess_x) / self.scale).T)
        opti.set_initial(self._V, np.clip(np.asarray(guess_u) / self.u_max, -1, 1)[None, :])
        if self.objective == "time":
            opti.set_initial(self._T, float(T0))
        t0 = time.perf_counter()
        try:
            sol = opti.solve()
            ok, get = True, sol.value
        except RuntimeError:
            ok, get = False, opti.debug.value
        wall = time.perf_counter() - t0
        status = str(opti.stats().get("return_status", "unknown"))
        T = float(get(self._T)) if self.objective == "time" else float(self._T)
        Z = np.array(get(self._Z)).reshape(6, -1)
        x = (Z.T * self.scale).copy()
        u = np.array(get(self._V)).reshape(-1) * self.u_max
        defect = self._defect(get)
        t = np.linspace(0.0, T, 2 * self.N + 1)
        return Solution(T, t, x, u, status, ok and status == "Solve_Succeeded", wall, defect, label)

    def _defect(self, get) -> float:
        g = np.array(get(self._opti.g)).reshape(-1)
        lo = np.array(get(self._opti.lbg)).reshape(-1)
        hi = np.array(get(self._opti.ubg)).reshape(-1)
        return float(np.max(np.maximum(lo - g, 0.0) + np.maximum(g - hi, 0.0), initial=0.0))
