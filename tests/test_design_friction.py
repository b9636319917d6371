"""Friction in the design model of the DB-SMC and the classical SMC (issue 10: "a controller keeps
its own design model, friction-free unless told otherwise").

The laws' drift f(x) includes the model's friction forces (``kernels.laws.design_rhs``, from the one
definition in ``kernels/friction.py``) when the packed flag is set; with the flag 0 the law is the
friction-free one bit for bit.  With the model's friction equal to the plant's the design equations
hold exactly; every path (numpy loop, compiled run, batch lanes) computes the same runs."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dipc
from dipc import kernels
from dipc.analysis.linear import closed_loop, closed_loop_fd_jacobian
from dipc.cli import main
from dipc.kernels.laws import sat
from dipc.model import affine_terms, dynamics
from dipc.sim.batch import simulate_batch
from dipc.tables import PAPER_X0

X0 = np.array(PAPER_X0)
#: Every friction coefficient on, viscous and Coulomb (design model = plant in the identity tests).
FRICTION = {"b0": 0.4, "b1": 0.02, "b2": 0.03, "cf0": 0.2, "cf1": 0.002, "cf2": 0.003}
#: Milder friction, every coefficient on, with which both laws balance the paper's run (design = plant).
MILD = {"b0": 0.4, "b1": 0.005, "b2": 0.003, "cf0": 0.2, "cf1": 0.0003, "cf2": 0.0003}


def _states(n, seed=0, scale=(0.3, 1.0, 0.3, 1.5, 0.3, 1.5)):
    return np.random.default_rng(seed).uniform(-1, 1, (n, 6)) * np.array(scale)


def test_dbsmc_design_equation_holds_with_model_friction():
    """With the model = the plant (friction included), eq. (25) makes the plant's true
    ``phi2_ddot = f2 + g2 u`` equal the designed ``w = -e2 - c2 e2_dot - c3 s_d2 - C sw(s_d2)``, so
    ``s_d2_dot = -c3 s_d2 - C sw(s_d2) - e2 - c2 z_D2_dot`` (eq. 17-18 with s_d2 for s2); the same law on
    a friction-free model misses by the friction's share of f2 (so the check can fail)."""
    plant = dipc.DIPCParams(**FRICTION)
    ctrl = dipc.DBSMC(model=plant)
    free = dipc.DBSMC()
    worst_free = 0.0
    for x in _states(200):
        sig = ctrl.signals(x)
        if abs(sig["g2"]) < ctrl.g2_min:
            continue  # the guard replaces 1/g2 there (eq. 25 is not applied as printed)
        sw = sat(sig["s_d2"] / ctrl.Delta)
        w = -sig["e2"] - ctrl.c2 * x[5] - ctrl.c3 * sig["s_d2"] - ctrl.C * sw
        f, g = affine_terms(x, plant)
        assert f[2] + g[2] * ctrl(0.0, x) == pytest.approx(w, rel=1e-9, abs=1e-9)
        # the s_d2 rate along the plant's flow (central difference of the law's own signals)
        xdot = dynamics(x, ctrl(0.0, x), plant)
        h = 1e-6

        def rate(name, x=x, xdot=xdot, h=h):
            return (ctrl.signals(x + h * xdot)[name] - ctrl.signals(x - h * xdot)[name]) / (2 * h)

        expected = -ctrl.c3 * sig["s_d2"] - ctrl.C * sw - sig["e2"] - ctrl.c2 * rate("z_D2")
        assert rate("s_d2") == pytest.approx(expected, rel=1e-5, abs=1e-5)
        worst_free = max(worst_free, abs(f[2] + g[2] * free(0.0, x) - w))
    assert worst_free > 1e-2  # without the model's friction the design equation does not hold


def test_smc_reaching_law_holds_with_model_friction():
    """``s_dot = S x_dot = -lam s - eta sat(s / phi)`` exactly on the plant with the model's friction."""
    plant = dipc.DIPCParams(**FRICTION)
    ctrl = dipc.SMC(model=plant)
    free = dipc.SMC()
    worst_free = 0.0
    S = ctrl.S
    for x in _states(200, seed=1):
        f, g = affine_terms(x, plant)
        if abs(S[[1, 3, 5]] @ g) < ctrl.den_min:
            continue
        s = float(S @ x)
        want = -ctrl.lam * s - ctrl.eta * sat(s / ctrl.phi)
        assert float(S @ dynamics(x, ctrl(0.0, x), plant)) == pytest.approx(want, rel=1e-9, abs=1e-9)
        worst_free = max(worst_free, abs(float(free.S @ dynamics(x, free(0.0, x), plant)) - want))
    assert worst_free > 1e-2


@pytest.mark.parametrize("cls", [dipc.DBSMC, dipc.SMC])
def test_flag_zero_is_the_friction_free_law_bit_for_bit(cls):
    """The flag alone decides: coefficients with the flag 0 give the friction-free law's bits, and the
    friction-free law is the evaluation it had before the model's friction was packed (the
    elimination's ``b = -C qd - G`` as it is, ``kernels.affine_terms_t`` for the SMC)."""
    ctrl = cls()
    cp = ctrl.packed()
    o = kernels.DB_FRIC if cls is dipc.DBSMC else kernels.SMC_FRIC
    assert cp.size == (kernels.DB_LEN if cls is dipc.DBSMC else kernels.SMC_LEN) and o + kernels.FRIC_LEN == cp.size
    assert cp[o:].tolist() == [0.0] * kernels.FRIC_LEN
    masked = cp.copy()
    masked[o + 1 : o + 7] = dipc.DIPCParams(**FRICTION).friction()
    fric = cls(model=dipc.DIPCParams(**FRICTION)).packed()
    assert fric[o] == 1.0 and fric[o + 1 : o + 7].tolist() == list(dipc.DIPCParams(**FRICTION).friction())
    P = ctrl.model.as_array()
    for x in _states(300, seed=2):
        u = ctrl.law.py(0.0, x, cp)
        assert ctrl.law.py(0.0, x, masked) == u  # flag 0: the coefficients are not read
        assert ctrl.law.py(0.0, x, fric) != u
        assert _law_before(cls, ctrl, cp, P, x) == u


def _law_before(cls, ctrl, cp, P, x):
    """The laws as evaluated before the design model's friction (from the public kernels)."""
    s1, c1, s2, c2 = np.sin(x[2]), np.cos(x[2]), np.sin(x[4]), np.cos(x[4])
    s12, c12 = s1 * c2 - c1 * s2, c1 * c2 + s1 * s2
    if cls is dipc.SMC:
        f0, f1, f2, g0, g1, g2 = kernels.affine_terms_t(x, P, s1, c1, s2, c2, s12, c12)
        s = sum(cp[i] * (x[i] - cp[6 + i]) for i in range(6))
        sf = cp[0] * x[1] + cp[1] * f0 + cp[2] * x[3] + cp[3] * f1 + cp[4] * x[5] + cp[5] * f2
        sg = cp[1] * g0 + cp[3] * g1 + cp[5] * g2
        inv = kernels.guarded_inverse(sg, ctrl.den_min)
        return -inv * (sf + ctrl.lam * s + ctrl.eta * kernels.switching(s, ctrl.phi))
    el = kernels.eliminate(x, P, s1, c1, s2, c2, s12, c12)
    nf1, nf2 = kernels.numerators(el, el[9], el[10], el[11])
    ng1, ng2 = kernels.numerators(el, 1.0, 0.0, 0.0)
    sd2 = kernels.dbsmc_signals(x, cp)[7]
    w = -(x[4] - ctrl.yd2) - ctrl.c2 * x[5] - ctrl.c3 * sd2 - ctrl.C * kernels.sat(sd2 * cp[kernels.DB_IDELTA])
    if abs(ng2) >= ctrl.g2_min * el[12]:
        return (w * el[12] - nf2) / ng2
    return kernels.guarded_inverse(ng2 * el[8], ctrl.g2_min) * (w - nf2 * el[8])


@pytest.mark.parametrize("plant_friction", [False, True])
def test_every_path_agrees_with_a_friction_design_model(plant_friction):
    """numpy loop, compiled single run and the batch (ideal lanes for a frictionless plant, run_one
    otherwise), one by one and in lanes, are the same runs bit for bit."""
    model = dipc.DIPCParams(**MILD)
    plant = model if plant_friction else dipc.DIPCParams()
    ctrls = [dipc.DBSMC(model=model), dipc.SMC(model=model), dipc.DBSMC(), dipc.LQR(model=model)]
    for c in ctrls[:2]:
        a = dipc.simulate(c, X0, params=plant, t_final=1.0, backend="numpy")
        b = dipc.simulate(c, X0, params=plant, t_final=1.0, backend="compiled")
        assert a.status == b.status == "ok"
        assert a.x.tobytes() == b.x.tobytes() and a.u.tobytes() == b.u.tobytes()
    N = 9
    x0s = np.tile(X0, (N, 1))
    x0s[:, 2] += np.linspace(-0.1, 0.1, N)
    runs = [ctrls[i % len(ctrls)] for i in range(N)]
    kw = {"params": plant, "t_final": 1.0}
    lanes = simulate_batch(runs, x0s, **kw)
    one = simulate_batch(runs, x0s, lanes=1, **kw)
    for k in lanes.metrics:
        assert lanes.metrics[k].tobytes() == one.metrics[k].tobytes(), k
    assert lanes.x_final.tobytes() == one.x_final.tobytes()
    for i in range(N):
        r = dipc.simulate(runs[i], x0s[i], params=plant, t_final=1.0)
        assert lanes.x_final[i].tobytes() == r.x[-1].tobytes()


@pytest.mark.parametrize("cls", [dipc.DBSMC, dipc.SMC])
def test_linearization_of_a_friction_law_is_exact(cls):
    """gain_at_upright (through dipc.linearize, the friction in A) is the law's true Jacobian: the
    analysis (closed loop, sliding poles, tuner's stability check) sees the law the engine runs."""
    plant = dipc.DIPCParams(b0=0.3, b1=0.02, b2=0.01)
    ctrl = cls(model=plant)
    fd = closed_loop_fd_jacobian(ctrl, plant)
    assert np.abs(fd - closed_loop(ctrl, plant).A_cl).max() < 1e-6
    assert np.abs(closed_loop(ctrl, plant).A_cl - closed_loop(cls(), plant).A_cl).max() > 1e-3


def test_smc_on_its_friction_model_keeps_its_sliding_poles():
    """The Ackermann surface is designed on the friction A: the sliding poles stay where they are put."""
    plant = dipc.DIPCParams(b1=0.03, b2=0.03)
    cl = closed_loop(dipc.SMC(model=plant), plant)
    assert np.allclose(np.sort(cl.sliding.real), np.sort(dipc.SMC().poles), atol=1e-6)


def _run_cli(argv):
    try:
        return int(main(argv) or 0)
    except SystemExit as exc:
        return int(exc.code if exc.code is not None else 0)


def test_cli_friction_design_model_end_to_end(tmp_path, capsys):
    """``--model-param`` with friction: the run uses it (equal to the library's run) and records it;
    ``dipc analyze`` linearizes the friction law (its JSON equals dipc.analysis on the same model)."""
    out = tmp_path / "out.json"
    fr = ["--param", "b1=0.01", "--param", "b2=0.01", "--model-param", "b1=0.01", "--model-param", "b2=0.01"]
    argv = ["simulate", "--controller", "dbsmc", "--phi1", str(X0[2]), "--phi2", str(X0[4]), "--t-final", "1", *fr]
    assert _run_cli([*argv, "--output", str(out)]) == 0
    doc = json.loads(out.read_text())
    plant = dipc.DIPCParams(b1=0.01, b2=0.01)
    assert doc["metadata"]["controller"]["params"]["model"] == plant.to_dict()
    ref = dipc.simulate(dipc.DBSMC(model=plant), X0, params=plant, t_final=1.0)
    assert doc["phi1"] == ref.x[:, 2].tolist()
    js = tmp_path / "an.json"
    assert _run_cli(["analyze", "--controller", "smc", "--model-param", "b0=0.5", "--no-run", "--json", str(js)]) == 0
    smc = dipc.SMC(model=dipc.DIPCParams(b0=0.5))
    an = json.loads(js.read_text())
    assert an["params"]["model"]["b0"] == 0.5 and an["plant"]["b0"] == 0.0
    assert an["gain_du_dx"] == smc.gain_at_upright().tolist() != dipc.SMC().gain_at_upright().tolist()
    capsys.readouterr()


def test_tuner_stability_check_sees_the_friction_model():
    """The tuner rejects a candidate whose linearized loop on its (friction) design model is unstable:
    the paper's gains on a model with b2 = 0.03 (their loop then has an unstable pair, docs/realism.md)."""
    from dipc.tuning.space import make_space

    for model, rejected in ((dipc.DIPCParams(), False), (dipc.DIPCParams(b2=0.03), True)):
        space = make_space(dipc.DBSMC(model=model))
        v, ctrl = space.violation(space.start())
        assert (v > 0) == rejected and (ctrl is None) == rejected
        assert closed_loop(dipc.DBSMC(model=model)).stable != rejected
