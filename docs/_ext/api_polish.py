"""Sphinx extension: small fixes to the generated API reference.

* **A module shadowed by a re-export.**  A package that imports a function under the name of one
  of its modules hides the module from attribute lookup; autosummary resolves the name by attribute
  first and would write the module's page as the function's.  Here a name that is an importable
  module resolves to the module.  (The deprecated module ``dipc.simulate``, beside the function
  ``dipc.simulate``, is left out of the reference by ``conf.py``: it is never resolved.)
* **Links to re-exported names.**  Each object is documented once, on the page of the module that
  defines it (``dipc.controllers.dbsmc.DBSMC``); a reference to the name users import
  (``:class:`dipc.DBSMC```) is resolved through the object's ``__module__`` and ``__qualname__`` to
  that page.
* **Long values.**  A module constant's value is shown in its signature; a repr longer than
  ``api_polish_max_value`` characters (a table of criteria) is cut, with an ellipsis.
* **A leading dot is relative, as in an import.**  In the docstring of ``dipc.engine.specialise``,
  ``:mod:`.law``` means the sibling ``dipc.engine.law``; Sphinx reads the dot as "search every
  module for a name ending in ``.law``" and warns when two match (``dipc.controllers.law`` too).
  Such a reference goes to the name relative to the module's package where that exists and Sphinx's
  own first choice (the name inside the current module or class) does not; a reference Sphinx would
  resolve unambiguously resolves as before.
* ``Bases: object`` is not shown.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import sys
from types import ModuleType

from docutils import nodes
from sphinx import addnodes
from sphinx.transforms.post_transforms import SphinxPostTransform

__all__ = ["setup"]


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError, AttributeError):
        return False


def _prefer_modules(import_by_name):
    def wrapped(name: str, *args, **kwargs):
        obj, parent, modname = import_by_name(name, *args, **kwargs)
        if not isinstance(obj, ModuleType) and _is_module(name):
            return importlib.import_module(name), None, name
        return obj, parent, modname

    wrapped.__wrapped__ = import_by_name
    return wrapped


def _lookup(target: str):
    """The object ``target`` (``pkg.mod.Name`` or ``pkg.Name.attr``) names, or None."""
    parts = target.split(".")
    for i in range(len(parts) - 1, 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        try:
            for part in parts[i:]:
                obj = getattr(obj, part)
        except AttributeError:
            return None
        return obj
    return None


def _canonical(obj) -> str | None:
    if not (inspect.isclass(obj) or inspect.isroutine(obj)):
        return None
    module, qualname = getattr(obj, "__module__", None), getattr(obj, "__qualname__", None)
    return f"{module}.{qualname}" if module and qualname else None


def _resolve_reexport(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    if "." not in target or not target.startswith("dipc"):
        return None
    canonical = _canonical(_lookup(target))
    if canonical is None:  # an attribute or method of a re-exported class: dipc.Law.key
        owner, _, attr = target.rpartition(".")
        owner_obj = _lookup(owner) if "." in owner else None
        if inspect.isclass(owner_obj) and _canonical(owner_obj):
            canonical = f"{_canonical(owner_obj)}.{attr}"
    if canonical is None or canonical == target:
        return None
    domain = env.get_domain("py")
    return domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], canonical, node, contnode)


class RelativeReferences(SphinxPostTransform):
    """``:mod:`.law``` in a module of ``dipc.engine``: ``dipc.engine.law`` (see the module docstring)."""

    default_priority = 5  # before Sphinx's ReferencesResolver (10)

    def run(self, **kwargs) -> None:
        domain = self.env.get_domain("py")
        known = set(domain.objects) | set(domain.modules)
        for node in self.document.findall(addnodes.pending_xref):
            if node.get("refdomain") != "py" or not node.get("refspecific"):
                continue
            modname, classname, target = node.get("py:module"), node.get("py:class"), node.get("reftarget", "")
            if not modname or not target:
                continue
            if f"{modname}.{target}" in known or (classname and f"{modname}.{classname}.{target}" in known):
                continue
            module = sys.modules.get(modname)
            package = modname if hasattr(module, "__path__") else modname.rpartition(".")[0]
            if package and f"{package}.{target}" in known:
                node["reftarget"] = f"{package}.{target}"
                node["refspecific"] = False


def _drop_object_base(app, name, obj, options, bases) -> None:
    bases[:] = [b for b in bases if b is not object]


def _shorten_values(app, doctree) -> None:
    limit = app.config.api_polish_max_value
    for desc in doctree.findall(addnodes.desc):
        if desc.get("objtype") not in ("data", "attribute"):
            continue
        for annotation in desc.findall(addnodes.desc_annotation):
            if not any(isinstance(c, addnodes.desc_sig_punctuation) and c.astext() == "=" for c in annotation):
                continue
            for text in list(annotation.findall(nodes.Text)):
                value = str(text)
                if len(value) > limit:
                    text.parent.replace(text, nodes.Text(value[:limit].rstrip() + " …"))


def setup(app):
    import sphinx.ext.autosummary as autosummary

    app.add_config_value("api_polish_max_value", 120, "env", int)
    if not hasattr(autosummary._import_by_name, "__wrapped__"):
        autosummary._import_by_name = _prefer_modules(autosummary._import_by_name)
    app.add_post_transform(RelativeReferences)
    app.connect("missing-reference", _resolve_reexport)
    app.connect("autodoc-process-bases", _drop_object_base)
    app.connect("doctree-read", _shorten_values)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
