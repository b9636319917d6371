"""Old names that keep working for one release, with a :class:`DeprecationWarning`.

* :func:`renamed_keywords`: a function's keyword renamed (``decimate=`` -> ``record_every=``); the
  old keyword is passed on under the new name, and giving both is a :class:`TypeError`.
* :func:`moved_attribute`: a name that left a package's top level (``dipc.mass_matrix`` ->
  ``dipc.model.mass_matrix``), for a module ``__getattr__``.
* :func:`renamed_attribute`: an attribute of a result renamed (``SimResult.success`` ->
  ``SimResult.completed``), as a read-only property.
* :data:`MOVED_MODULES`: modules that moved (``dipc.batch`` -> ``dipc.sim.batch``); the old path
  is a module that re-exports the names and warns when imported (:func:`warn_moved_module`).

This module imports no other dipc module, so every layer may use it.
"""

from __future__ import annotations

import functools
import importlib
import sys
import warnings
from collections.abc import Callable
from types import ModuleType
from typing import Any

__all__ = [
    "renamed_keywords",
    "moved_attribute",
    "renamed_attribute",
    "warn_renamed",
    "MOVED_MODULES",
    "warn_moved_module",
    "keep_over_module",
]


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` is deprecated in favour of ``new`` (removed in the next release)."""
    warnings.warn(
        f"{old} is deprecated and will be removed in the next release; use {new}",
        DeprecationWarning,
        stacklevel=stacklevel,
    )


def renamed_keywords(**renames: str) -> Callable[[Callable], Callable]:
    """Decorate a function whose keywords ``old=new`` were renamed.

    Examples
    --------
    >>> import warnings
    >>> @renamed_keywords(decimate="record_every")
    ... def f(*, record_every=1):
    ...     return record_every
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f(decimate=5), caught[0].category.__name__
    (5, 'DeprecationWarning')
    """

    def decorate(func: Callable) -> Callable:
        name = func.__name__

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            for old, new in renames.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{name}() got both {new}= and its deprecated name {old}=")
                    warn_renamed(f"{name}({old}=...)", f"{new}=")
                    kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        return wrapper

    return decorate


def moved_attribute(package: str, moved: dict[str, str], name: str) -> Any:
    """The object ``name`` that moved from ``package`` to the module ``moved[name]``, with a warning.

    Raises :class:`AttributeError` (as a module ``__getattr__`` must) for any other name.
    """
    if name not in moved:
        raise AttributeError(f"module {package!r} has no attribute {name!r}")
    module = moved[name]
    warn_renamed(f"{package}.{name}", f"{module}.{name} (import it from {module})")
    return getattr(importlib.import_module(module), name)


def renamed_attribute(old: str, new: str) -> property:
    """A read-only property ``old`` returning ``self.<new>`` with a :class:`DeprecationWarning`."""

    def getter(self: Any) -> Any:
        warn_renamed(f"{type(self).__name__}.{old}", f".{new}")
        return getattr(self, new)

    getter.__doc__ = f"Deprecated name of :attr:`{new}` (removed in the next release)."
    return property(getter)


#: Modules that moved into :mod:`dipc.sim` (issue 26): the old path and the new one.  Each old path
#: is a small module that re-exports the old module's public names and warns when it is imported.
MOVED_MODULES = {
    "dipc.simulate": "dipc.sim",
    "dipc.loop": "dipc.sim.loop",
    "dipc.simresult": "dipc.sim.result",
    "dipc.runargs": "dipc.sim.arguments",
    "dipc.batch": "dipc.sim.batch",
    "dipc.batch_inputs": "dipc.sim.batch_inputs",
    "dipc.batch_runs": "dipc.sim.batch_runs",
    "dipc.batch_result": "dipc.sim.batch_result",
    "dipc.batch_numpy": "dipc.sim.batch_numpy",
}


def warn_moved_module(old: str) -> None:
    """Warn that the module ``old`` moved to ``MOVED_MODULES[old]``; called by ``old`` as it is
    imported, the warning names the line that imports it."""
    # 4: this function's caller (the module being imported) is 3, the import statement 4 (the
    # frames of importlib in between are skipped by the warnings machinery)
    warn_renamed(f"the module {old}", f"{MOVED_MODULES[old]} (import its names from there)", stacklevel=4)


def keep_over_module(package: str, name: str) -> None:
    """Keep ``package.name`` what it is now when a submodule ``package.name`` is imported later.

    Importing a submodule binds it on its package; the deprecated module ``dipc.simulate`` would
    so replace the function ``dipc.simulate``.  The package's module gets a class whose
    ``__setattr__`` ignores a module bound to ``name`` (the submodule stays importable as usual:
    ``from dipc.simulate import SimResult``).
    """
    module = sys.modules[package]

    class Package(type(module)):
        def __setattr__(self, attr: str, value: Any) -> None:
            if attr == name and isinstance(value, ModuleType):
                return
            super().__setattr__(attr, value)

    module.__class__ = Package
