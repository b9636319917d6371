"""The names renamed or moved by issue 26 keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import importlib
import warnings

import pytest

import dipc

MOVED = {
    "mass_matrix": "dipc.model",
    "coriolis_matrix": "dipc.model",
    "gravity_vector": "dipc.model",
    "input_matrix": "dipc.model",
    "accelerations": "dipc.model",
    "affine_terms": "dipc.model",
    "dynamics": "dipc.model",
    "energy": "dipc.model",
    "linearize": "dipc.model",
    "STATE_UNITS": "dipc.model",
    "UPRIGHT": "dipc.model",
    "CONTROLLERS": "dipc.controllers",
    "lqr_design": "dipc.controllers",
    "KernelDisturbance": "dipc.batch",
    "PackedControllers": "dipc.batch",
}


def test_the_top_level_is_what_a_user_reaches_for_first():
    assert len(dipc.__all__) <= 22
    assert not set(MOVED) & set(dipc.__all__)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # none of the kept names warns
        for name in dipc.__all__:
            getattr(dipc, name)


@pytest.mark.parametrize("name", sorted(MOVED))
def test_a_moved_name_warns_and_is_its_modules_object(name):
    with pytest.warns(DeprecationWarning, match=rf"dipc\.{name} is deprecated.*{MOVED[name]}\.{name}"):
        obj = getattr(dipc, name)
    assert obj is getattr(importlib.import_module(MOVED[name]), name)


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        dipc.no_such_name  # noqa: B018
