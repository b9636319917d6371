"""The 20-s nominal runs from the paper's initial state, pinned in bands (docs/controllers.md)."""

from __future__ import annotations

import numpy as np
import pytest

import dipc
from dipc.analysis.metrics import run_metrics

X0 = np.array([0.0, 0.0, np.pi / 12, 0.0, 0.1, 0.0])


def _run(controller):
    r = dipc.simulate(controller, X0, t_final=20.0)
    return r, run_metrics(r)


def test_dbsmc_paper_gains():
    r, m = _run(dipc.DBSMC())
    assert r.status == "ok"
    assert 23.5 < m["peak_u"] < 26.0  # paper: about 25 N
    assert m["settling_x0"] is None  # cart not within 0.01 m at 20 s
    assert 0.005 < abs(r.x[-1, 0]) < 0.03  # ... but still slowly converging
    assert 0.5 < m["settling_phi1"] < 1.5
    assert 0.5 < m["settling_phi2"] < 1.5


def test_dbsmc_pure_sign_limit_cycle():
    r, m = _run(dipc.DBSMC(Delta=0.0))
    assert r.status == "ok"
    assert m["settling_x0"] is None and m["settling_phi1"] is None and m["settling_phi2"] is None
    assert m["peak_u"] > 80.0
    assert m["chattering"] > 1000.0  # the relay switches continuously
    # bounded: it oscillates over the last 5 s without falling
    tail = r.x[r.t >= 15.0]
    assert np.ptp(tail[:, 2]) > 0.1


def test_lqr_default():
    r, m = _run(dipc.LQR())
    assert r.status == "ok"
    assert 2.5 < m["settling_x0"] < 5.0
    assert 1.0 < m["settling_phi1"] < 2.0 and 1.0 < m["settling_phi2"] < 2.0
    assert 28.0 < m["peak_u"] < 33.0


def test_smc_default():
    r, m = _run(dipc.SMC())
    assert r.status == "ok"
    assert 4.5 < m["settling_x0"] < 6.5
    assert 2.0 < m["settling_phi1"] < 3.5 and 2.0 < m["settling_phi2"] < 3.5
    assert 10.0 < m["peak_u"] < 14.0


@pytest.mark.parametrize("delta, unstable", [(5.0, False), (2.0, False), (1.0, True), (0.5, True)])
def test_shrinking_boundary_layer_destabilises_linearization(delta, unstable):
    from dipc.analysis.linear import closed_loop

    assert closed_loop(dipc.DBSMC(Delta=delta)).stable is (not unstable)
