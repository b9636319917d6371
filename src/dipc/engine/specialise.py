"""One instance of the engine's compiled modules per law: :func:`for_law`.

numba compiles a function with the globals it reads frozen in, so the loops of :mod:`.single`,
:mod:`.lanes`, :mod:`.driver` and :mod:`.cost`, which call ``LAW`` / ``LAW_T`` of :mod:`.law`,
are loaded once more for each law, as the package ``dipc._engine_<key>``, whose ``law`` module
holds that law (and whose ``cache``, ``noise`` and ``summaries`` are the engine's own).  Each
instance compiles with the law inlined, as dipc's own laws always were, and caches in its own
directory, ``CACHE_DIR/laws/<key>`` (:func:`dipc.engine.cache.law_cache_dir`), keyed by the law's
name, its source file (:attr:`dipc.Law.key`) and the length of its parameter vector: a law compiles
once per machine, and an edit to its file selects a fresh directory.
"""

from __future__ import annotations

import importlib
import sys
import threading
import types
from typing import NamedTuple

import numba
from numba.extending import register_jitable

from . import cache

__all__ = [
    "LAW_MODULES",
    "LANE_PARAMS_MAX",
    "LawEngine",
    "LawCompileError",
    "for_law",
    "for_law_failure",
    "lane_reader",
]

#: The modules compiled once per law.
LAW_MODULES = ("single", "lanes", "driver", "cost")
#: The law-independent modules every instance shares.
SHARED_MODULES = ("cache", "noise", "summaries")
#: The longest parameter vector a law may have to run in the batch lanes (which read it as a tuple);
#: longer ones run one by one (:func:`dipc.engine.single.run_one`), with the same numbers.
LANE_PARAMS_MAX = 64
#: Modules whose laws are dipc's own (compiled without a probe).
BUILTIN_LAW_MODULES = ("dipc.kernels.laws",)


class LawCompileError(ValueError):
    """numba cannot compile a law: ``law`` (its name) and numba's first message line."""

    def __init__(self, law: str, message: str) -> None:
        super().__init__(f"law {law!r} does not compile with numba: {message}")
        self.law = law
        self.first_line = message


class LawEngine(NamedTuple):
    """The compiled modules of one law (``single``, ``lanes``, ``driver``, ``cost``) and whether its
    batch runs may use the lanes (``lanes_ok``)."""

    single: types.ModuleType
    lanes: types.ModuleType
    driver: types.ModuleType
    cost: types.ModuleType
    lanes_ok: bool


_ENGINES: dict = {}
#: Held while a law's modules are loaded (threads of a sweep may ask for the same law at once).
_LOCK = threading.RLock()
#: The laws numba could not compile in this process, and why (not probed again).
_FAILED: dict = {}


def lane_reader(plen: int):
    """``(WS, o, j) -> (WS[o, j], ..., WS[o + plen - 1, j])``: a lane's parameters as a tuple (the
    lanes read each row of the workspace as a unit-stride load across lanes, so the law's loop
    vectorises; a tuple of ``plen`` is written out since numba builds no tuple of a run-time length)."""
    items = "".join(f"WS[o + {i}, j], " for i in range(int(plen)))
    ns: dict = {}
    exec(f"def LANE_PARAMS(WS, o, j):\n    return ({items})\n", ns)  # noqa: S102 (generated from an int)
    return numba.njit(inline="always")(ns["LANE_PARAMS"])  # inlined in numba's IR, as the lanes' own readers


def _first_line(exc: BaseException) -> str:
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    for ln in lines:  # numba's first lines name the pipeline; the cause follows
        if not ln.startswith(("Failed in", "During:", "File ", "- Resolution", "Rewrite")):
            return ln[:300]
    return lines[0][:300] if lines else type(exc).__name__


_SIG_ARRAY = numba.types.Array(numba.float64, 1, "C", readonly=True)


def _jitted(fn):
    """``fn`` as a numba dispatcher (``fn`` itself when it is one), compiled for the engine's
    argument types ``(float64, 6 floats, read-only float64 array)``; :class:`LawCompileError` if not."""
    disp = fn
    if not isinstance(fn, numba.core.registry.CPUDispatcher):
        try:
            disp = numba.njit(cache=True)(fn)
        except Exception:  # no file to cache beside (an interactive law): compile without the cache
            disp = numba.njit(fn)
    return disp


def _probe(disp, name: str, nargs: int, p_type) -> None:
    sig = (numba.float64, numba.types.UniTuple(numba.float64, 6), p_type) + (numba.float64,) * (nargs - 3)
    try:
        disp.compile(sig)
    except Exception as exc:  # numba's TypingError and friends: one line naming the law
        raise LawCompileError(name, _first_line(exc)) from None


def _adapter(law_fn):
    """The engine's form ``(t, y, p, s1, c1, s2, c2)`` of a law without one."""

    def law_t(t, y, p, s1, c1, s2, c2):
        return law_fn(t, y, p)

    return register_jitable(law_t)


def _law_globals(law, plen: int):
    """``(LAW, LAW_T, lanes_ok)`` of ``law``: dipc's own kernels as they are; a user's law, or a
    composition with one (``law.parts``), probed."""
    builtin = getattr(law.fn, "__module__", "") in BUILTIN_LAW_MODULES and not law.parts
    if builtin:
        return law.fn, law.fn_t or _adapter(law.fn), plen <= LANE_PARAMS_MAX
    fn = _jitted(law.fn)
    _probe(fn, law.name, 3, _SIG_ARRAY)
    fn_t = None
    if law.fn_t is not None:
        fn_t = _jitted(law.fn_t)
        _probe(fn_t, law.name, 7, _SIG_ARRAY)
    lanes_ok = plen <= LANE_PARAMS_MAX
    if lanes_ok:
        try:
            _probe(fn_t or fn, law.name, 7 if fn_t else 3, numba.types.UniTuple(numba.float64, plen))
        except LawCompileError:
            lanes_ok = False  # the law does not take its parameters as a tuple: one by one
    return fn, fn_t or _adapter(fn), lanes_ok


def for_law_failure(law) -> str | None:
    """numba's first message line for ``law`` if it failed to compile in this process (any length)."""
    return next((why for key, why in _FAILED.items() if key.startswith(f"{law.key}-p")), None)


def for_law(law, plen: int) -> LawEngine:
    """The engine's compiled modules for ``law`` (a :class:`dipc.Law`) with ``plen`` parameters.

    Raises :class:`LawCompileError` when numba cannot compile the law (a user's; dipc's own always
    compile)."""
    eng = _ENGINES.get(f"{law.key}-p{int(plen)}")
    if eng is not None:
        return eng
    with _LOCK:
        return _for_law(law, plen)


def _for_law(law, plen: int) -> LawEngine:
    if not law.jit:
        raise LawCompileError(law.name, "a Python callable, not meant for numba (the numpy path)")
    key = f"{law.key}-p{int(plen)}"
    eng = _ENGINES.get(key)
    if eng is not None:
        return eng
    if key in _FAILED:
        raise LawCompileError(law.name, _FAILED[key])
    if getattr(law.fn, "__module__", "") in BUILTIN_LAW_MODULES and law.name == "none" and plen == 0:
        from . import cost, driver, lanes, single  # the canonical modules hold no control

        eng = LawEngine(single, lanes, driver, cost, True)
        _ENGINES[key] = eng
        return eng
    try:
        LAW, LAW_T, lanes_ok = _law_globals(law, int(plen))
    except LawCompileError as exc:
        _FAILED[key] = exc.first_line
        raise
    pkg_name = "dipc._engine_" + "".join(c if c.isalnum() else "_" for c in key)
    pkg = types.ModuleType(pkg_name)
    pkg.__path__ = [str(cache.PACKAGE_DIR / "engine")]
    pkg.__package__ = pkg_name
    sys.modules[pkg_name] = pkg
    for name in SHARED_MODULES:
        sys.modules[f"{pkg_name}.{name}"] = importlib.import_module(f"dipc.engine.{name}")
    lawmod = types.ModuleType(f"{pkg_name}.law")
    lawmod.LAW, lawmod.LAW_T, lawmod.PLEN = LAW, LAW_T, int(plen)
    lawmod.LANE_PARAMS = lane_reader(int(plen) if lanes_ok else 0)
    sys.modules[lawmod.__name__] = lawmod
    with cache.law_cache_dir(key):
        mods = [importlib.import_module(f"{pkg_name}.{name}") for name in LAW_MODULES]
    eng = LawEngine(*mods, lanes_ok)
    _ENGINES[key] = eng
    return eng
