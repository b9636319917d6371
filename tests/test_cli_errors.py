"""Every class of bad input of issue 14: exit 2, one line naming the flag or the file, table and
key, no traceback, nothing written; numerical warnings and internal errors as one line."""

from __future__ import annotations

import pytest

from dipc import config
from dipc.cli import main

LONG = "a" * 300


def run(argv, capsys) -> tuple[int, list[str]]:
    code = main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err.strip().splitlines()


def one_error(argv, capsys, *words) -> str:
    code, lines = run(argv, capsys)
    assert code == 2, lines
    assert len(lines) == 1, lines
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def toml(tmp_path, text: str, name: str = "run.toml") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


# ---- TOML values of the wrong type, booleans, dates, tables given as numbers


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ('[simulation]\nu_max = "abc"\n', ["[simulation] u_max", "string"]),
        ("[simulation]\nu_max = [1]\n", ["[simulation] u_max", "list"]),
        ("[simulation]\nphi1 = [1, 2]\n", ["[simulation] phi1", "list"]),
        ("[simulation]\nx0 = 1979-05-27\n", ["[simulation] x0", "date"]),
        ("plant = 5\n", ["plant", "table"]),
        ("model = 5\n", ["model", "table"]),
        ("controller = 5\n", ["controller", "table"]),
        ('plant = "x"\n', ["plant", "table"]),
        ('[controller]\nname = ["dbsmc"]\n', ["[controller] name"]),
        ("[simulation]\nt_final = true\n", ["[simulation] t_final", "boolean"]),
        ("[simulation]\nsubsteps = true\n", ["[simulation] substeps", "boolean"]),
        ("[simulation]\nphi1 = true\n", ["[simulation] phi1", "boolean"]),
        ("[simulation]\nsubsteps = 1.5\n", ["[simulation] substeps", "integer"]),
        ("[simulation]\ndt = nan\n", ["[simulation] dt"]),
        ("[simulation]\nt_final = -inf\n", ["[simulation] t_final"]),
        ('[simulation]\nmethod = "fast"\n', ["[simulation] method", "auto"]),
        ("[plant]\nm_c = -1\n", ["[plant] m_c", "> 0"]),
        ("[plant]\nm_c = true\n", ["[plant] m_c", "boolean"]),
        ("[controller]\nname = 'lqr'\nQ = [1, 2]\n", ["[controller] Q", "6 numbers"]),
        ("[controller]\nname = 'dbsmc'\nc2 = 'x'\n", ["[controller] c2"]),
        ("[controller]\nname = 'dbsmc'\nc2 = -1\n", ["[controller] c2", "positive"]),
    ],
)
def test_wrong_toml_values(tmp_path, capsys, text, words):
    cfg = toml(tmp_path, text)
    out = tmp_path / "out.json"
    out.write_text("before")
    line = one_error(["simulate", "--config", cfg, "--output", str(out)], capsys, "run.toml", *words)
    assert "--param" not in line and "--set" not in line
    assert out.read_text() == "before"


# ---- unknown keys and tables name the file, the table and the key


def test_unknown_key_names_file_table_key(tmp_path, capsys):
    cfg = toml(tmp_path, "[plant]\nmass = 1\n")
    line = one_error(["simulate", "--config", cfg], capsys)
    assert line.endswith(f"{cfg}: [plant] mass: unknown key; valid: " + ", ".join(config.table_fields("plant")))


def test_unknown_table(tmp_path, capsys):
    cfg = toml(tmp_path, "[plants]\nm_c = 1\n")
    one_error(["simulate", "--config", cfg], capsys, "run.toml: [plants]: unknown table", "simulation")


def test_parameter_of_another_controller(tmp_path, capsys):
    cfg = toml(tmp_path, "[controller]\nname = 'lqr'\nR = 0.01\n")
    one_error(["simulate", "--config", cfg, "--controller", "dbsmc"], capsys, "[controller] R", "dbsmc")


def test_parameters_without_name_take_the_command_line_controller(tmp_path, capsys):
    cfg = toml(tmp_path, "[controller]\nc2 = 6.0\n[simulation]\nt_final = 0.01\n")
    out = tmp_path / "r.json"
    assert main(["simulate", "--quiet", "--config", cfg, "--controller", "dbsmc", "--output", str(out)]) == 0
    assert '"c2":6.0' in out.read_text()


def test_undecodable_and_invalid_files_name_the_file(tmp_path, capsys):
    bad = tmp_path / "latin.toml"
    bad.write_bytes(b"[plant]\nm_c = 1 # \xe9\n")
    one_error(["simulate", "--config", str(bad)], capsys, "--config", "latin.toml", "UTF-8")
    cfg = toml(tmp_path, "[plant\n", "broken.toml")
    one_error(["simulate", "--config", cfg], capsys, "--config", "broken.toml", "TOML")
    one_error(["simulate", "--config", str(tmp_path)], capsys, "--config", "not a file")


# ---- flags name themselves


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--param", "mass=1"], ["--param", "mass"]),
        (["--param", "m_c=true"], ["--param m_c"]),
        (["--model-param", "g=0"], ["--model-param g"]),
        (["--controller", "dbsmc", "--set", "c2=-1"], ["--set c2"]),
        (["--t-final", "1.0005"], ["--t-final", "whole number"]),
        (["--substeps", "true"], ["--substeps"]),
        (["--record-every", "0"], ["--record-every"]),
        (["--dt", "0"], ["--dt"]),
    ],
)
def test_flag_errors_name_the_flag(tmp_path, capsys, argv, words):
    one_error(["simulate", "--output", str(tmp_path / "r.json"), *argv], capsys, *words)
    assert list(tmp_path.iterdir()) == []


def test_design_failure_with_warnings_names_the_plant_option(capsys):
    line = one_error(["simulate", "--controller", "lqr", "--param", "m_c=1e300"], capsys, "--param")
    assert "--set" not in line


# ---- paths


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--output", ""],
        ["simulate", "--config", ""],
        ["simulate", "--output", LONG + ".json"],
        ["simulate", "--config", LONG + ".toml"],
        ["simulate", "--plot", LONG + ".png"],
        ["analyze", "--controller", "lqr", "--json", ""],
        ["analyze", "--controller", "lqr", "--json", LONG + ".json"],
        ["reproduce", "--out", ""],
        ["reproduce", "--out", LONG],
        ["bench", "--json", LONG + ".json"],
    ],
)
def test_empty_and_long_paths(tmp_path, monkeypatch, capsys, argv):
    monkeypatch.chdir(tmp_path)
    option = [a for a in argv if a.startswith("--")][-1]
    one_error(argv, capsys, option)
    assert list(tmp_path.iterdir()) == []


def test_check_path_text():
    assert config.check_path_text("a/b.json", "--x") == "a/b.json"
    for bad in ("", "  ", "a\0b", "d/" + "x" * 256, "x/" * 2100):
        with pytest.raises(config.ConfigError, match="--x"):
            config.check_path_text(bad, "--x")


# ---- runs too big


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--t-final", "1e5"], "--t-final"),
        (["--substeps", "100000000"], "--substeps"),
        (["--t-final", "1e6"], "--t-final"),
        (["--dt", "1e-9"], "--dt"),
        (["--t-final", "1e308"], "--t-final"),
        (["--dt", "1e-300"], "--dt"),
    ],
)
def test_runs_too_big(tmp_path, capsys, argv, option):
    out = tmp_path / "r.json"
    out.write_text("before")
    line = one_error(["simulate", "--output", str(out), *argv], capsys, option)
    assert "limit" in line
    assert out.read_text() == "before"


def test_run_too_big_in_a_config_file_names_the_key(tmp_path, capsys):
    cfg = toml(tmp_path, "[simulation]\nt_final = 1e6\n")
    one_error(["simulate", "--config", cfg], capsys, "run.toml: [simulation] t_final", "GiB", "--record-every")


@pytest.mark.parametrize("t_final", ["1e308", "1e7"])
def test_analyze_run_too_big(capsys, t_final):
    one_error(["analyze", "--controller", "dbsmc", "--t-final", t_final], capsys, "--t-final")


def test_run_size_and_its_limits():
    s = config.run_size(10.0, 1e-3)
    assert (s.periods, s.steps, s.samples) == (10_000, 10_000, 10_001)
    assert s.bytes == 10_001 * config.BYTES_PER_SAMPLE
    assert config.run_size(10.0, 1e-3, substeps=4).steps == 40_000
    assert config.run_size(10.0, 1e-3, record_every=100).samples == 102
    assert config.run_size(1e308, 1e-300).periods == float("inf")
    # the hint is enough: the run with the suggested record_every is accepted
    with pytest.raises(config.ConfigError, match="record_every") as exc:
        config.check_run_size(1e5, 1e-3)
    k = int(str(exc.value).split("record_every ")[1].split()[0])
    assert config.check_run_size(1e5, 1e-3, record_every=k).bytes <= config.MAX_RUN_BYTES
    with pytest.raises(config.ConfigError):
        config.check_run_size(1e5, 1e-3, record_every=k - 1)


# ---- the schema itself


def test_booleans_are_not_numbers():
    for kind in ("float", "int"):
        f = config.Field("v", kind, low=0)
        with pytest.raises(config.ConfigError, match="boolean"):
            f.check(True, "where")
        assert f.check(1, "where") == 1


def test_field_ranges_and_parse():
    f = config.Field("t", "float", "s", low=0.0, low_open=True, flag="--t")
    assert f.parse("2.5") == 2.5
    for bad in ("0", "-1", "nan", "inf", "x", ""):
        with pytest.raises(config.ConfigError, match="--t"):
            f.parse(bad)
    v = config.Field("q", "vector", length=2)
    assert v.check([1, 2.5], "w") == (1.0, 2.5) and v.parse("1,2") == (1.0, 2.0)
    with pytest.raises(config.ConfigError):
        v.check([1, True], "w")


def test_a_new_table_is_one_declaration(tmp_path, capsys):
    table = config.Table.of("extra_test", "a test table", (config.Field("k", "float", low=0),))
    config.register_table(table)
    try:
        assert config.validate({"extra_test": {"k": 1}}, "f.toml") == {"extra_test": {"k": 1.0}}
        with pytest.raises(config.ConfigError, match=r"f.toml: \[extra_test\] j: unknown key; valid: k"):
            config.validate({"extra_test": {"j": 1}}, "f.toml")
        with pytest.raises(ValueError, match="already"):
            config.register_table(table)
    finally:
        del config.TABLES["extra_test"]


# ---- warnings and internal errors


def test_internal_error_is_one_line_exit_1(monkeypatch, capsys):
    import dipc.cli.controllers as cmd

    def boom(args):
        raise KeyError("surprise")

    monkeypatch.setattr(cmd, "run", boom)
    code, lines = run(["controllers"], capsys)
    assert code == 1 and len(lines) == 1 and "bug" in lines[0] and "KeyError" in lines[0]


def test_numerical_warning_of_a_successful_command_is_one_note(monkeypatch, capsys):
    import warnings

    import dipc.cli.controllers as cmd

    def noisy(args):
        for _ in range(5):
            warnings.warn("overflow encountered in multiply", RuntimeWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(cmd, "run", noisy)
    code, lines = run(["controllers"], capsys)
    assert code == 0 and len(lines) == 1 and "note" in lines[0] and "overflow" in lines[0]


def test_fell_run_is_exit_0(tmp_path, capsys):
    out = tmp_path / "fall.json"
    assert main(["simulate", "--phi1", "0.1", "--t-final", "2", "--output", str(out)]) == 0
    assert "status=fell" in capsys.readouterr().out


def test_a_table_built_into_one_simulate_argument(tmp_path, capsys):
    """A table declared with kwarg= gets its flags and file keys, and its values become one object."""
    import json

    def build(values):
        if values.get("bias", 0.0) > 5:
            raise ValueError("bias must be at most 5")
        return lambda t: values.get("bias", 0.0)

    fields = (config.Field("bias", "float", "N", flag="--probe-bias", help="constant force"),)
    config.register_table(config.Table.of("probe", "a test table", fields, kwarg="disturbance", build=build))
    try:
        out = tmp_path / "r.json"
        assert main(["simulate", "--quiet", "--t-final", "0.01", "--probe-bias", "1.5", "--output", str(out)]) == 0
        assert set(json.loads(out.read_text())["u"]) == {1.5}
        one_error(["simulate", "--probe-bias", "9"], capsys, "--probe-bias", "at most 5")
        cfg = toml(tmp_path, "[probe]\nbias = 9.0\n")
        one_error(["simulate", "--config", cfg], capsys, "run.toml: [probe] bias", "at most 5")
        one_error(["simulate", "--probe-bias", "x"], capsys, "--probe-bias")
    finally:
        del config.TABLES["probe"]


def test_scalar_or_vector_field():
    f = config.Field("noise", "vector", length=3, scalar_ok=True, low=0.0)
    assert f.check(0.5, "w") == 0.5 and f.check([1, 2, 3], "w") == (1.0, 2.0, 3.0)
    assert f.parse("0.1") == 0.1 and f.parse("1,2,3") == (1.0, 2.0, 3.0)
    for bad in (True, [1, 2], -1.0, "x"):
        with pytest.raises(config.ConfigError):
            f.check(bad, "w")


# ---- --backend, and --method its deprecated name


def backend_of(path) -> str:
    import json

    return json.loads(path.read_text())["metadata"]["integration"]["backend"]


def test_backend_and_its_deprecated_name(tmp_path, capsys):
    out = tmp_path / "r.json"
    args = ["simulate", "--quiet", "--controller", "dbsmc", "--t-final", "0.01", "--output", str(out)]
    code, lines = run([*args, "--backend", "numpy"], capsys)
    assert code == 0 and lines == []
    assert backend_of(out) == "numpy"
    code, lines = run([*args, "--method", "numpy"], capsys)
    assert code == 0 and len(lines) == 1 and "--method is deprecated; use --backend" in lines[0]
    assert backend_of(out) == "numpy"
    cfg = toml(tmp_path, '[simulation]\nmethod = "numpy"\n')
    code, lines = run([*args, "--config", cfg], capsys)
    assert code == 0 and len(lines) == 1 and "[simulation] method is deprecated; use" in lines[0]
    assert "[simulation] backend" in lines[0]
    one_error([*args, "--method", "numpy", "--backend", "compiled"], capsys, "--method", "--backend")
    one_error([*args, "--backend", "fast"], capsys, "--backend")


def test_record_every_stores_every_kth_sample(tmp_path, capsys):
    import json

    out = tmp_path / "r.json"
    argv = ["simulate", "--quiet", "--controller", "dbsmc", "--phi1", "0.1", "--t-final", "1", "--output", str(out)]
    assert main([*argv, "--record-every", "100"]) == 0
    t = json.loads(out.read_text())["t"]
    assert len(t) == 11 and t[-1] == 1.0
    assert len(t) <= config.run_size(1.0, 1e-3, record_every=100).samples
    # a long run refused without it is accepted with the K the message suggests
    line = one_error([*argv[:-2], "--t-final", "1e5"], capsys, "--record-every")
    k = int(line.split("--record-every ")[1].split()[0])
    assert config.check_run_size(1e5, 1e-3, record_every=k).bytes <= config.MAX_RUN_BYTES


def test_a_range_that_starts_negative_is_a_value(tmp_path):
    """``--phi1-range -0.5,0.5`` (the documented form) is the option's value, not an unknown option."""
    out = tmp_path / "roa"
    argv = ["roa", "--controller", "lqr", "--grid", "3x3", "--t-final", "1", "--out", str(out)]
    assert main([*argv, "--phi1-range", "-0.5,0.5", "--phi2-range", "-1e-1,0.1"]) == 0
    assert (out / "summary.json").is_file()


@pytest.mark.parametrize("command", ["roa", "montecarlo", "benchmark", "tune"])
@pytest.mark.parametrize("out", ["", "x" * 300])
def test_sweep_out_empty_or_too_long(command, out, capsys, tmp_path, monkeypatch):
    """An empty or over-long --out of a sweep or of dipc tune is one line and exit 2, nothing written."""
    monkeypatch.chdir(tmp_path)
    extra = ["--controller", "lqr"] + (["--cost", "itae", "--budget", "2"] if command == "tune" else [])
    assert main([command, *extra, "--out", out]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--out" in err
    assert list(tmp_path.iterdir()) == []
