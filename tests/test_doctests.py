"""The docstring examples of every dipc module, and the README's Python example, run as tests."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
from pathlib import Path

import pytest

import dipc
from dipc.deprecation import MOVED_MODULES

ROOT = Path(__file__).resolve().parents[1]


def _modules() -> list[str]:
    names = ["dipc"]
    for info in pkgutil.walk_packages(dipc.__path__, "dipc."):
        if info.name not in MOVED_MODULES:  # a moved module's old path: its examples run where it went
            names.append(info.name)
    return sorted(names)


@pytest.mark.parametrize("name", _modules())
def test_docstring_examples(name):
    try:
        mod = importlib.import_module(name)
    except ImportError as exc:  # an optional extra (e.g. gymnasium) that is not installed
        pytest.skip(f"{name}: {exc}")
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def test_there_are_docstring_examples():
    total = 0
    for name in _modules():
        try:
            mod = importlib.import_module(name)
        except ImportError:
            continue
        total += sum(len(t.examples) for t in doctest.DocTestFinder().find(mod))
    assert total >= 10


@pytest.mark.slow
def test_readme_python_example(capsys):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "README has a ```python example"
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})  # noqa: S102 (the README's own example)
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith("ok ")
