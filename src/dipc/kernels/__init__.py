"""The single scalar definition of the DIPC physics, the integrator and every control law.

Every function here is plain Python that numba can compile: it is decorated with
:func:`numba.extending.register_jitable`, so a call from Python runs the Python source
unchanged (the readable numpy path of :mod:`dipc.model` and :mod:`dipc.controllers`), and a
call from a ``numba.njit`` function compiles the *same* source inline (the fast path of
:mod:`dipc.engine`).  There is no second copy of any equation to drift.

Arguments
---------
x : sequence of 6 floats
    State in the paper's order ``(x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)``
    [m, m/s, rad, rad/s, rad, rad/s]; angles absolute, measured from upright, positive when
    the pendulum leans towards +x (``docs/model.md``).
P : sequence of 10 floats
    Packed plant parameters ``(m_c, m_p1, m_p2, L1, L2, r1, r2, J1, J2, g)``
    (:meth:`dipc.DIPCParams.as_array`).
cp : sequence of floats
    Packed controller parameters; the layout of each law is given in its docstring and built by
    the controller classes' ``packed()`` method.

Modules, by job: :mod:`~dipc.kernels.physics` (D, C, G, the affine form, ``F(x, u)``, the energy),
:mod:`~dipc.kernels.integrator` (the RK4 step), :mod:`~dipc.kernels.checks` (the failure check,
saturation) and :mod:`~dipc.kernels.laws` (the control laws).  Every name is re-exported here.
"""

from __future__ import annotations

from .checks import FALL_ANGLE, failure_code, saturate
from .integrator import SHIFT_POLY_MAX, rk4_stages, rk4_step, rk4_step_t, shift_sincos_poly
from .laws import (
    CP_MAX,
    DB_C,
    DB_C0,
    DB_C1,
    DB_C2,
    DB_C3,
    DB_DELTA,
    DB_DZ1,
    DB_DZ2,
    DB_G2MIN,
    DB_IDELTA,
    DB_IDZ1,
    DB_IDZ2,
    DB_LEN,
    DB_MODEL,
    DB_YD0,
    DB_YD1,
    DB_YD2,
    DB_ZU1,
    DB_ZU2,
    KIND_DBSMC,
    KIND_LQR,
    KIND_NONE,
    KIND_SMC,
    LQR_LEN,
    SMC_DENMIN,
    SMC_ETA,
    SMC_LAM,
    SMC_LEN,
    SMC_MODEL,
    SMC_PHI,
    SMC_S,
    SMC_XREF,
    control_law,
    control_law_t,
    dbsmc_law,
    dbsmc_law_t,
    dbsmc_signals,
    guarded_inverse,
    lqr_law,
    model_at,
    sat,
    sign,
    smc_law,
    smc_law_t,
    switching,
)
from .physics import (
    affine_terms,
    affine_terms_t,
    coriolis_entries,
    coriolis_entries_t,
    derivative,
    derivative_t,
    eliminate,
    energy,
    gravity_entries,
    gravity_entries_t,
    mass_entries,
    mass_entries_t,
    numerators,
    rho_constants,
    solve,
    state_derivative,
    trig,
)

__all__ = [
    "FALL_ANGLE",
    "failure_code",
    "saturate",
    "SHIFT_POLY_MAX",
    "rk4_stages",
    "rk4_step",
    "rk4_step_t",
    "shift_sincos_poly",
    "CP_MAX",
    "DB_C",
    "DB_C0",
    "DB_C1",
    "DB_C2",
    "DB_C3",
    "DB_DELTA",
    "DB_DZ1",
    "DB_DZ2",
    "DB_G2MIN",
    "DB_IDELTA",
    "DB_IDZ1",
    "DB_IDZ2",
    "DB_LEN",
    "DB_MODEL",
    "DB_YD0",
    "DB_YD1",
    "DB_YD2",
    "DB_ZU1",
    "DB_ZU2",
    "KIND_DBSMC",
    "KIND_LQR",
    "KIND_NONE",
    "KIND_SMC",
    "LQR_LEN",
    "SMC_DENMIN",
    "SMC_ETA",
    "SMC_LAM",
    "SMC_LEN",
    "SMC_MODEL",
    "SMC_PHI",
    "SMC_S",
    "SMC_XREF",
    "control_law",
    "control_law_t",
    "dbsmc_law",
    "dbsmc_law_t",
    "dbsmc_signals",
    "guarded_inverse",
    "lqr_law",
    "model_at",
    "sat",
    "sign",
    "smc_law",
    "smc_law_t",
    "switching",
    "affine_terms",
    "affine_terms_t",
    "coriolis_entries",
    "coriolis_entries_t",
    "derivative",
    "derivative_t",
    "eliminate",
    "energy",
    "gravity_entries",
    "gravity_entries_t",
    "mass_entries",
    "mass_entries_t",
    "numerators",
    "rho_constants",
    "solve",
    "state_derivative",
    "trig",
]
