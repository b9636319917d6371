"""Property: any wrong TOML document or flag value gives exit 2, at most a few lines on stderr, no
traceback, and leaves an existing output file untouched (hypothesis; a few dozen examples each)."""

from __future__ import annotations

import contextlib
import datetime
import io
import json
import math
import string

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dipc import config
from dipc.cli import main

FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
NAMES = st.text(string.ascii_lowercase + "_", min_size=1, max_size=10)
NUMBER_FIELDS = {t: [f for f in config.table_fields(t).values() if f.kind in ("float", "int")] for t in config.TABLES}

# ---- a tiny TOML writer (tomllib only reads)


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, (int, str)):
        return json.dumps(v) if isinstance(v, str) else str(v)
    if isinstance(v, datetime.date):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def toml_doc(doc: dict) -> str:
    out = []
    for table, body in doc.items():
        if isinstance(body, dict):
            out.append(f"[{table}]")
            out += [f"{k} = {toml_value(v)}" for k, v in body.items()]
        else:
            out.insert(0, f"{table} = {toml_value(body)}")
    return "\n".join(out) + "\n"


# ---- wrong documents, each wrong by construction

NOT_A_NUMBER = st.one_of(
    st.booleans(),
    st.text(string.ascii_letters, max_size=5),
    st.dates(min_value=datetime.date(1900, 1, 1), max_value=datetime.date(2100, 1, 1)),
    st.lists(st.integers(-3, 3), max_size=3),
    st.just({"a": 1}),
)


@st.composite
def wrong_documents(draw) -> dict:
    kind = draw(st.sampled_from(["table", "key", "type", "range", "scalar"]))
    tables = [t for t in ("plant", "model", "controller", "simulation") if t in config.TABLES]
    t = draw(st.sampled_from(tables))
    if kind == "table":
        name = draw(NAMES.filter(lambda n: n not in config.TABLES))
        return {name: {"x": 1}}
    if kind == "scalar":
        return {t: draw(st.one_of(st.integers(), st.booleans(), st.text(string.ascii_letters, max_size=4)))}
    if kind == "key":
        fields = config.table_fields(t)
        return {t: {draw(NAMES.filter(lambda n: n not in fields)): 1.0}}
    fields = NUMBER_FIELDS["simulation" if t == "controller" else t]
    f = draw(st.sampled_from(fields))
    if kind == "type" or f.low is None:
        return {t if t != "controller" else "simulation": {f.name: draw(NOT_A_NUMBER)}}
    bad = draw(st.sampled_from([f.low - 1.0, f.low - 1e9, math.nan, -math.inf] + ([f.low] if f.low_open else [])))
    if f.kind == "int" and math.isfinite(bad):
        bad = int(bad)
    return {t if t != "controller" else "simulation": {f.name: bad}}


def assert_refused(argv, out) -> None:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    text = err.getvalue()
    assert code == 2, (argv, text)
    assert "Traceback" not in text
    assert 1 <= len(text.strip().splitlines()) <= 3, text
    assert out.read_text() == "precious"


@FAST
@given(doc=wrong_documents())
def test_wrong_toml_documents_are_refused(tmp_path, doc):
    cfg, out = tmp_path / "run.toml", tmp_path / "out.json"
    cfg.write_text(toml_doc(doc))
    out.write_text("precious")
    assert_refused(["simulate", "--config", str(cfg), "--t-final", "0.01", "--output", str(out)], out)


# ---- wrong flag values

BAD_POSITIVE = st.sampled_from(["0", "-1", "nan", "inf", "-inf", "abc", "", "true", "1e309"])
BAD_INT = st.sampled_from(["0", "-2", "1.5", "abc", "", "true", "1e3"])
BAD_FINITE = st.sampled_from(["nan", "inf", "-inf", "abc", "", "true"])
FLAGS = st.one_of(
    st.tuples(st.sampled_from(["--t-final", "--dt", "--u-max", "--track-limit"]), BAD_POSITIVE),
    st.tuples(st.sampled_from(["--substeps", "--record-every"]), BAD_INT),
    st.tuples(st.sampled_from(["--phi1", "--x0", "--phi2-dot"]), BAD_FINITE),
    st.tuples(st.just("--param"), st.sampled_from(["m_c=-1", "mass=1", "g=abc", "m_c", "r1=9", "J1=nan", "m_c=true"])),
    st.tuples(st.just("--set"), st.sampled_from(["c2=-1", "zu1=2", "Q=1,2", "nope=1", "C=abc"])),
    st.tuples(st.just("--t-final"), st.sampled_from(["1e5", "1e308", "1.0005", "1e-5"])),
    st.tuples(st.just("--dt"), st.sampled_from(["1e-9", "1e-300", "0.3"])),
    st.tuples(st.just("--substeps"), st.sampled_from(["100000000", "1000000"])),
)


@FAST
@given(flag=FLAGS)
def test_wrong_flag_values_are_refused(tmp_path, flag):
    out = tmp_path / "out.json"
    out.write_text("precious")
    assert_refused(["simulate", "--controller", "dbsmc", "--output", str(out), *flag], out)
