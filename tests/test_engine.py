"""Compiled engine: agreement with the numpy path, RNG, cache keying (no timings here)."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dipc
from dipc import engine, kernels
from dipc.sim.loop import rk4_step as _rk4_step
from dipc.tables import paper_x0

PAPER_X0 = paper_x0()


def _controllers():
    return {
        "none": None,
        "lqr": dipc.LQR(),
        "dbsmc-Delta5": dipc.DBSMC(Delta=5.0),
        "dbsmc-Delta0": dipc.DBSMC(Delta=0.0),
        "smc": dipc.SMC(),
    }


@pytest.mark.parametrize("name", list(_controllers()))
@pytest.mark.parametrize("extras", ["plain", "disturbed-saturated"])
def test_compiled_matches_numpy_1e12(name, extras):
    controller = _controllers()[name]
    kw = {"t_final": 2.0, "dt": 1e-3}
    if extras != "plain":
        rng = np.random.default_rng(7)
        kw.update(disturbance=rng.normal(0.0, 3.0, 2000), u_max=12.0, substeps=2, track_limit=3.0)
    a = dipc.simulate(controller, PAPER_X0, backend="numpy", **kw)
    b = dipc.simulate(controller, PAPER_X0, backend="compiled", **kw)
    assert b.settings["backend"] == "compiled"
    assert a.status == b.status and a.t_fail == b.t_fail and a.x.shape == b.x.shape
    for field in ("x", "u", "u_cmd"):
        assert np.max(np.abs(getattr(a, field) - getattr(b, field))) <= 1e-12, field


def test_auto_uses_engine():
    r = dipc.simulate(dipc.DBSMC(), PAPER_X0, t_final=0.05)
    assert r.settings["backend"] == "compiled"


def test_saturation_active_in_comparison():
    r = dipc.simulate(dipc.DBSMC(), PAPER_X0, t_final=0.2, u_max=12.0, backend="compiled")
    assert np.max(np.abs(r.u_cmd)) > 12.0 and np.max(np.abs(r.u)) <= 12.0 + 1e-12


def test_rk4_step_bitwise_equal_to_numpy_step():
    P = dipc.DIPCParams().as_array()
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = rng.normal(0, 1, 6)
        u = float(rng.normal(0, 10))
        ref = _rk4_step(x, u, P, 1e-3)
        out = engine.rk4_step(x, u, P, 1e-3, np.empty(6))
        np.testing.assert_array_equal(out, ref)


def test_derivative_tuple_equals_state_derivative():
    P = dipc.DIPCParams().as_array()
    x = np.array([0.1, -0.2, 0.3, 0.4, -0.5, 0.6])
    out = kernels.state_derivative(x, 2.0, P, np.empty(6))
    assert tuple(out) == kernels.derivative(x, 2.0, P)
    assert kernels.derivative(tuple(x), 2.0, P) == kernels.derivative(x, 2.0, P)


def test_failure_codes():
    assert engine.failure_code(np.zeros(6), -1.0, math.pi / 2) == 0
    assert engine.failure_code(np.array([0, 0, 2.0, 0, 0, 0.0]), -1.0, math.pi / 2) == 1
    assert engine.failure_code(np.array([2.0, 0, 0, 0, 0, 0.0]), 1.0, math.pi / 2) == 2
    assert engine.failure_code(np.array([np.nan, 0, 0, 0, 0, 0.0]), -1.0, math.pi / 2) == 3


# ------------------------------------------------------------------ counter-based noise

_M64 = (1 << 64) - 1


def _splitmix_ref(seed: int, j: int) -> int:
    z = (seed + (j + 1) * 0x9E3779B97F4A7C15) & _M64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _M64
    return z ^ (z >> 31)


def test_splitmix64_matches_reference_and_known_value():
    # first output of SplitMix64 seeded with 0 (the reference C implementation)
    assert int(engine.splitmix64(np.uint64(0), 0)) == 0xE220A8397B1DCDAF
    for seed in (0, 1, 12345, 2**63 + 5, 2**64 - 1):
        for j in (0, 1, 2, 999, 10**9):
            assert int(engine.splitmix64(np.uint64(seed), j)) == _splitmix_ref(seed, j)


def test_noise_series_documented_formula_and_statistics():
    dp = np.zeros(engine.DIST_LEN)
    dp[engine.DIST_FIELDS.index("noise_std")] = 2.0
    d = engine.disturbance_series(dp, 42, 20000, 1e-3)
    k = range(5)
    u1 = np.array([((_splitmix_ref(42, 2 * i) >> 11) + 0.5) / 2**53 for i in k])
    u2 = np.array([(_splitmix_ref(42, 2 * i + 1) >> 11) / 2**53 for i in k])
    np.testing.assert_allclose(d[:5], 2.0 * np.sqrt(-2 * np.log(u1)) * np.cos(2 * np.pi * u2), rtol=1e-14)
    assert abs(d.mean()) < 0.05 and abs(d.std() - 2.0) < 0.05
    np.testing.assert_array_equal(d, engine.disturbance_series(dp, 42, 20000, 1e-3))
    assert not np.array_equal(d, engine.disturbance_series(dp, 43, 20000, 1e-3))


def test_profiles_match_dipc_disturbances():
    from dipc import disturbances
    from dipc.sim.batch import KernelDisturbance

    for name, params in (
        ("sinusoid", {}),
        ("sinusoid", {"amplitude": 3.0, "freq": 0.7, "phase": 0.3}),
        ("bias", {"t_on": 0.25}),
        ("pulse", {"t_on": 0.1, "width": 0.05}),
    ):
        ref = disturbances.make_disturbance(name, 0.5, 1e-3, **params)
        got = KernelDisturbance.from_profile(name, **params).series(0.5, 1e-3)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13)


# ------------------------------------------------------------------ compile cache


def test_cache_dir_keyed_by_sources():
    info = engine.cache_info()
    assert info["key"] == engine.source_key()
    assert Path(info["dir"]).name == f"numba-{info['key']}"
    for name, path in info["functions"].items():
        assert path is not None and str(path).startswith(info["dir"]), name


def _copy_package(dest: Path) -> Path:
    pkg = dest / "dipc"
    shutil.copytree(Path(dipc.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    return pkg


def test_cached_sources_are_the_kernels_engine_tables_and_params():
    names = set(engine.CACHED_SOURCES)
    pkg = Path(dipc.__file__).parent
    for sub in ("kernels", "engine"):
        assert {f"{sub}/{p.name}" for p in (pkg / sub).glob("*.py")} <= names
    assert {"tables.py", "params.py"} <= names


@pytest.mark.parametrize("name", engine.CACHED_SOURCES)
def test_source_key_changes_with_each_cached_source(tmp_path, name):
    pkg = _copy_package(tmp_path)
    k0 = engine.source_key(pkg)
    assert k0 == engine.SOURCE_KEY  # the copy is the installed package
    f = pkg / name
    f.write_text(f.read_text() + "\n# edited\n")
    assert engine.source_key(pkg) != k0


def test_source_key_changes_with_a_new_module(tmp_path):
    pkg = _copy_package(tmp_path)
    k0 = engine.source_key(pkg)
    (pkg / "kernels" / "friction.py").write_text("X = 1\n")
    assert engine.source_key(pkg) != k0


def _dipc_imports(path: Path, pkg: Path) -> set[str]:
    """dipc modules imported by the file ``path`` (as paths relative to ``pkg``, without .py)."""
    import ast

    rel = path.relative_to(pkg).with_suffix("")
    base = list(rel.parts[:-1])
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            parts = base[: len(base) - (node.level - 1)] + (node.module.split(".") if node.module else [])
            targets = [parts] if node.module else [parts + [a.name] for a in node.names]
            for tp in targets:
                out.add("/".join(tp))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            mod = node.module if isinstance(node, ast.ImportFrom) else None
            names = [mod] if mod else [a.name for a in node.names]
            for m in names:
                if m == "dipc" or m.startswith("dipc."):
                    out.add("/".join(m.split(".")[1:]))
    return out


def test_every_import_of_a_cached_source_is_cached_or_python_only():
    """What the compiled code is built from is what the cache key covers: a cached source imports
    only other cached sources (or the declared Python-only glue)."""
    pkg = Path(dipc.__file__).parent
    cached = {n[:-3] for n in engine.CACHED_SOURCES}
    cached |= {n[: -len("/__init__")] for n in cached if n.endswith("/__init__")}
    allowed = {m.replace(".", "/") for m in engine.cache.PYTHON_ONLY_IMPORTS}
    for name in engine.CACHED_SOURCES:
        for mod in _dipc_imports(pkg / name, pkg):
            assert mod in cached or mod in allowed, f"{name} imports dipc.{mod.replace('/', '.')}, not in the cache key"


_PROBE = """
import numpy as np, dipc
from dipc import engine
from dipc.sim.loop import rk4_step as _rk4_step
P = dipc.DIPCParams().as_array()
x = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
a = engine.rk4_step(x, 1.5, P, 1e-2, np.empty(6))
b = _rk4_step(x, 1.5, P, 1e-2)
print(repr(float(np.max(np.abs(a - b)))), engine.SOURCE_KEY)
"""


@pytest.mark.slow
@pytest.mark.impl
def test_edit_of_kernels_invalidates_compiled_cache(tmp_path):
    """A changed kernel (the engine untouched) must not reuse the cached machine code."""
    pkg = tmp_path / "src" / "dipc"
    shutil.copytree(Path(dipc.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "src"), "DIPC_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("NUMBA_CACHE_DIR", None)

    def probe():
        out = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True, cwd=tmp_path
        )
        err, key = out.stdout.split()
        return float(err), key

    err0, key0 = probe()
    assert err0 == 0.0
    kfile = pkg / "kernels" / "physics.py"
    text = kfile.read_text()
    line = "return x[1], a0, x[3], a1, x[5], a2"
    assert line in text
    kfile.write_text(text.replace(line, "return 2.0 * x[1], a0, x[3], a1, x[5], a2"))
    err1, key1 = probe()
    assert key1 != key0
    assert err1 == 0.0  # recompiled from the edited kernels: still equal to the (edited) numpy path


def test_compile_inlined_type_keys_determine_the_numba_types():
    """compile_inlined's fast path: arguments with the same cheap key have the same numba type
    (layouts, read-only, dtypes, an int beyond int64, scalars, a tuple)."""
    import numba

    from dipc.engine.cache import _type_key

    a = np.zeros((4, 6))
    ro = np.zeros(3)
    ro.flags.writeable = False
    samples = [
        a, np.zeros((2, 6)), a[:, 1], a.T, np.asfortranarray(a), a[::2], np.zeros(3), ro, np.zeros(3, np.float32),
        np.zeros(3, np.int64), 1.5, 3, 2**63, True, None, np.uint64(7), np.float64(2.0),
        np.int32(1), (1.0, 2.0), (1.0,) * 6, (1, 2.0), (2.0, 1), (1.0, np.zeros(2)), ((1.0,), 2.0), (True, None),
    ]  # fmt: skip
    by_key = {}
    for s in samples:
        by_key.setdefault(_type_key(s), set()).add(numba.typeof(s))
    assert all(len(types) == 1 for types in by_key.values())  # so different types, different keys
    assert len(by_key) >= 18


def test_compile_inlined_fast_path_returns_the_compiled_signature():
    import numba

    @numba.njit
    def total(a, k):
        return a.sum() * k

    c = np.arange(6.0)
    strided = np.arange(12.0)[::2]
    s1 = engine.compile_inlined(total, (c, 2))
    assert engine.compile_inlined(total, (c + 1.0, 5)) is s1  # seen: the fast path
    s2 = engine.compile_inlined(total, (strided, 2))
    assert s1 != s2 and {s1, s2} <= set(total.overloads)
    assert s2 == (numba.typeof(strided), numba.typeof(2)) and total(strided, 2) == 60.0
    assert engine.compile_inlined(total, (c, 2**63)) not in (s1, s2)  # a uint64


_INLINE_PROBE = """
import re, sys
import numba, numpy as np, dipc
from dipc import engine
fn = engine.rk4_step if sys.argv[1] == "engine" else numba.njit(engine.rk4_step.py_func)
fn(np.array([0.0, 0.0, 0.1, 0.0, 0.05, 0.0]), 0.0, dipc.DIPCParams().as_array(), 1e-3, np.empty(6))
asm = fn.inspect_asm(fn.signatures[0])
print(" ".join(sorted(set(re.findall(r"movabsq\\s+\\$_ZN4dipc\\d+(\\w+?)B\\d", asm)))))
"""


@pytest.mark.impl
@pytest.mark.parametrize("how", ["engine", "plain"])
def test_a_direct_call_of_an_engine_function_compiles_inlined(tmp_path, how):
    """Every compilation of an engine function raises LLVM's inlining threshold (cache.with_inlining),
    a plain call from Python included: its machine code calls no kernel.  Numba's cache keeps one
    entry per signature whatever the threshold, so a direct call compiled at the default was loaded
    by every later run of that signature.  The control (``plain``: the same function through a plain
    ``numba.njit``) keeps the RK4 stages and the derivative as calls.  Fresh processes and caches,
    since a kernel compiled once in a process stays as it was compiled."""
    env = {**os.environ, "DIPC_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run(
        [sys.executable, "-c", _INLINE_PROBE, how], env=env, capture_output=True, text=True, check=True
    )
    called = set(out.stdout.split())
    kernel_calls = {c for c in called if c.startswith("kernels")}
    if how == "engine":
        assert kernel_calls == set(), called
    else:
        assert {"kernels10integrator11rk4_stages3", "kernels7physics12derivative_t"} <= kernel_calls, called


_FAULT_PROBE = """
import resource, statistics, sys
import numpy as np
import dipc
from dipc import engine
from dipc.bench import REALISTIC_FRICTION, realistic
from dipc.tables import paper_x0

N = 10_000
plant, real, d = dipc.DIPCParams().replace(**REALISTIC_FRICTION), realistic(), np.zeros(N)


def run():  # the result dropped at once, as in a loop of runs
    engine.simulate_one(dipc.DBSMC(), paper_x0(), plant, N, 1e-3, 1, d, None, None, real, 1)


def four():  # the records of such a run as four arrays of their own (the allocation before)
    for a in (np.empty((N + 2, 6)), np.empty(N + 2), np.empty(N + 2), np.empty((N + 2, 6))):
        a[...] = 0.0


fn = run if sys.argv[1] == "run" else four
fn(), fn()
faults = []
for _ in range(8):
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    fn()
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
print(statistics.median(faults))
"""


@pytest.mark.impl
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's allocator and ru_minflt")
def test_a_loop_of_realistic_runs_reuses_its_memory(tmp_path):
    """``simulate_one`` takes a run's records from one block (``single._outputs``): freed together,
    four arrays of 1.1 MB made glibc return the top of its heap each time, and every run of a loop
    faulted some 200 pages in afresh.  Fresh processes, since the allocator's
    thresholds depend on the process's history; the control (the same records as four arrays)
    shows that the allocator of this machine does trim."""

    def median_faults(what):
        out = subprocess.run(
            [sys.executable, "-c", _FAULT_PROBE, what], capture_output=True, text=True, check=True, timeout=300
        )
        return float(out.stdout)

    control = median_faults("four")
    if control < 100:
        pytest.skip(f"this allocator does not trim the heap here ({control} faults per loop of four arrays)")
    assert median_faults("run") < 20
