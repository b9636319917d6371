"""dipc.interop.control: the exported python-control systems are our models."""

from __future__ import annotations

import numpy as np
import pytest

control = pytest.importorskip("control")

import dipc  # noqa: E402
from dipc.analysis.linear import closed_loop as dipc_closed_loop  # noqa: E402
from dipc.analysis.margins import controller_margins  # noqa: E402
from dipc.interop import control as dc  # noqa: E402
from dipc.tables import STATE_NAMES, paper_x0  # noqa: E402

CONTROLLERS = ("dbsmc", "lqr", "smc")


def test_statespace_equals_our_linearization(make_params, rng):
    for p in (dipc.DIPCParams(), make_params(rng)):
        sys = dc.linear_plant(p)
        A, B = dipc.model.linearize(p)
        assert isinstance(sys, control.StateSpace)
        assert np.array_equal(sys.A, A) and np.array_equal(sys.B, B)
        assert np.array_equal(sys.C, np.eye(6)) and np.array_equal(sys.D, np.zeros((6, 1)))
        assert sys.state_labels == list(STATE_NAMES) and sys.input_labels == ["u"]


def test_nonlinear_plant_is_dipc_dynamics(rng, make_state):
    p = dipc.DIPCParams()
    sys = dc.nonlinear_plant(p)
    assert isinstance(sys, control.NonlinearIOSystem)
    for _ in range(5):
        x, u = make_state(rng), float(rng.uniform(-20, 20))
        assert np.array_equal(sys.dynamics(0.0, x, np.array([u])), dipc.model.dynamics(x, u, p))
    lin = sys.linearize(np.zeros(6), [0.0])
    A, B = dipc.model.linearize(p)
    assert np.allclose(lin.A, A, atol=1e-6) and np.allclose(lin.B, B, atol=1e-9)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_loop_and_closed_loop(name):
    ctrl = dipc.make_controller(name)
    ours = dipc_closed_loop(ctrl)
    L = dc.loop(ctrl)
    poles = np.sort_complex(control.feedback(L, 1).poles())
    assert np.allclose(poles, np.sort_complex(ours.eigenvalues), rtol=1e-8)
    cl = dc.closed_loop(ctrl)
    assert np.array_equal(cl.A, ours.A_cl)
    # python-control's margins at each crossover agree with ours (ours keeps the minimum over them)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, returnall=True)
    m = controller_margins(ctrl)
    assert np.allclose(np.sort(wgc), m.crossover_rad_s, rtol=1e-7)
    assert min(pm, key=abs) == pytest.approx(m.phase_deg, rel=1e-8)
    for k in (m.gain_lower, m.gain_upper):
        if np.isfinite(k):
            assert np.min(np.abs(np.asarray(gm) - k)) < 1e-7 * k


def test_controller_system_closes_the_nonlinear_loop():
    """The interconnection plant + controller, integrated by python-control with the law evaluated
    continuously, is the limit of dipc.simulate's zero-order hold: the gap shrinks like dt."""
    ctrl = dipc.make_controller("lqr")
    plant, law = dc.nonlinear_plant(), dc.controller_system(ctrl)
    links = [["dipc.u", "lqr.u"]] + [[f"lqr.{s}", f"dipc.{s}"] for s in STATE_NAMES]
    sys = control.interconnect([plant, law], connections=links, inplist=[], outlist=[f"dipc.{s}" for s in STATE_NAMES])
    T = np.linspace(0.0, 1.0, 101)
    kw = {"rtol": 1e-10, "atol": 1e-10}
    res = control.input_output_response(sys, T, 0, paper_x0(), solve_ivp_method="DOP853", solve_ivp_kwargs=kw)
    gaps = []
    for dt in (1e-3, 1e-4):
        run = dipc.simulate(ctrl, paper_x0(), t_final=1.0, dt=dt)
        gaps.append(np.max(np.abs(res.outputs.T - run.x[:: int(round(0.01 / dt))])))
    assert gaps[1] < 2e-3
    assert 8.0 < gaps[0] / gaps[1] < 12.0
