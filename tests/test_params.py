"""DIPCParams: Table 1 defaults, validation naming the field, immutability, TOML round trip."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dipc import DIPCParams
from dipc.params import FIELD_NAMES, FRICTION_FIELDS, P_RIGID, PARAM_UNITS

RIGID_FIELDS = tuple(n for n in FIELD_NAMES if n not in FRICTION_FIELDS)

TABLE1 = {"m_c": 0.8, "m_p1": 0.5, "m_p2": 0.3, "L1": 0.3, "L2": 0.2, "J1": 0.006, "J2": 0.006, "g": 9.8}


def test_defaults_are_table1():
    p = DIPCParams()
    for name, value in TABLE1.items():
        assert getattr(p, name) == value, name
    assert p.r1 == pytest.approx(0.15, abs=1e-15) and p.r1 == p.L1 / 2
    assert p.r2 == pytest.approx(0.10, abs=1e-15) and p.r2 == p.L2 / 2


def test_field_names_and_units():
    assert FIELD_NAMES == ("m_c", "m_p1", "m_p2", "L1", "L2", "r1", "r2", "J1", "J2", "g", *FRICTION_FIELDS)
    assert FRICTION_FIELDS == ("b0", "b1", "b2", "cf0", "cf1", "cf2")
    assert set(PARAM_UNITS) == set(FIELD_NAMES)
    p = DIPCParams(b0=0.1, b1=0.2, b2=0.3, cf0=0.4, cf1=0.5, cf2=0.6)
    assert p.as_array().tolist() + list(p.friction()) == [getattr(p, n) for n in FIELD_NAMES]
    assert p.as_array().size == P_RIGID == 10


def test_friction_defaults_zero_and_validated():
    p = DIPCParams()
    assert all(getattr(p, n) == 0.0 for n in FRICTION_FIELDS) and not p.has_friction
    for name in FRICTION_FIELDS:
        q = DIPCParams(**{name: 0.5})
        assert q.has_friction and getattr(q, name) == 0.5
        assert q.without_friction() == p
        for bad in (-1e-9, math.nan, math.inf):
            with pytest.raises(ValueError, match=rf"DIPCParams\.{name}\b"):
                DIPCParams(**{name: bad})


def test_explicit_r_overrides_half_length():
    p = DIPCParams(r1=0.2, r2=0.05)
    assert (p.r1, p.r2) == (0.2, 0.05)
    p = DIPCParams(L1=0.6)
    assert p.r1 == 0.3  # default follows L1 at construction


@pytest.mark.parametrize("field", RIGID_FIELDS)
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, -math.inf])
def test_bad_value_names_field(field, bad):
    with pytest.raises(ValueError, match=rf"\b{field}\b"):
        DIPCParams(**{field: bad})


@pytest.mark.parametrize("field", FIELD_NAMES)
@pytest.mark.parametrize("bad", ["1.0", True, [1.0]])
def test_non_number_names_field(field, bad):
    with pytest.raises(ValueError, match=rf"\b{field}\b"):
        DIPCParams(**{field: bad})


@pytest.mark.parametrize("field,kwargs", [("r1", {"r1": 0.31}), ("r2", {"r2": 0.21})])
def test_centre_of_mass_beyond_link(field, kwargs):
    with pytest.raises(ValueError, match=field):
        DIPCParams(**kwargs)


def test_numpy_scalars_are_accepted_and_stored_as_float():
    p = DIPCParams(m_c=np.float32(1.5), m_p1=np.int64(1))
    assert type(p.m_c) is float and p.m_c == 1.5
    assert type(p.m_p1) is float and p.m_p1 == 1.0


def test_frozen():
    p = DIPCParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.m_c = 1.0  # type: ignore[misc]
    assert hash(p) == hash(DIPCParams())
    assert p == DIPCParams()


def test_replace_works_and_validates():
    p = DIPCParams()
    q = dataclasses.replace(p, m_p2=0.36)
    assert q.m_p2 == 0.36 and q.m_c == p.m_c and p.m_p2 == 0.3
    assert p.replace(m_p2=0.36) == q
    with pytest.raises(ValueError, match="m_c"):
        dataclasses.replace(p, m_c=-1.0)
    with pytest.raises(ValueError, match="J2"):
        p.replace(J2=math.nan)


def test_rho_follows_fields():
    p = DIPCParams(m_c=1.0, m_p1=2.0, m_p2=3.0, L1=0.5, L2=0.4, r1=0.2, r2=0.1, J1=0.01, J2=0.02)
    assert p.rho == pytest.approx(
        (6.0, 2 * 0.2 + 3 * 0.5, 3 * 0.1, 2 * 0.04 + 3 * 0.25 + 0.01, 3 * 0.5 * 0.1, 3 * 0.01 + 0.02), rel=1e-15
    )


@pytest.mark.parametrize("p", [DIPCParams(), DIPCParams(m_c=1.234567890123, r1=0.1, J2=1e-5, g=1.62, b2=1e-3, cf0=0.7)])
def test_toml_round_trip(tmp_path, p):
    path = tmp_path / "plant.toml"
    text = p.to_toml(path)
    assert path.read_text() == text and text.startswith("[plant]")
    q = DIPCParams.from_toml(path)
    assert q == p
    assert q.as_array().tobytes() == p.as_array().tobytes()


def test_toml_top_level_keys(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("m_c = 2\nL1 = 0.5\n")
    p = DIPCParams.from_toml(path)
    assert p.m_c == 2.0 and p.L1 == 0.5 and p.r1 == 0.25


def test_toml_unknown_key(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[plant]\nm_c = 1.0\nmass = 2.0\n")
    with pytest.raises(ValueError, match="mass"):
        DIPCParams.from_toml(path)


def test_toml_bad_value_names_field(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[plant]\nJ1 = -0.006\n")
    with pytest.raises(ValueError, match="J1"):
        DIPCParams.from_toml(path)


def test_describe_rows():
    rows = DIPCParams.describe()
    assert [r[0] for r in rows] == list(FIELD_NAMES)
    assert all(r[1] == PARAM_UNITS[r[0]] for r in rows)
