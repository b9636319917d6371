"""The names renamed or moved by issue 26 keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import importlib
import warnings

import numpy as np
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


def test_completed_is_did_not_fail_and_success_its_old_name():
    from dipc.batch import simulate_batch

    ok, fell = (dipc.simulate(None, [0.0, 0.0, a, 0.0, 0.0, 0.0], t_final=t) for a, t in ((0.0, 0.1), (0.3, 3.0)))
    assert ok.completed and not fell.completed
    batch = simulate_batch(None, [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]], t_final=3.0)
    assert batch.completed.tolist() == [True, False]
    for res, want in ((fell, False), (batch, [True, False])):
        with pytest.warns(DeprecationWarning, match=r"\.success is deprecated.*\.completed"):
            old = res.success
        assert np.array_equal(old, want)
