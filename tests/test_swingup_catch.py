"""The swing-up with a user's law as its catch: the composition, its cache key, bad catches."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import dipc
from dipc.cli import main
from dipc.controllers import make_controller
from dipc.controllers.swingup import SwingUp, catch_law, make_catcher, write_plan
from dipc.tasks import HANGING_X0

casadi = pytest.importorskip("casadi")

from dipc.swingup import plan_swingup  # noqa: E402

KW = {"t_final": 3.0, "u_max": 30.0, "track_limit": 1.0, "task": "swingup"}


@dipc.law(params=[dipc.Param("k", default=(0.0,) * 6, vector=6, unit="N/SI")])
def state_feedback(t, y, p):
    """u = -k y: the LQR's form, with the gains given."""
    u = 0.0
    for i in range(6):
        u -= p[i] * y[i]
    return u


@dipc.law
def hold_still(t, y, p):
    """u = 0: no catch at all."""
    return 0.0


@pytest.fixture(scope="module")
def plan():
    return plan_swingup(u_max=24.0, track_limit=0.8, segments=40)


@pytest.fixture(scope="module")
def lqr_gains():
    return tuple(float(v) for v in -make_controller("lqr").gain_at_upright())


def test_a_users_catch_with_the_lqrs_gains_is_the_builtin_catch(plan, lqr_gains):
    """The composition runs the user's law where the built-in runs the LQR: the same gains give the
    same swing-up (to rounding), compiled equals numpy bit for bit, and the catch acts."""
    traj = (plan.t, plan.x, plan.u)
    builtin = SwingUp(trajectory=traj)
    mine = SwingUp(trajectory=traj, catch=state_feedback.controller(k=lqr_gains))
    assert mine.law is not builtin.law and mine.catch_name == "state_feedback"
    runs = {b: dipc.simulate(mine, HANGING_X0, backend=b, **KW) for b in ("compiled", "numpy")}
    assert runs["compiled"].settings["backend"] == "compiled"
    np.testing.assert_array_equal(runs["compiled"].x, runs["numpy"].x)
    ref = dipc.simulate(builtin, HANGING_X0, **KW)
    np.testing.assert_allclose(runs["compiled"].x, ref.x, atol=1e-9)
    assert runs["compiled"].status == "ok" and np.max(np.abs(runs["compiled"].x[-1])) < 1e-2
    # a catch that does nothing lets the links fall back after the plan: the catch is what holds them
    none = dipc.simulate(SwingUp(trajectory=traj, catch=hold_still.controller()), HANGING_X0, **KW)
    assert np.max(np.abs(dipc.tasks.wrap_angles(none.x[-1])[[2, 4]])) > 0.5


def test_the_compositions_key_holds_the_catchs():
    a, b = catch_law(state_feedback), catch_law(hold_still)
    assert a.parts == (state_feedback,) and a.key != b.key
    assert catch_law(state_feedback) is a  # one composition per law
    assert a.key != SwingUp.law.key


def test_a_catch_by_file_name_with_its_parameters(tmp_path, plan, lqr_gains):
    law_file = tmp_path / "mylaws.py"
    law_file.write_text(
        "import dipc\n\n"
        "@dipc.law(params=[dipc.Param('k', default=(0.0,) * 6, vector=6)])\n"
        "def pd(t, y, p):\n"
        "    u = 0.0\n"
        "    for i in range(6):\n"
        "        u -= p[i] * y[i]\n"
        "    return u\n"
    )
    plan_file = tmp_path / "plan.csv"
    write_plan(plan_file, plan.t, plan.x, plan.u)
    k = ",".join(repr(v) for v in lqr_gains)
    ctrl = make_controller("swingup", {"plan": str(plan_file), "catch": f"{law_file}:pd", "catch.k": k})
    assert ctrl.params_dict()["catch"] == f"{law_file}:pd"
    assert ctrl.params_dict()["catch_settings"] == {"k": k}
    r = dipc.simulate(ctrl, HANGING_X0, **KW)
    assert r.settings["backend"] == "compiled" and ctrl.law.name == "swingup+pd"
    ref = dipc.simulate(SwingUp(trajectory=(plan.t, plan.x, plan.u)), HANGING_X0, **KW)
    np.testing.assert_allclose(r.x, ref.x, atol=1e-9)
    # it travels to a sweep's worker: the catch by its file, the composition rebuilt there
    again = pickle.loads(pickle.dumps(ctrl))
    assert again.law.key == ctrl.law.key
    np.testing.assert_array_equal(again.packed(), ctrl.packed())
    # the sweeps route catch.PARAM to the swing-up
    argv = ["montecarlo", "--controller", "swingup", "--set", f"plan={plan_file}", "--set", f"catch={law_file}:pd",
            "--set", f"catch.k={k}", "--task", "swingup", "--phi1", "3.141592653589793", "--phi2", "3.141592653589793",
            "--u-max", "30", "--track-limit", "1", "--t-final", "2", "--n", "2", "--out", str(tmp_path / "mc")]  # fmt: skip
    assert main(argv) == 0


@pytest.mark.parametrize(
    "catch, settings, message",
    [
        ("swingup", {}, "catch: 'swingup' is a swing-up, not a stabiliser"),
        ("energy", {}, "catch: 'energy' is a swing-up"),
        ("lqr", {"q": "1"}, "catch: the built-in 'lqr' takes no parameters here"),
        ("nosuch.py:f", {}, "catch: controller 'nosuch.py:f': no file nosuch.py"),
        (42, {}, "catch: must be a name or a dipc controller"),
    ],
)
def test_bad_catches_are_refused_naming_catch(catch, settings, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        make_catcher(catch, settings)


def test_the_missing_plan_names_the_argument_and_the_flag(capsys):
    with pytest.raises(ValueError, match=r"^plan: the swing-up needs its plan \(plan=plan.csv of dipc swingup"):
        SwingUp()
    assert main(["simulate", "--controller", "swingup", "--task", "swingup"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["dipc simulate: error: --set plan: the swing-up needs its plan (--set plan=plan.csv of dipc swingup, "
                   "or trajectory=)"]  # fmt: skip


def test_cli_catch_options(tmp_path, capsys):
    out = tmp_path / "none"
    for argv, message in [
        (["--catch", "swingup"], "--catch: 'swingup' is a swing-up, not a stabiliser"),
        (["--catch", "lqr", "--catch-set", "q=1"], "--catch-set: the built-in 'lqr' takes no parameters here"),
        (["--catch-set", "k"], "--catch-set expects NAME=VALUE, got 'k'"),
    ]:
        assert main(["swingup", "--out", str(out), "--no-gif", *argv]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    assert not out.exists()
