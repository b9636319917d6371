"""dipc.analysis.sampled: the sampled closed loop with delay and lag, against the simulator."""

from __future__ import annotations

import numpy as np
import pytest

import dipc
from dipc.analysis.sampled import critical_delay, critical_lag, sampled_loop


@pytest.mark.parametrize("ctrl", [dipc.LQR(), dipc.DBSMC()])
def test_ideal_loop_matches_simulation(ctrl):
    """No delay, no lag: ``x_{k+1} = M x_k`` is the simulator's trajectory from a tiny initial state
    (linear zone; the nonlinear terms are 1e-12 relative there)."""
    x0 = 1e-6 * np.array([0.0, 0.0, 1.0, 0.0, 0.5, 0.0])
    res = dipc.simulate(ctrl, x0, t_final=0.5)
    M = sampled_loop(ctrl).matrix
    x = x0.copy()
    err = 0.0
    for k in range(1, len(res.t)):
        x = M @ x
        err = max(err, np.max(np.abs(x - res.x[k])))
    assert err <= 1e-9 * 1e-6


def test_delay_adds_states_and_eigenvalues():
    ctrl = dipc.LQR()
    for d in (0, 1, 3):
        L = sampled_loop(ctrl, delay_periods=d)
        assert L.matrix.shape == (6 + 6 * d, 6 + 6 * d) and L.eigenvalues.size == 6 + 6 * d
    assert sampled_loop(ctrl, tau_u=0.01).matrix.shape == (7, 7)
    with pytest.raises(ValueError, match="delay_periods"):
        sampled_loop(ctrl, delay_periods=-1)


@pytest.mark.parametrize("ctrl", [dipc.LQR(), dipc.DBSMC()])
def test_critical_delay_and_lag_bracket(ctrl):
    d = critical_delay(ctrl)
    assert d is not None and d >= 1
    assert sampled_loop(ctrl, delay_periods=d - 1).stable and not sampled_loop(ctrl, delay_periods=d).stable
    tau = critical_lag(ctrl)
    assert tau is not None
    assert sampled_loop(ctrl, tau_u=tau * 0.99).stable and not sampled_loop(ctrl, tau_u=tau * 1.01).stable
