"""Sphinx extension: the ``dipc`` command line, rendered from its own argparse parsers.

The directive ``dipc-cli`` (no arguments, no content) builds the parser the program itself uses,
``dipc.cli.build_parser()``, and writes

* a section for ``dipc``: its usage line, its description, its global options and the list of
  subcommands with their one-line help;
* a section per subcommand, in the order of ``dipc --help``: the usage line, the description, the
  epilog (an ``Example: ...`` epilog as a code block) and one table per argument group (option and
  meaning; an argparse default that the help text does not mention is appended to it).

The text is argparse's own (``%(default)s`` and the like expanded as ``--help`` expands them), so
the page cannot drift from the program.  Each section gets a label, ``dipc-<command>`` (``dipc``
for the program), that other pages can link: ``{ref}`dipc-roa```.  Options whose help is
``argparse.SUPPRESS`` are hidden, as in ``--help``.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from docutils import nodes
from sphinx.util.docutils import SphinxDirective

__all__ = ["CLIReference", "setup"]

#: width of the usage lines, so the page does not depend on the terminal of whoever builds it
USAGE_WIDTH = 88
#: an epilog that is an example command (``Example: dipc roa --grid 101x101 ...``)
_EXAMPLE = re.compile(r"^(Examples?):\s*(.+)$")


def _formatter(parser: argparse.ArgumentParser) -> argparse.HelpFormatter:
    return parser.formatter_class(prog=parser.prog, width=USAGE_WIDTH)


def _usage(parser: argparse.ArgumentParser) -> str:
    fmt = _formatter(parser)
    fmt.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups)
    return fmt.format_help().strip()


def _subcommands(parser: argparse.ArgumentParser) -> tuple[argparse._SubParsersAction | None, list]:
    """The subparsers action and ``[(name, help, subparser), ...]`` in the order of ``--help``."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help or "" for a in action._choices_actions}
            return action, [(name, helps.get(name, ""), sub) for name, sub in action.choices.items()]
    return None, []


def _default(action: argparse.Action) -> str:
    """The default to show: argparse's, for an option that takes a value and has one."""
    if isinstance(action, (argparse._HelpAction, argparse._VersionAction, argparse._SubParsersAction)):
        return ""
    if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction, argparse._StoreConstAction)):
        return ""  # a flag: off unless given
    default = action.default
    if default is None or default is argparse.SUPPRESS or default == []:
        return ""
    if isinstance(default, (list, tuple)):
        return ",".join(str(v) for v in default)
    return str(default)


#: an option named in a help text (``--out``, ``--phi1-range``): shown as a literal, as on the
#: other pages (and so that typography does not turn its ``--`` into a dash)
_OPTION = re.compile(r"(?<![\w-])(--?[A-Za-z][\w-]*)")


def _para(text: str) -> nodes.paragraph:
    para = nodes.paragraph()
    for i, piece in enumerate(_OPTION.split(text)):
        if not piece:
            continue
        para += nodes.literal(piece, piece) if i % 2 else nodes.Text(piece)
    return para


def _table(rows: list[tuple[str, ...]], header: tuple[str, ...], widths: tuple[int, ...]) -> nodes.table:
    """A table; in the body, the first column is a literal (an option, a command)."""
    table = nodes.table(classes=["dipc-cli-options"])
    group = nodes.tgroup(cols=len(header))
    table += group
    for width in widths:
        group += nodes.colspec(colwidth=width)

    def row(cells, literals: bool) -> nodes.row:
        r = nodes.row()
        for i, text in enumerate(cells):
            entry = nodes.entry()
            if literals and text and i == 0:
                entry += nodes.paragraph("", "", nodes.literal(text, text))
            else:
                entry += _para(text)
            r += entry
        return r

    head = nodes.thead()
    head += row(header, literals=False)
    group += head
    body = nodes.tbody()
    for cells in rows:
        body += row(cells, literals=True)
    group += body
    return table


def _option_rows(parser: argparse.ArgumentParser, actions: list[argparse.Action]) -> list[tuple[str, str]]:
    fmt = _formatter(parser)
    rows = []
    for action in actions:
        if action.help is argparse.SUPPRESS or isinstance(action, argparse._SubParsersAction):
            continue
        invocation = fmt._format_action_invocation(action)
        meaning = " ".join((fmt._expand_help(action) if action.help else "").split())
        default = _default(action)
        if default and "default" not in meaning:
            meaning = f"{meaning} (default {default})" if meaning else f"default {default}"
        rows.append((invocation, meaning))
    return rows


class CLIReference(SphinxDirective):
    """``dipc-cli``: every command of ``dipc`` and its options, from ``dipc.cli.build_parser()``."""

    has_content = False
    required_arguments = 0
    optional_arguments = 0

    def _section(self, label: str, title: str) -> nodes.section:
        section = nodes.section(ids=[label], names=[label])
        section += nodes.title(title, "", nodes.literal(title, title))
        self.state.document.note_explicit_target(section)
        return section

    def _body(self, section: nodes.section, parser: argparse.ArgumentParser) -> None:
        section += nodes.literal_block(_usage(parser), _usage(parser), language="text")
        if parser.description:
            section += _para(" ".join(parser.description.split()))
        if parser.epilog:
            epilog = " ".join(parser.epilog.split())
            example = _EXAMPLE.match(epilog)
            if example:
                section += nodes.rubric(example.group(1), example.group(1))
                section += nodes.literal_block(example.group(2), example.group(2), language="text")
            else:
                section += _para(epilog)
        for group in parser._action_groups:
            rows = _option_rows(parser, group._group_actions)
            if not rows:
                continue
            title = group.title or "options"
            section += nodes.rubric(title, title[:1].upper() + title[1:])
            section += _table(rows, ("option", "meaning"), (35, 65))

    def run(self) -> list[nodes.Node]:
        from dipc import cli

        for module in sys.modules.values():  # rebuild the page when any CLI module changes
            name = getattr(module, "__name__", "")
            path = getattr(module, "__file__", None)
            if name.startswith("dipc.cli") and path:
                self.env.note_dependency(str(Path(path)))

        parser = cli.build_parser()
        _, commands = _subcommands(parser)

        top = self._section("dipc", "dipc")
        self._body(top, parser)
        if commands:
            top += nodes.rubric("Commands", "Commands")
            top += _table(
                [(f"dipc {name}", " ".join(help_.split())) for name, help_, _ in commands],
                ("command", "what it does"),
                (25, 75),
            )
        out: list[nodes.Node] = [top]
        for name, _help, sub in commands:
            section = self._section(f"dipc-{name}", f"dipc {name}")
            self._body(section, sub)
            out.append(section)
        return out


def setup(app):
    app.add_directive("dipc-cli", CLIReference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
