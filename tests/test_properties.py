"""Physics properties over random states and parameters (hypothesis): D symmetric positive
definite, energy conserved without force, mirror symmetry, linearization = finite differences."""

from __future__ import annotations

import math
import os

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import dipc
from dipc import kernels

#: Small example counts for the suite; DIPC_HYPOTHESIS_EXAMPLES=300 for a deeper search.
PROPS = settings(deadline=None, max_examples=int(os.environ.get("DIPC_HYPOTHESIS_EXAMPLES", "30")))


@st.composite
def plants(draw) -> dipc.DIPCParams:
    """A physical parameter set: positive masses, lengths and inertias, r_i in (0, L_i]."""
    L1 = draw(st.floats(0.05, 2.0))
    L2 = draw(st.floats(0.05, 2.0))
    return dipc.DIPCParams(
        m_c=draw(st.floats(0.05, 10.0)),
        m_p1=draw(st.floats(0.01, 5.0)),
        m_p2=draw(st.floats(0.01, 5.0)),
        L1=L1,
        L2=L2,
        r1=draw(st.floats(0.05, 1.0)) * L1,
        r2=draw(st.floats(0.05, 1.0)) * L2,
        J1=draw(st.floats(1e-3, 0.5)),
        J2=draw(st.floats(1e-3, 0.5)),
        g=draw(st.floats(0.5, 30.0)),
    )


def states(angle: float = math.pi, rate: float = 5.0):
    lim = [1.0, rate, angle, rate, angle, rate]
    return st.tuples(*(st.floats(-v, v) for v in lim)).map(np.array)


@PROPS
@given(p=plants(), phi1=st.floats(-10.0, 10.0), phi2=st.floats(-10.0, 10.0))
def test_mass_matrix_symmetric_positive_definite(p, phi1, phi2):
    D = dipc.model.mass_matrix(phi1, phi2, p)
    np.testing.assert_array_equal(D, D.T)
    eig = np.linalg.eigvalsh(D)
    assert eig.min() > 0.0, eig


@PROPS
@given(p=plants(), x=states(rate=3.0))
def test_energy_conserved_without_force(p, x):
    """Unforced RK4 over 0.2 s at h = 1e-4 s: the energy drifts by less than 1e-7 of its scale
    (tiny inertias J_i give fast modes that RK4 at this step resolves less well: J_i >= 1e-3)."""
    P = p.as_array()
    E0 = dipc.model.energy(x, p)
    scale = abs(E0) + p.g * (sum(p.rho[1:3])) + 1e-3
    y = tuple(x)
    for _ in range(2000):
        y = kernels.rk4_step(y, 0.0, P, 1e-4)
    assert abs(dipc.model.energy(np.array(y), p) - E0) <= 1e-7 * scale


@PROPS
@given(p=plants(), x=states(), u=st.floats(-50.0, 50.0))
def test_mirror_symmetry(p, x, u):
    """The plant is symmetric under x -> -x (cart and both angles mirrored): F(-x, -u) = -F(x, u)."""
    np.testing.assert_allclose(dipc.model.dynamics(-x, -u, p), -dipc.model.dynamics(x, u, p), rtol=1e-12, atol=1e-12)


@PROPS
@given(p=plants())
def test_linearization_matches_finite_differences(p):
    A, B = dipc.model.linearize(p)
    h = 1e-6
    Afd = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        Afd[:, j] = (dipc.model.dynamics(e, 0.0, p) - dipc.model.dynamics(-e, 0.0, p)) / (2 * h)
    Bfd = (dipc.model.dynamics(np.zeros(6), h, p) - dipc.model.dynamics(np.zeros(6), -h, p)) / (2 * h)
    scale = np.abs(A).max()
    np.testing.assert_allclose(Afd, A, atol=1e-6 * scale)
    np.testing.assert_allclose(Bfd, B[:, 0], atol=1e-6 * np.abs(B).max())
