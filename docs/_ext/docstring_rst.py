"""Sphinx extension: a docstring that is not valid reStructuredText is shown as written.

dipc's docstrings are read in the terminal (``help()``) first: many are prose with plain-text
tables, ``|x|`` for an absolute value, or indented continuation lines, which reStructuredText reads
as substitutions, malformed tables or block quotes.  Rendered as they are, each such docstring is a
docutils error, and ``make docs`` builds with ``-W``.  This extension checks every docstring after
numpydoc has converted its sections (event ``autodoc-process-docstring``, late priority) by parsing
it alone; one that does not parse cleanly is replaced by

* its first paragraph, as plain text (every markup character escaped): the summary that autosummary
  tables and the page show;
* the rest, as written, in a literal block.

So the page shows what ``help()`` shows, and no docutils error reaches the build.  At the end of the
build one line lists the docstrings so shown (the ones to fix in ``src/``).  With
``docstring_rst_strict = True`` (dipc's conf.py: the default of ``make docs``; ``DIPC_DOCS_STRICT=0``
turns it off) each one is a warning instead, and the docstring is rendered as it is: ``-W`` then
fails on it.

It also guards autosummary's one-line summaries: Sphinx 9.0 cuts the first sentence at the first
``". "``, and its check that the cut did not break inline markup re-parses the whole paragraph rather
than the cut, so ``Runs ``0 .. n - 1`` ...`` is cut inside the literal and the table cell is a
docutils error.  The wrapper below extends a broken cut sentence by sentence until it parses, and
falls back to the escaped text.
"""

from __future__ import annotations

import copy
import inspect
import io
import re

from docutils.frontend import get_default_settings
from docutils.parsers.rst import Parser
from docutils.transforms.references import Substitutions
from docutils.utils import new_document
from sphinx.util import logging

__all__ = ["rst_problems", "setup"]

logger = logging.getLogger(__name__)

_PUNCT = re.compile(r"([!-/:-@\[-`{-~])")  # every ASCII punctuation character
_PERIODS = re.compile(r"\.(?:\s+)")  # autosummary's sentence end


def _escape(text: str) -> str:
    """``text`` as plain reStructuredText: a backslash before every punctuation character."""
    return _PUNCT.sub(r"\\\1", text)


def rst_problems(text: str, settings) -> list[str]:
    """The docutils messages (warning level and above) of ``text`` parsed alone, with substitutions
    resolved; ``settings`` are a document's settings (``settings.env`` for Sphinx's roles)."""
    settings = copy.copy(settings)
    settings.report_level = 5  # collect, print nothing
    settings.halt_level = 5
    settings.warning_stream = io.StringIO()
    doc = new_document("<docstring>", settings)
    found: list[str] = []
    doc.reporter.attach_observer(lambda msg: found.append(msg.astext()) if msg["level"] >= 2 else None)
    Parser().parse(text, doc)
    Substitutions(doc).apply()  # "Undefined substitution referenced" is found here, not by the parser
    return [" ".join(m.split()) for m in found]


def _settings(app):
    settings = getattr(app, "_docstring_rst_settings", None)
    if settings is None:
        settings = get_default_settings(Parser)
        for key, value in app.env.settings.items():
            setattr(settings, key, value)
        settings.env = app.env
        app._docstring_rst_settings = settings
    return settings


def _verbatim(lines: list[str]) -> list[str]:
    """The docstring as written: first paragraph as plain text, the rest in a literal block."""
    lines = list(lines)
    while lines and not lines[0].strip():
        lines.pop(0)
    first: list[str] = []
    while lines and lines[0].strip():
        first.append(lines.pop(0))
    while lines and not lines[0].strip():
        lines.pop(0)
    while lines and not lines[-1].strip():
        lines.pop()
    out = [_escape(line.strip()) for line in first]
    if lines:
        out += ["", "::", ""] + [f"    {line}" if line.strip() else "" for line in lines]
    return out + [""]


# --- autodoc-process-docstring ------------------------------------------------------------------


def _stash(app, what, name, obj, options, lines) -> None:
    """Before numpydoc: keep the docstring as written."""
    app._docstring_rst_original[(what, name)] = list(lines)


def _foreign(name: str, obj) -> bool:
    """A class or function defined elsewhere (``contextlib.contextmanager`` imported into a module):
    autodoc looks at it and then leaves it out of the page, so it is not dipc's to check."""
    if not (inspect.isclass(obj) or inspect.isroutine(obj)):
        return False
    module = getattr(obj, "__module__", None)
    return bool(module) and not name.startswith(f"{module}.")


def _check(app, what, name, obj, options, lines) -> None:
    """After numpydoc: a docstring that does not parse alone is shown as written."""
    if not lines or _foreign(name, obj):
        return
    problems = rst_problems("\n".join(lines), _settings(app))
    if not problems:
        return
    docname = getattr(app.env.current_document, "docname", "") or ""
    _init_env(app, app.env, [])
    seen = app.env.docstring_rst_verbatim.setdefault(docname, {})
    first_time = name not in seen
    seen[name] = problems[0]
    if app.config.docstring_rst_strict:
        if not first_time:  # the summary table and the entry read the same docstring: one warning
            return
        logger.warning(
            "docstring of %s is not valid reStructuredText: %s", name, problems[0], type="dipc", subtype="docstring"
        )
        return
    lines[:] = _verbatim(app._docstring_rst_original.get((what, name), lines))


# --- autosummary's summary line ------------------------------------------------------------------


def _guard_summary(extract_summary):
    def guarded(doc, settings):
        summary = extract_summary(doc, settings)
        if not summary or not rst_problems(summary, settings):
            return summary
        stanza = []
        for line in doc:
            if not line.strip():
                if stanza:
                    break
                continue
            stanza.append(line)
        sentences = _PERIODS.split(" ".join(stanza))
        for i in range(1, len(sentences) + 1):
            candidate = ". ".join(sentences[:i]).rstrip(".") + "."
            if not rst_problems(candidate, settings):
                return candidate
        return _escape(summary)

    guarded.__wrapped__ = extract_summary
    return guarded


# --- the list at the end, kept in the environment (incremental and parallel builds) ---------------


def _purge(app, env, docname) -> None:
    getattr(env, "docstring_rst_verbatim", {}).pop(docname, None)


def _merge(app, env, docnames, other) -> None:
    _init_env(app, env, [])
    for docname in docnames:
        if docname in other.docstring_rst_verbatim:
            env.docstring_rst_verbatim[docname] = other.docstring_rst_verbatim[docname]


def _init_env(app, env, docnames) -> None:
    if not hasattr(env, "docstring_rst_verbatim"):
        env.docstring_rst_verbatim = {}


def _report(app, exception) -> None:
    if exception is not None or app.config.docstring_rst_strict:
        return
    names = sorted({name for per_doc in getattr(app.env, "docstring_rst_verbatim", {}).values() for name in per_doc})
    if names:
        logger.info(
            "docstring_rst: %d docstring(s) are not valid reStructuredText and are shown as written "
            "(DIPC_DOCS_STRICT=0 is set: without it each one is an error): %s",
            len(names),
            ", ".join(names),
        )


def setup(app):
    import sphinx.ext.autosummary as autosummary

    app.add_config_value("docstring_rst_strict", False, "env", bool)
    app._docstring_rst_original = {}
    app.connect("env-before-read-docs", _init_env)
    app.connect("env-purge-doc", _purge)
    app.connect("env-merge-info", _merge)
    app.connect("autodoc-process-docstring", _stash, priority=100)
    app.connect("autodoc-process-docstring", _check, priority=900)
    app.connect("build-finished", _report)
    if not hasattr(autosummary.extract_summary, "__wrapped__"):
        autosummary.extract_summary = _guard_summary(autosummary.extract_summary)
    return {"version": "1", "env_version": 1, "parallel_read_safe": True, "parallel_write_safe": True}
