"""dipc.analysis.summary: what ``dipc analyze`` reports, computed by the library."""

from __future__ import annotations

import numpy as np

import dipc
from dipc.analysis.linear import closed_loop
from dipc.analysis.summary import VELOCITY_BANDS, analyze_controller
from dipc.tables import PAPER_X0


def test_analyze_lqr_without_run():
    c, plant = dipc.LQR(), dipc.DIPCParams()
    a = analyze_controller(c, plant)
    cl = closed_loop(c, plant)
    np.testing.assert_allclose([complex(*z) for z in a["eigenvalues"]], cl.eigenvalues)
    assert a["stable"] is True and a["sliding_eigenvalues"] is None and "nominal_run" not in a


def test_analyze_nominal_run_is_the_paper_run():
    a = analyze_controller(dipc.DBSMC(), dipc.DIPCParams(), t_final=2.0)
    n = a["nominal_run"]
    r = dipc.simulate(dipc.DBSMC(), np.array(PAPER_X0), t_final=2.0)
    assert n["x0"] == list(PAPER_X0) and n["status"] == r.status
    assert n["final_state"] == r.x[-1].tolist()
    assert n["peak_u"] == float(np.max(np.abs(r.u)))
    assert set(VELOCITY_BANDS) == {"x0_dot", "phi1_dot", "phi2_dot"}


def test_dbsmc_sign_law_note():
    a = analyze_controller(dipc.DBSMC(Delta=0.0), dipc.DIPCParams())
    assert "Delta = 0" in a["note"]
