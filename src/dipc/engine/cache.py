"""The compile cache of the engine, keyed by every source file the compiled code is built from.

Compile cache
-------------
Every function is ``numba.njit(cache=True)``.  numba validates a cache entry only against the
file that *defines* the function, but these functions inline :mod:`dipc.kernels` and the other
engine modules and read constants of :mod:`dipc.tables` and :mod:`dipc.params`, so an edit to one
of those alone would silently reuse stale machine code.  The cache therefore lives in a directory
keyed by a SHA-256 of every such source file (:data:`CACHED_SOURCES`: each ``.py`` file of the
``kernels`` and ``engine`` packages, ``tables.py`` and ``params.py``) and the numba version
(:data:`SOURCE_KEY`, :data:`CACHE_DIR`): changing any of them selects a fresh, empty directory.
Base directory, in order: ``$DIPC_CACHE_DIR``; ``$NUMBA_CACHE_DIR/dipc``; the
package's ``__pycache__`` when writable; ``$XDG_CACHE_HOME/dipc`` (``~/.cache/dipc``).  Key
directories of other sources unused for a day are pruned when a new key is first used.

Inlining
--------
numba compiles each kernel as a function of its own, and at LLVM's default inlining threshold the
larger ones (the RK4 step, the laws) stay calls.  Every function made by :func:`jit` therefore
compiles with the threshold raised to :data:`INLINE_THRESHOLD` (:func:`inlining`), however it is
reached: a call from Python, a compiled caller, :func:`compile_inlined`.  The loops become
straight-line code.  (The threshold is not part of numba's cache index, which holds one entry per
signature, so a single compilation at the default, a direct call from a test say, was cached and
then loaded by every later run of that signature: the run without friction of
``scripts/realistic_cost.py`` read 163-168 ns/step instead of 120-126.  Hence a rule with no
exception.)
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
import warnings
from contextlib import contextmanager
from pathlib import Path

import numba
import numpy as np

__all__ = [
    "CACHED_SOURCES",
    "PYTHON_ONLY_IMPORTS",
    "source_key",
    "SOURCE_KEY",
    "CACHE_DIR",
    "jit",
    "law_cache_dir",
    "INLINE_THRESHOLD",
    "inlining",
    "with_inlining",
    "compile_inlined",
    "cache_info",
    "check_cache_locations",
]

#: The ``dipc`` package directory.
PACKAGE_DIR = Path(__file__).resolve().parent.parent
#: Packages (directories of ``dipc``) and modules whose code or constants numba compiles into the
#: engine's functions: the cache key covers every ``.py`` file of them.
CACHED_PACKAGES = ("kernels", "engine")
CACHED_MODULES = ("tables.py", "params.py")
#: Modules imported by the cached sources that contribute no compiled code (the Python glue that
#: reads a controller's packed vector); ``tests/test_engine.py`` checks that every other import of
#: a cached source is itself cached.
PYTHON_ONLY_IMPORTS = ("controllers.base",)


def cached_sources(directory: Path | str = PACKAGE_DIR) -> tuple[str, ...]:
    """Paths (relative to the ``dipc`` directory ``directory``, sorted) of every cached source file."""
    directory = Path(directory)
    names = [f"{pkg}/{p.name}" for pkg in CACHED_PACKAGES for p in (directory / pkg).glob("*.py")]
    return tuple(sorted(names + list(CACHED_MODULES)))


#: Sources whose code is compiled into the engine's functions (the cache key covers them).
CACHED_SOURCES = cached_sources()


def source_key(directory: Path | str = PACKAGE_DIR) -> str:
    """16 hex digits of SHA-256 over :func:`cached_sources` of the ``dipc`` directory ``directory``
    (their names and contents) and numba's version."""
    h = hashlib.sha256()
    for name in cached_sources(directory):
        h.update(name.encode())
        h.update(Path(directory, name).read_bytes())
    h.update(numba.__version__.encode())
    return h.hexdigest()[:16]


def _cache_base() -> Path:
    env = os.environ.get("DIPC_CACHE_DIR")
    if env:
        return Path(env)
    if numba.config.CACHE_DIR:
        return Path(numba.config.CACHE_DIR) / "dipc"
    pyc = PACKAGE_DIR / "__pycache__"
    try:
        pyc.mkdir(exist_ok=True)
        if os.access(pyc, os.W_OK):
            return pyc
    except OSError:
        pass
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dipc"


def _prepare_cache_dir(base: Path, key: str) -> Path:
    path = base / f"numba-{key}"
    if not path.is_dir():
        try:
            now = time.time()
            for old in base.glob("numba-*"):
                if old != path and old.is_dir() and now - old.stat().st_mtime > 86400:
                    shutil.rmtree(old, ignore_errors=True)
            path.mkdir(parents=True, exist_ok=True)
        except OSError:
            pass
    return path


SOURCE_KEY = source_key()
CACHE_DIR = _prepare_cache_dir(_cache_base(), SOURCE_KEY)
_COMPILED = {}
#: The directory :func:`jit` caches in: :data:`CACHE_DIR`, or a law's own (:func:`law_cache_dir`).
_JIT_DIR = [CACHE_DIR]


@contextmanager
def law_cache_dir(key: str):
    """Functions made by :func:`jit` inside this block cache in ``CACHE_DIR/laws/<key>`` (the engine's
    modules compiled for one law, :func:`dipc.engine.for_law`: numba names a cache entry by the module's
    last name and the function, so each law's instance needs a directory of its own)."""
    path = CACHE_DIR / "laws" / key
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        pass
    _JIT_DIR.append(path)
    try:
        yield path
    finally:
        _JIT_DIR.pop()


def jit(parallel: bool = False, **kw):
    """``numba.njit(cache=True)`` with the cache in :data:`CACHE_DIR` (numba reads
    ``config.CACHE_DIR`` when the decorator builds the cache locator, so it is set only then),
    compiling with LLVM's inlining threshold raised (:func:`with_inlining`)."""

    def deco(fn):
        old = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = str(_JIT_DIR[-1])
        try:
            disp = numba.njit(cache=True, parallel=parallel, fastmath=False, error_model="numpy", **kw)(fn)
        finally:
            numba.config.CACHE_DIR = old
        disp = with_inlining(disp)
        _COMPILED[f"{fn.__module__}.{fn.__name__}"] = disp
        return disp

    return deco


#: LLVM's inlining threshold while the engine's entry points compile.  numba compiles every kernel
#: as a function of its own and LLVM's default threshold (250) leaves the larger ones (the RK4 step,
#: the laws) as calls; inlined, the loops become straight-line code that the loop vectoriser can turn
#: into SIMD across the lanes of a batch, and the single-run loop drops the call overhead.
INLINE_THRESHOLD = 5000


def _default_inline_threshold() -> int:
    # LLVM's threshold for numba's optimisation level (what holds when the option is not set)
    return 250 if int(numba.config.OPT) > 2 else 225


#: Types whose numba type is fixed by the Python type alone.
_PLAIN_TYPES = (float, bool, type(None))

#: ``(dispatcher, argument type keys) -> signature`` of the calls :func:`compile_inlined` has seen.
_SEEN: dict = {}


def _type_key(a):
    """A cheap stand-in for ``numba.typeof(a)`` that determines it: for an array its dtype, number
    of dimensions, layout, writeability and alignment (what numba's ``Array`` type holds; reading
    them is ~25x faster than ``numba.typeof``), for an ``int`` whether it fits in int64 (numba types
    larger ones as uint64), for ``float``, ``bool``, ``None`` and numpy's number scalars the Python
    type, for a tuple the keys of its items (numba types a tuple by its items' types; the friction
    coefficients are a 6-tuple, whose ``numba.typeof`` took 8 us); anything else is its numba type."""
    t = type(a)
    if t is np.ndarray:
        f = a.flags
        return (a.dtype, a.ndim, f.c_contiguous, f.f_contiguous, f.writeable, f.aligned)
    if t is int:
        return (int, -(2**63) <= a < 2**63)
    if t in _PLAIN_TYPES or isinstance(a, (np.number, np.bool_)):
        return t
    if t is tuple:
        return (tuple, *(_type_key(e) for e in a))
    return numba.typeof(a)


#: Nesting depth of :func:`inlining` (a compilation compiles its callees inside its own).
_INLINING_DEPTH = [0]


@contextmanager
def inlining():
    """Hold numba's compiler lock with LLVM's inlining threshold at :data:`INLINE_THRESHOLD`.

    The option is process-wide, so it is raised only while the outermost of nested blocks runs and
    then reset to LLVM's default for numba's optimisation level: other numba code of the process
    compiles as it would without dipc."""
    import llvmlite.binding as llvm
    from numba.core.compiler_lock import global_compiler_lock

    with global_compiler_lock:
        if _INLINING_DEPTH[0] == 0:
            llvm.set_option("dipc", f"-inline-threshold={INLINE_THRESHOLD}")
        _INLINING_DEPTH[0] += 1
        try:
            yield
        finally:
            _INLINING_DEPTH[0] -= 1
            if _INLINING_DEPTH[0] == 0:
                llvm.set_option("dipc", f"-inline-threshold={_default_inline_threshold()}")


def with_inlining(dispatcher):
    """``dispatcher`` (a numba dispatcher), made to run every compilation of its own inside
    :func:`inlining`: numba compiles or loads a signature through ``dispatcher.compile`` whether
    the call comes from Python or from compiled code, so no path compiles at the default."""
    if not hasattr(dispatcher, "overloads"):  # NUMBA_DISABLE_JIT=1: a plain Python function
        return dispatcher
    plain = dispatcher.compile

    def compile(sig):
        with inlining():
            return plain(sig)

    compile.__doc__ = plain.__doc__
    dispatcher.compile = compile
    return dispatcher


def compile_inlined(dispatcher, args):
    """Compile (or load from the cache) ``dispatcher`` for the types of ``args`` inside
    :func:`inlining`; returns the signature.

    A call whose argument types were seen before returns at once (:func:`_type_key`:
    ``numba.typeof`` costs about 5 us per array, some 60 us of a 1 ms run's call).
    """
    if not hasattr(dispatcher, "overloads"):  # NUMBA_DISABLE_JIT=1: a plain Python function
        return None
    key = (dispatcher, tuple(_type_key(a) for a in args))
    sig = _SEEN.get(key)
    if sig is not None and sig in dispatcher.overloads:
        return sig
    sig = tuple(numba.typeof(a) for a in args)
    if sig not in dispatcher.overloads:
        with inlining():
            dispatcher.compile(sig)
    _SEEN[key] = sig
    return sig


def cache_info() -> dict:
    """Where each compiled function caches: ``{"key", "dir", "functions": {name: path}}``."""
    funcs = {}
    for name, disp in _COMPILED.items():
        cache = getattr(disp, "_cache", None)
        funcs[name] = getattr(cache, "_cache_path", None)
    return {"key": SOURCE_KEY, "dir": str(CACHE_DIR), "functions": funcs}


def check_cache_locations() -> None:
    for name, path in cache_info()["functions"].items():
        if path is not None and not str(path).startswith(str(CACHE_DIR)):
            warnings.warn(
                f"dipc.engine: numba caches {name} in {path}, not in {CACHE_DIR}; a change to "
                "the kernels may not invalidate it (run with DIPC_CACHE_DIR set to a writable directory)",
                RuntimeWarning,
                stacklevel=2,
            )
            return


check_cache_locations()
