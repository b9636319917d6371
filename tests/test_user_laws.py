"""A user's law through dipc: the same numbers as the built-in law, every path (docs/custom-controllers.md)."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import dipc
from dipc.controllers import make_controller, resolve
from dipc.sim.arguments import Note
from dipc.sim.batch import simulate_batch

ROOT = Path(__file__).resolve().parent.parent
USER_LQR = f"{ROOT}/examples/user_lqr.py:lqr"
BAD = f"{ROOT}/tests/data/bad_laws.py"
X0 = np.array(dipc.PAPER_X0, dtype=float)
REALISM = dipc.Realism(noise_std=0.001, delay=0.003, tau_u=0.01, quant_phi=2 * np.pi / 4096, velocity="diff")


def _user_lqr():
    return make_controller(USER_LQR)


def test_user_lqr_is_a_law_with_declared_parameters():
    law = resolve(USER_LQR)
    assert isinstance(law, dipc.Law) and [p.name for p in law.params] == ["K", "x_ref"]
    ctrl = _user_lqr()
    np.testing.assert_array_equal(ctrl.packed(), dipc.LQR().packed())
    np.testing.assert_allclose(ctrl.gain_at_upright(), dipc.LQR().gain_at_upright(), rtol=1e-6)


@pytest.mark.parametrize("realism", [None, REALISM], ids=["ideal", "realism"])
@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_user_lqr_equals_the_builtin_bit_for_bit(backend, realism):
    kw = dict(t_final=2.0, backend=backend, realism=realism, seed=3, u_max=30.0)
    a = dipc.simulate(_user_lqr(), X0, **kw)
    b = dipc.simulate(dipc.LQR(), X0, **kw)
    assert a.x.tobytes() == b.x.tobytes() and a.u.tobytes() == b.u.tobytes()
    assert a.settings["backend"] == backend


@pytest.mark.parametrize("realism", [None, REALISM], ids=["ideal", "realism"])
@pytest.mark.parametrize("lanes", [1, 16], ids=["one-by-one", "lanes"])
def test_user_lqr_in_the_batch_equals_the_builtin(lanes, realism):
    x0s = np.tile(X0, (40, 1))
    x0s[:, 2] = np.linspace(-0.4, 0.4, 40)
    kw = dict(t_final=1.0, realism=realism, seed=5, lanes=lanes, u_max=40.0)
    a = simulate_batch(_user_lqr(), x0s, **kw)
    b = simulate_batch(dipc.LQR(), x0s, **kw)
    for k in b.metrics:
        assert a.metrics[k].tobytes() == b.metrics[k].tobytes(), k
    assert a.x_final.tobytes() == b.x_final.tobytes() and a.code.tolist() == b.code.tolist()


def test_a_batch_mixing_builtin_and_user_laws():
    x0s = np.tile(X0, (6, 1))
    ctrls = [dipc.LQR(), _user_lqr(), dipc.DBSMC(), _user_lqr(), None, dipc.SMC()]
    mixed = simulate_batch(ctrls, x0s, t_final=0.5)
    for i, c in enumerate(ctrls):
        one = dipc.simulate(c, x0s[i], t_final=0.5, backend="compiled")
        assert mixed.x_final[i].tobytes() == one.x[-1].tobytes(), i


def test_a_law_written_in_a_test_runs_compiled_and_equals_numpy():
    @dipc.law(params=[dipc.Param("k", "N/SI", "gains", vector=6, default=tuple(dipc.LQR().K))])
    def neg(t, y, p):
        return -(p[0] * y[0] + p[1] * y[1] + p[2] * y[2] + p[3] * y[3] + p[4] * y[4] + p[5] * y[5])

    a = dipc.simulate(neg, X0, t_final=1.0, backend="compiled")
    b = dipc.simulate(neg, X0, t_final=1.0, backend="numpy")
    assert a.x.tobytes() == b.x.tobytes()


def test_a_law_numba_cannot_compile_falls_back_only_on_auto():
    ctrl = make_controller(f"{BAD}:uses_a_dict")
    with pytest.raises(ValueError, match="backend='compiled': law 'uses_a_dict' does not compile with numba"):
        dipc.simulate(ctrl, X0, t_final=0.1, backend="compiled")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run = dipc.simulate(ctrl, X0, t_final=0.1)
    notes = [w for w in caught if issubclass(w.category, Note)]
    assert len(notes) == 1 and "numpy path" in str(notes[0].message)
    assert run.settings["backend"] == "numpy"


def test_a_law_returning_nan_ends_the_run_as_diverged():
    ctrl = make_controller(f"{BAD}:nan_law")
    for backend in ("numpy", "compiled"):
        run = dipc.simulate(ctrl, X0, t_final=0.5, backend=backend)
        assert run.status == "diverged", backend
    res = simulate_batch(ctrl, np.stack([X0, np.zeros(6)]), t_final=0.5)
    assert res.code.tolist() == [int(dipc.Status.DIVERGED), 0]


def test_a_python_callable_runs_on_the_numpy_path():
    ctrl = make_controller(f"{BAD}:python_pd")
    run = dipc.simulate(ctrl, X0, t_final=1.0)
    ref = dipc.simulate(dipc.LQR(), X0, t_final=1.0, backend="numpy")
    assert run.settings["backend"] == "numpy" and run.x.tobytes() == ref.x.tobytes()
    with pytest.raises(ValueError, match="backend='compiled'"):
        dipc.simulate(ctrl, X0, t_final=0.1, backend="compiled")


def _dipc(*argv, cwd=None):
    return subprocess.run([sys.executable, "-m", "dipc", *argv], capture_output=True, text=True, cwd=cwd, timeout=900)


def test_cli_user_law_gives_the_builtin_run(tmp_path):
    a, b = tmp_path / "user.json", tmp_path / "lqr.json"
    r1 = _dipc("simulate", "--controller", USER_LQR, "--phi1", "0.2", "--t-final", "1", "--output", str(a))
    r2 = _dipc("simulate", "--controller", "lqr", "--phi1", "0.2", "--t-final", "1", "--output", str(b))
    assert r1.returncode == 0 and r2.returncode == 0, r1.stderr + r2.stderr
    ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
    for key in ("t", "x0", "phi1", "phi2", "u", "status"):
        assert ja[key] == jb[key], key


@pytest.mark.parametrize(
    "value, message",
    [
        ("no/such/file.py:lqr", "no file no/such/file.py"),
        ("no_such_module_xyz:lqr", "cannot import no_such_module_xyz"),
        (f"{BAD}:missing", "has no attribute 'missing'"),
        (f"{BAD}:NOT_A_LAW", "float is not a law"),
        (f"{BAD}:two_args_and_more", "takes (t, y)"),
        (f"{BAD}:returns_text", "returns str, not a number"),
        ("unknown_name", "unknown controller 'unknown_name'"),
    ],
)
def test_cli_bad_controllers_exit_2_with_one_line(tmp_path, value, message):
    out = tmp_path / "run.json"
    r = _dipc("simulate", "--controller", value, "--t-final", "0.1", "--output", str(out))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--controller" in lines[0] and message in lines[0], r.stderr
    assert not out.exists()


def test_cli_unknown_parameter_of_a_user_law(tmp_path):
    r = _dipc("simulate", "--controller", USER_LQR, "--set", "gain=3", "--t-final", "0.1")
    assert r.returncode == 2 and "--set" in r.stderr and "'gain'" in r.stderr and "valid: K, x_ref" in r.stderr
    r = _dipc("controllers", USER_LQR)
    assert r.returncode == 0 and "K" in r.stdout and "x_ref" in r.stdout


def test_a_python_callable_in_the_batch_gives_the_numpy_runs():
    """A plain callable (t, y) -> u through simulate_batch: the numpy loop, run by run (over processes
    from 8 runs on), with the summaries the compiled LQR gives (the callable is the LQR's law)."""
    lqr = dipc.LQR()

    def policy(t, y):
        return lqr(t, y)

    x0s = np.tile(X0, (9, 1))
    x0s[:, 2] = np.linspace(-0.3, 0.3, 9)
    a = simulate_batch(policy, x0s, t_final=0.5, realism=REALISM, seed=2)
    b = simulate_batch(lqr, x0s, t_final=0.5, realism=REALISM, seed=2)
    for k in b.metrics:
        assert a.metrics[k].tobytes() == b.metrics[k].tobytes(), k
    assert a.x_final.tobytes() == b.x_final.tobytes()
    one = dipc.simulate(policy, x0s[3], t_final=0.5, realism=REALISM, seed=int(dipc.sim.batch.derive_seeds(2, 9)[3]))
    assert one.x[-1].tobytes() == a.x_final[3].tobytes()


def test_sweep_csv_is_the_same_bytes_for_the_user_and_the_builtin_law(tmp_path):
    outs = {}
    for name in ("lqr", USER_LQR):
        d = tmp_path / ("user" if name == USER_LQR else "lqr")
        r = _dipc("roa", "--controller", name, "--grid", "5x5", "--t-final", "2", "--out", str(d))
        assert r.returncode == 0, r.stderr
        outs[name] = d
    csv_a = sorted(outs["lqr"].glob("*.csv"))
    csv_b = sorted(outs[USER_LQR].glob("*.csv"))
    assert csv_a and [p.name for p in csv_a] == [p.name for p in csv_b]
    for pa, pb in zip(csv_a, csv_b):
        ta = pa.read_text().replace("lqr", "X")
        tb = pb.read_text().replace(USER_LQR, "X").replace("lqr", "X")
        assert ta == tb, pa.name


def test_a_mixed_comma_list_runs_side_by_side(tmp_path):
    r = _dipc("roa", "--controller", f"lqr,{USER_LQR}", "--grid", "3x3", "--t-final", "1", "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr


def test_an_entry_point_adds_a_law_by_name(tmp_path):
    """A package's entry point in the group dipc.controllers: `dipc controllers` lists it and
    `--controller NAME` runs it."""
    dist = tmp_path / "mylaws-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: mylaws\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[dipc.controllers]\nuserlqr = user_lqr:lqr\n")
    env = {**__import__("os").environ, "PYTHONPATH": f"{tmp_path}:{ROOT / 'examples'}"}
    run = subprocess.run(
        [sys.executable, "-m", "dipc", "controllers"], capture_output=True, text=True, env=env, timeout=600
    )
    assert run.returncode == 0 and "userlqr: LQR written by a user" in run.stdout, run.stderr
    out = tmp_path / "r.json"
    run = subprocess.run(
        [sys.executable, "-m", "dipc", "simulate", "--controller", "userlqr", "--t-final", "0.2", "--output", str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert run.returncode == 0 and json.loads(out.read_text())["status"] == "ok", run.stderr


def test_analyze_a_user_law_by_finite_differences(tmp_path):
    out = tmp_path / "a.json"
    r = _dipc("analyze", "--controller", USER_LQR, "--no-run", "--json", str(out))
    assert r.returncode == 0, r.stderr
    a = json.loads(out.read_text())
    from dipc.analysis.linear import closed_loop

    ref = closed_loop(dipc.LQR())
    ev = np.sort_complex(np.array([complex(*z) for z in a["eigenvalues"]]))
    np.testing.assert_allclose(ev, np.sort_complex(ref.eigenvalues), rtol=1e-5, atol=1e-6)
    assert a["stable"] is True


def test_tune_a_user_law_with_declared_bounds(tmp_path):
    out = tmp_path / "t"
    law = f"{ROOT}/examples/pd_law.py:pd"
    fast = ["--scenarios", "4", "--t-final", "0.5", "--budget", "6", "--seed", "0", "--no-progress"]
    r = _dipc("tune", "--controller", law, "--out", str(out), *fast)
    assert r.returncode == 0, r.stderr
    best = (out / "best.toml").read_text()
    assert f'name = "{law}"' in best and "k1" in best


@pytest.mark.parametrize("delay", [0.0, 0.003])
def test_a_time_varying_law_sees_the_same_time_on_both_paths(delay):
    """With a delay the compiled loop holds commands, the numpy loop measurements: the law must see
    the time of the sample it commands on both (t = k dt)."""
    lqr = make_controller(USER_LQR)

    @dipc.law(params=[dipc.Param("K", "", "", vector=6, default=tuple(lqr.values["K"]))])
    def tracking(t, y, p):
        u = 3.0 * (t - 0.05)
        for i in range(6):
            u -= p[i] * y[i]
        return u

    real = dipc.Realism(delay=delay, noise_std=1e-4)
    a = dipc.simulate(tracking, X0, t_final=0.3, realism=real, seed=1, backend="numpy")
    b = dipc.simulate(tracking, X0, t_final=0.3, realism=real, seed=1, backend="compiled")
    assert a.u.tobytes() == b.u.tobytes() and a.x.tobytes() == b.x.tobytes()


def test_a_law_numba_cannot_compile_runs_in_the_batch_with_one_note():
    ctrl = make_controller(f"{BAD}:uses_a_dict")
    x0s = np.tile(X0, (5, 1))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = simulate_batch(ctrl, x0s, t_final=0.2)
        simulate_batch([ctrl, dipc.LQR()], x0s[:2], t_final=0.2)
    notes = [w for w in caught if issubclass(w.category, Note)]
    assert len(notes) == 2 and all("numpy loop" in str(w.message) for w in notes)  # one per call
    one = dipc.simulate(ctrl, X0, t_final=0.2, backend="numpy")
    assert res.x_final[0].tobytes() == one.x[-1].tobytes()


def test_tune_a_law_numba_cannot_compile(tmp_path):
    """dipc tune of a law with declared bounds that runs on the numpy path (small sizes)."""
    out = tmp_path / "t"
    fast = ["--scenarios", "3", "--t-final", "0.2", "--budget", "4", "--seed", "0", "--no-progress"]
    r = _dipc("tune", "--controller", f"{BAD}:uses_a_dict", "--out", str(out), *fast)
    assert r.returncode == 0, r.stderr
    assert "uses_a_dict" in (out / "best.toml").read_text()


def test_a_law_from_a_file_pickles_as_its_path(tmp_path):
    """A sweep's worker (another process, another working directory) rebuilds a law made from a
    file by its absolute path."""
    import pickle

    c = make_controller(USER_LQR, {"x_ref": "0.1,0,0,0,0,0"})
    d = make_controller(f"{BAD}:python_pd")
    blob = tmp_path / "c.pkl"
    blob.write_bytes(pickle.dumps((c, d)))
    code = (
        "import pickle, sys; c, d = pickle.loads(open(sys.argv[1], 'rb').read()); "
        "print(c.name, repr(float(c.packed()[6])), repr(float(d(0.0, [0.1, 0, 0, 0, 0, 0]))))"
    )
    r = subprocess.run([sys.executable, "-c", code, str(blob)], capture_output=True, text=True, cwd="/", timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["user_lqr.py:lqr", "0.1", repr(float(d(0.0, [0.1, 0, 0, 0, 0, 0])))]


def test_a_user_law_drives_the_gym_env_example(monkeypatch, capsys):
    pytest.importorskip("gymnasium")
    import runpy

    argv = ["gym_controller.py", "--controller", USER_LQR, "--steps", "30"]
    monkeypatch.setattr(sys, "argv", argv)
    with pytest.raises(SystemExit) as exc:
        runpy.run_path(str(ROOT / "examples" / "gym_controller.py"), run_name="__main__")
    assert exc.value.code == 0
    assert "30 steps" in capsys.readouterr().out
