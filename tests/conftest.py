"""Shared fixtures of the dipc test-suite."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest

import dipc
from dipc.tables import PAPER_X0  # noqa: F401 (PAPER_X0 re-exported for the tests)
from dipc.tables import paper_x0 as _paper_x0


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh, seeded generator per test (tests are independent of their order)."""
    return np.random.default_rng(12345)


@pytest.fixture
def params() -> dipc.DIPCParams:
    """Table 1 of the paper."""
    return dipc.DIPCParams()


@pytest.fixture
def paper_x0() -> np.ndarray:
    """The paper's initial state of section 4 (:data:`dipc.tables.PAPER_X0`), a fresh array."""
    return _paper_x0()


@pytest.fixture
def make_params():
    """Factory ``make_params(rng) -> DIPCParams`` of random physical parameter sets."""
    return random_params


@pytest.fixture
def make_state():
    """Factory ``make_state(rng, angle=pi, rate=5) -> state`` of random states."""
    return random_state


def random_params(rng: np.random.Generator) -> dipc.DIPCParams:
    """A random but physical parameter set (r_i anywhere in (0, L_i], J_i > 0)."""
    L1 = rng.uniform(0.1, 1.0)
    L2 = rng.uniform(0.1, 1.0)
    return dipc.DIPCParams(
        m_c=rng.uniform(0.2, 3.0),
        m_p1=rng.uniform(0.05, 2.0),
        m_p2=rng.uniform(0.05, 2.0),
        L1=L1,
        L2=L2,
        r1=rng.uniform(0.1, 1.0) * L1,
        r2=rng.uniform(0.1, 1.0) * L2,
        J1=rng.uniform(1e-4, 0.05),
        J2=rng.uniform(1e-4, 0.05),
        g=rng.uniform(1.0, 20.0),
    )


def random_state(rng: np.random.Generator, angle: float = np.pi, rate: float = 5.0) -> np.ndarray:
    """A random state: cart in [-1, 1] m, |velocity| <= rate, |angle| <= angle."""
    return np.array(
        [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-rate, rate),
            rng.uniform(-angle, angle),
            rng.uniform(-rate, rate),
            rng.uniform(-angle, angle),
            rng.uniform(-rate, rate),
        ]
    )
