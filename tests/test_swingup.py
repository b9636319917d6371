"""The swing-up (issue 24): the plan's model, a small plan, the tracked closed loop on both paths,
the batch, the task setting and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import dipc
from dipc.cli import main
from dipc.controllers.swingup import SwingUp, jacobians, read_plan, tvlqr, write_plan
from dipc.sim.batch import simulate_batch
from dipc.sweeps.success import Success
from dipc.tasks import HANGING_X0, fall_angle, wrap_angles

casadi = pytest.importorskip("casadi")

from dipc.swingup import NoSwingUp, plan_swingup  # noqa: E402
from dipc.swingup.collocation import casadi_dynamics  # noqa: E402


@pytest.fixture(scope="module")
def plan():
    return plan_swingup(u_max=24.0, track_limit=0.8, segments=40)


@pytest.fixture(scope="module")
def controller(plan):
    return SwingUp(trajectory=(plan.t, plan.x, plan.u))


@pytest.mark.parametrize("plant", [{}, {"b0": 0.3, "b1": 0.01, "b2": 0.02}])
def test_collocation_model_is_dipc_dynamics(plant):
    p = dipc.DIPCParams(**plant)
    f = casadi_dynamics(p)
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, u = rng.normal(size=6) * [0.5, 1, 3, 5, 3, 5], float(rng.normal() * 20)
        np.testing.assert_allclose(np.array(f(x, u)).reshape(-1), dipc.dynamics(x, u, p), rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="viscous friction only"):
        casadi_dynamics(dipc.DIPCParams(cf0=0.1))


def test_a_small_plan_converges_and_meets_its_limits():
    pl = plan_swingup(u_max=30.0, track_limit=1.0, segments=12, du_max=2000.0)
    b = pl.best
    assert b.converged and b.status == "Solve_Succeeded" and b.defect < 1e-6
    assert np.max(np.abs(b.u)) <= 30.0 + 1e-6 and np.max(np.abs(b.x[:, 0])) <= 1.0 + 1e-6
    assert np.max(np.abs(np.diff(b.u))) <= 2000.0 * b.T / 12 / 2 + 1e-6
    np.testing.assert_allclose(b.x[0], HANGING_X0, atol=1e-9)
    np.testing.assert_allclose(wrap_angles(b.x[-1]), np.zeros(6), atol=1e-9)
    # every homotopy class it solved is reported, the best is the shortest converged one
    assert pl.duration == min(c.T for c in pl.candidates if c.converged)
    assert {c.label for c in pl.candidates} == {"phi1 - phi2 -", "phi1 - phi2 +"}


def test_tvlqr_on_the_upright_is_the_lqr():
    """Along a plan that rests at the upright, the time-varying gains approach the discrete LQR's,
    which at a short period approach the continuous LQR's (an independent design: the CARE)."""
    p = dipc.DIPCParams()
    t = np.arange(201) * 1e-4
    K = tvlqr(np.zeros((t.size, 6)), np.zeros(t.size), 1e-4, p)
    np.testing.assert_allclose(K[0], dipc.LQR().K, rtol=1e-2)
    np.testing.assert_allclose(K[0], K[-1], rtol=1e-9)
    A, B = jacobians(np.zeros(6), 0.0, p)
    A0, B0 = dipc.model.linearize(p)
    np.testing.assert_allclose(A[0], A0, atol=1e-7)


def test_the_closed_loop_swings_up_on_both_paths(controller, plan):
    kw = {"t_final": 4.0, "u_max": 30.0, "track_limit": 1.0, "task": "swingup"}
    runs = {b: dipc.simulate(controller, HANGING_X0, backend=b, **kw) for b in ("compiled", "numpy")}
    assert runs["compiled"].settings["backend"] == "compiled"
    np.testing.assert_array_equal(runs["compiled"].x, runs["numpy"].x)
    np.testing.assert_array_equal(runs["compiled"].u, runs["numpy"].u)
    r = runs["compiled"]
    assert r.status == "ok" and np.max(np.abs(r.x[:, 0])) <= 1.0
    assert Success().evaluate(np.array([0]), r.x[-1][None, :])[0]
    assert np.max(np.abs(wrap_angles(r.x[-1])[[2, 4]])) < 1e-2
    # the same start under the balance task has fallen at once
    assert dipc.simulate(controller, HANGING_X0, **{**kw, "task": "balance"}).status == "fell"


def test_the_swingup_law_in_a_batch_equals_one_by_one(controller):
    x0s = np.tile(HANGING_X0, (3, 1))
    x0s[:, 2] += [0.0, 0.05, -0.05]
    kw = {"t_final": 3.0, "u_max": 30.0, "track_limit": 1.0, "task": "swingup"}
    res = simulate_batch(controller, x0s, **kw)
    assert res.settings["task"] == "swingup"
    for i in range(3):
        one = dipc.simulate(controller, x0s[i], **kw)
        np.testing.assert_array_equal(res.x_final[i], one.x[-1])


def test_tasks_fall_check_and_success_modulo_two_pi():
    assert fall_angle("balance") == math.pi / 2 and fall_angle("swingup") == math.inf
    with pytest.raises(ValueError, match="task: unknown task 'up'"):
        dipc.simulate(None, HANGING_X0, task="up")
    hanging = simulate_batch(None, np.array([HANGING_X0]), t_final=0.5, task="swingup")
    assert hanging.code[0] == 0
    assert simulate_batch(None, np.array([HANGING_X0]), t_final=0.5).code[0] == 1
    ok = Success().evaluate(np.array([0, 0]), np.array([[0, 0, 2 * math.pi, 0, -2 * math.pi, 0], HANGING_X0]))
    assert ok.tolist() == [True, False]
    x = np.array([0.3, 0.1, 1.2, 0.0, -0.7, 0.0])
    assert wrap_angles(x).tobytes() == x.tobytes()  # inside [-pi, pi]: the same bits


def test_plan_files_round_trip_and_bad_plans(tmp_path, plan):
    path = tmp_path / "plan.csv"
    write_plan(path, plan.t, plan.x, plan.u)
    t, x, u = read_plan(path)
    assert t.tobytes() == plan.t.tobytes() and x.tobytes() == plan.x.tobytes() and u.tobytes() == plan.u.tobytes()
    assert SwingUp(plan=str(path)).packed().tobytes() == SwingUp(trajectory=(t, x, u)).packed().tobytes()
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,1\n")
    with pytest.raises(ValueError, match="^plan: .* must have the columns"):
        read_plan(bad)
    with pytest.raises(ValueError, match="^plan: the swing-up needs its plan"):
        SwingUp()
    with pytest.raises(ValueError, match="^catch: unknown controller 'pid'"):
        SwingUp(trajectory=(plan.t, plan.x, plan.u), catch="pid")


def test_cli_swingup_writes_the_study(tmp_path, capsys):
    out = tmp_path / "sw"
    assert main(["swingup", "--out", str(out), "--no-gif", "--segments", "30", "--t-final", "4"]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"plan.csv", "run.json", "summary.json", "run.png", "plan.png", "report.md"} <= names
    s = json.loads((out / "summary.json").read_text())
    assert s["solver_status"] == "Solve_Succeeded" and s["u_max"] == 30.0 and s["track_limit"] == 1.0
    assert s["tracked_plan"]["u_max"] == pytest.approx(24.0) and s["optimal_time"] < s["tracked_plan"]["duration"]
    assert s["status"] == "ok" and s["success"] is True
    run = json.loads((out / "run.json").read_text())
    meta = run["metadata"]
    assert meta["integration"]["task"] == "swingup" and meta["controller"]["name"] == "swingup"
    # the plan it wrote is the one the loop tracked: dipc simulate with it gives the same run
    again = tmp_path / "again.json"
    args = ["simulate", "--controller", "swingup", "--set", f"plan={out / 'plan.csv'}", "--task", "swingup",
            "--phi1", repr(math.pi), "--phi2", repr(math.pi), "--u-max", "30", "--track-limit", "1",
            "--t-final", "4", "--output", str(again), "--quiet"]  # fmt: skip
    assert main(args) == 0
    rerun = json.loads(again.read_text())
    assert all(rerun[k] == run[k] for k in ("t", "x0", "phi1", "phi2", "u"))


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--u-max", "1", "--track-limit", "0.05"], "no swing-up found within u_max=1 N, track_limit=0.05 m"),
        (["--controller", "lqr"], "--controller: dipc swingup builds its own controller"),
        (["--margin", "1.5"], "--margin must be in (0, 1]"),
        (["--objective", "effort"], "--duration: the effort objective needs a positive duration"),
        (["--task", "balance"], "--task: dipc swingup runs the swingup task"),
    ],
)
def test_cli_swingup_bad_input(tmp_path, capsys, argv, message):
    out = tmp_path / "none"
    assert main(["swingup", "--out", str(out), "--no-gif", "--segments", "12", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


def test_no_swingup_is_an_error_of_its_own():
    with pytest.raises(NoSwingUp, match="solver status"):
        plan_swingup(u_max=1.0, track_limit=0.05, segments=12)


def test_packed_controllers_of_a_law_without_a_declared_length(controller):
    """A law whose vector has no declared length (the plan's) in PackedControllers (the sweeps' form)
    runs with its vectors' width, one by one, as the controller itself."""
    from dipc.sim.batch import PackedControllers

    kw = {"t_final": 2.0, "u_max": 30.0, "track_limit": 1.0, "task": "swingup"}
    a = simulate_batch(PackedControllers(SwingUp.law, controller.packed()), np.array([HANGING_X0]), **kw)
    b = simulate_batch(controller, np.array([HANGING_X0]), **kw)
    assert a.x_final.tobytes() == b.x_final.tobytes()


def test_a_warm_start_from_tighter_limits_never_does_worse():
    tight = plan_swingup(u_max=25.0, track_limit=1.0, segments=12)
    loose = plan_swingup(u_max=35.0, track_limit=1.0, segments=12, warm_start=tight.candidates)
    assert any(c.label.endswith("(warm)") for c in loose.candidates)
    assert loose.duration <= tight.duration + 1e-6
