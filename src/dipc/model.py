"""The DIPC model in matrix form (paper eq. 7-9): the readable numpy path.

State ``x = (x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)`` [m, m/s, rad, rad/s, rad, rad/s],
generalised coordinates ``q = (x0, phi1, phi2)``.  Angles are absolute, measured from the
upward vertical, positive when the pendulum leans towards +x (the direction of positive cart
motion and of positive force ``u``).  See ``docs/model.md`` for the convention table.

Every entry of D, C and G comes from :mod:`dipc.kernels` and the friction from
:mod:`dipc.kernels.friction`, the single definitions shared with the compiled engine; this module
assembles the matrices and solves with :func:`numpy.linalg.solve`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import kernels
from .kernels import friction
from .params import COULOMB_V0, COULOMB_W, DIPCParams
from .tables import STATE_NAMES, STATE_UNITS

__all__ = [
    "STATE_NAMES",
    "STATE_UNITS",
    "UPRIGHT",
    "mass_matrix",
    "coriolis_matrix",
    "gravity_vector",
    "input_matrix",
    "friction_vector",
    "friction_slope",
    "accelerations",
    "affine_terms",
    "dynamics",
    "energy",
    "power_input",
    "dissipated_power",
    "linearize",
    "controllability_matrix",
    "as_state",
]

FloatArray = NDArray[np.float64]

#: The upright equilibrium (cart at the origin).
UPRIGHT: FloatArray = np.zeros(6)
UPRIGHT.setflags(write=False)


def as_state(x, name: str = "x") -> FloatArray:
    """Coerce to a finite float64 state of shape (6,), or raise ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 6 real numbers in the order {STATE_NAMES}, got {x!r}") from None
    if arr.shape != (6,):
        raise ValueError(f"{name} must have shape (6,) in the order {STATE_NAMES}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"all components of {name} must be finite, got {arr.tolist()}")
    return arr


def mass_matrix(phi1: float, phi2: float, params: DIPCParams) -> FloatArray:
    """Inertia matrix D(phi) of eq. (7), shape (3, 3), symmetric positive definite [kg, kg m, kg m^2]."""
    d11, d12, d13, d22, d23, d33 = kernels.mass_entries(phi1, phi2, params.as_array())
    return np.array([[d11, d12, d13], [d12, d22, d23], [d13, d23, d33]])


def coriolis_matrix(phi1: float, phi1_dot: float, phi2: float, phi2_dot: float, params: DIPCParams) -> FloatArray:
    """Coriolis/centrifugal matrix C(phi, phi_dot) of eq. (7), shape (3, 3)."""
    c12, c13, c23, c32 = kernels.coriolis_entries(phi1, phi1_dot, phi2, phi2_dot, params.as_array())
    return np.array([[0.0, c12, c13], [0.0, 0.0, c23], [0.0, c32, 0.0]])


def gravity_vector(phi1: float, phi2: float, params: DIPCParams) -> FloatArray:
    """Gravity vector G(phi) of eq. (7), shape (3,) [N, N m, N m]."""
    G2, G3 = kernels.gravity_entries(phi1, phi2, params.as_array())
    return np.array([0.0, G2, G3])


def input_matrix() -> FloatArray:
    """H = (1, 0, 0)^T of eq. (7): the force acts on the cart coordinate only."""
    return np.array([1.0, 0.0, 0.0])


def friction_vector(x, params: DIPCParams) -> FloatArray:
    """Generalized friction forces ``Q_f = (Q0, Q1, Q2)`` at the state ``x``, shape (3,) [N, N m, N m].

    ``Q_f = (-F0, T2 - T1, -T2)`` with ``F0`` the cart's friction, ``T1`` joint 1's on ``phi1_dot``
    and ``T2`` joint 2's on ``phi2_dot - phi1_dot`` (:func:`dipc.kernels.friction.friction_forces`,
    ``docs/model.md`` section 6).  Zero for the paper's frictionless plant.
    """
    x = np.asarray(x, dtype=np.float64)
    return np.array(friction.friction_forces(x[1], x[3], x[5], params.friction()))


def friction_slope(params: DIPCParams) -> FloatArray:
    """``B_f = -dQ_f/dq_dot`` at rest, shape (3, 3): the viscous coefficients plus the slopes
    ``cf / v_s`` of the regularised Coulomb friction, ``[[b0', 0, 0], [0, b1' + b2', -b2'], [0, -b2', b2']]``."""
    c0 = params.b0 + params.cf0 / COULOMB_V0
    c1 = params.b1 + params.cf1 / COULOMB_W
    c2 = params.b2 + params.cf2 / COULOMB_W
    return np.array([[c0, 0.0, 0.0], [0.0, c1 + c2, -c2], [0.0, -c2, c2]])


def _bias(x, params: DIPCParams) -> FloatArray:
    """``-C q_dot - G + Q_f``: everything on the right of ``D q_ddot = ... + H u`` but the force."""
    qd = x[[1, 3, 5]]
    C = coriolis_matrix(x[2], x[3], x[4], x[5], params)
    G = gravity_vector(x[2], x[4], params)
    return -C @ qd - G + friction_vector(x, params)


def accelerations(x, u: float, params: DIPCParams) -> FloatArray:
    """``q_ddot = (x0_ddot, phi1_ddot, phi2_ddot)`` from eq. (8), by a linear solve.

    Solves ``D q_ddot = H u - C q_dot - G + Q_f`` (``Q_f``: :func:`friction_vector`, zero without
    friction); no inverse is formed.
    """
    x = np.asarray(x, dtype=np.float64)
    D = mass_matrix(x[2], x[4], params)
    return np.linalg.solve(D, input_matrix() * u + _bias(x, params))


def affine_terms(x, params: DIPCParams) -> tuple[FloatArray, FloatArray]:
    """``(f, g)`` of eq. (9), each shape (3,): ``q_ddot = f(x) + g(x) u``.

    ``f = D^{-1}(-C q_dot - G + Q_f)`` and ``g = D^{-1} H``, from one solve with two right-hand
    sides.  ``g[2]`` is the paper's ``g2(x)`` [rad/s^2 per N], which the DB-SMC divides by.
    """
    x = np.asarray(x, dtype=np.float64)
    D = mass_matrix(x[2], x[4], params)
    rhs = np.column_stack([_bias(x, params), input_matrix()])
    sol = np.linalg.solve(D, rhs)
    return sol[:, 0], sol[:, 1]


def dynamics(x, u: float, params: DIPCParams) -> FloatArray:
    """State derivative ``x_dot = F(x, u)`` of eq. (9), shape (6,), paper order.

    Parameters
    ----------
    x : array_like, shape (6,)
        ``(x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)`` [m, m/s, rad, rad/s, rad, rad/s].
    u : float
        Force on the cart [N].
    params : DIPCParams
        Plant parameters.

    Returns
    -------
    numpy.ndarray, shape (6,)
        ``(x0_dot, x0_ddot, phi1_dot, phi1_ddot, phi2_dot, phi2_ddot)``.

    Examples
    --------
    >>> import numpy as np, dipc
    >>> dipc.model.dynamics(np.zeros(6), 0.0, dipc.DIPCParams())
    array([0., 0., 0., 0., 0., 0.])
    """
    x = np.asarray(x, dtype=np.float64)
    qdd = accelerations(x, u, params)
    return np.array([x[1], qdd[0], x[3], qdd[1], x[5], qdd[2]])


def energy(x, params: DIPCParams) -> float:
    """Total mechanical energy ``T + V`` [J] (``V = 0`` at pivot height): :func:`dipc.kernels.energy`,
    the one definition (``T = q_dot^T D q_dot / 2``, ``V = g (rho2 cos phi1 + rho3 cos phi2)``)."""
    return float(kernels.energy(np.asarray(x, dtype=np.float64), params.as_array()))


def power_input(x, u: float) -> float:
    """Power delivered by the cart force, ``u * x0_dot`` [W].

    ``dE/dt = power_input(x, u) - dissipated_power(x, params)`` (``docs/model.md``, section 7).
    """
    return float(u * np.asarray(x, dtype=np.float64)[1])


def dissipated_power(x, params: DIPCParams) -> float:
    """Power taken out by friction, ``-Q_f . q_dot >= 0`` [W] (:func:`dipc.kernels.friction.dissipated_power`)."""
    x = np.asarray(x, dtype=np.float64)
    return float(friction.dissipated_power(x[1], x[3], x[5], params.friction()))


def linearize(params: DIPCParams) -> tuple[FloatArray, FloatArray]:
    """Analytic linearization ``x_dot = A x + B u`` about the upright equilibrium.

    At upright ``C = 0`` to first order, ``dG/dphi = -g diag(0, rho2, rho3)`` and the friction's
    derivative is ``dQ_f/dq_dot = -B_f`` (:func:`friction_slope`: the viscous coefficients and the
    Coulomb slopes ``cf / v_s``), so ``q_ddot = D0^{-1}(g diag(0, rho2, rho3) q - B_f q_dot + H u)``
    with ``D0 = D(0, 0)``: friction enters the velocity columns of ``A``.

    Returns
    -------
    A : numpy.ndarray, shape (6, 6)
    B : numpy.ndarray, shape (6, 1)
        Both in the paper's state order.
    """
    _, rho2, rho3, _, _, _ = params.rho
    D0 = mass_matrix(0.0, 0.0, params)
    Kq = params.g * np.diag([0.0, rho2, rho3])
    M = np.linalg.solve(D0, np.column_stack([Kq, -friction_slope(params), input_matrix()]))
    Aq, Av, Bq = M[:, :3], M[:, 3:6], M[:, 6]
    A = np.zeros((6, 6))
    B = np.zeros((6, 1))
    for i in range(3):
        A[2 * i, 2 * i + 1] = 1.0
        for j in range(3):
            A[2 * i + 1, 2 * j] = Aq[i, j]
            if params.has_friction:  # (without, A stays bit for bit what it was: no -0.0 entries)
                A[2 * i + 1, 2 * j + 1] = Av[i, j]
        B[2 * i + 1, 0] = Bq[i]
    return A, B


def controllability_matrix(A: FloatArray, B: FloatArray) -> FloatArray:
    """``[B, AB, ..., A^{n-1} B]``."""
    n = A.shape[0]
    cols = [B]
    for _ in range(n - 1):
        cols.append(A @ cols[-1])
    return np.hstack(cols)
