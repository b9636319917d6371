"""Laws and callables for the bad-input tests of tests/test_user_laws.py."""

import numpy as np

import dipc

NOT_A_LAW = 3.0


def two_args_and_more(a, b, c, d):
    return 0.0


def returns_text(t, y):
    return "push"


@dipc.law
def nan_law(t, y, p):
    """Returns NaN away from the upright."""
    if abs(y[2]) > 0.05:
        return np.nan
    return -10.0 * y[2]


@dipc.law(params=[dipc.Param("k", "N/rad", "gain on phi1", default=-50.0, bounds=(-100.0, -10.0))])
def uses_a_dict(t, y, p):
    """numba cannot compile a dict of strings to objects."""
    d = {"k": object()}
    return p[0] * y[2] + len(d)


_LQR = dipc.LQR()


def python_pd(t, y):
    """A plain Python callable (t, y) -> u: dipc's default LQR, called from Python."""
    return float(_LQR(t, y))
