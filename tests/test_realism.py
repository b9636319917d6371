"""dipc.Realism: off by default, frozen, validated with messages that name the field."""

from __future__ import annotations

import dataclasses
import math

import pytest

from dipc import Realism
from dipc.realism import FIELD_NAMES, REALISM_UNITS


def test_defaults_are_ideal():
    r = Realism()
    assert r.is_ideal and not r.has_actuator and not r.has_sensor
    assert r.noise_std == (0.0,) * 6 and r.velocity == "true" and r.delay_periods(1e-3) == 0
    assert set(REALISM_UNITS) == set(FIELD_NAMES)
    assert [row[0] for row in Realism.describe()] == list(FIELD_NAMES)


@pytest.mark.parametrize(
    "kw,on",
    [
        ({"tau_u": 0.01}, "actuator"),
        ({"du_max": 100.0}, "actuator"),
        ({"delay": 0.002}, "sensor"),
        ({"noise_std": 1e-3}, "sensor"),
        ({"noise_std": [0, 0, 0, 0, 0, 1e-3]}, "sensor"),
        ({"quant_x0": 1e-4}, "sensor"),
        ({"quant_phi": 1e-3}, "sensor"),
        ({"velocity": "diff"}, "sensor"),
    ],
)
def test_each_effect_switches_on(kw, on):
    r = Realism(**kw)
    assert not r.is_ideal
    assert r.has_actuator == (on == "actuator") and r.has_sensor == (on == "sensor")


def test_noise_one_or_six():
    assert Realism(noise_std=0.5).noise_std == (0.5,) * 6
    assert Realism(noise_std=[1, 2, 3, 4, 5, 6]).noise_std == (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    with pytest.raises(ValueError, match="noise_std"):
        Realism(noise_std=[1.0, 2.0])


@pytest.mark.parametrize(
    "kw,field",
    [
        ({"tau_u": -0.01}, "tau_u"),
        ({"tau_u": math.nan}, "tau_u"),
        ({"du_max": 0.0}, "du_max"),
        ({"du_max": -5.0}, "du_max"),
        ({"delay": -0.001}, "delay"),
        ({"delay": math.inf}, "delay"),
        ({"noise_std": -1.0}, "noise_std"),
        ({"noise_std": [0, 0, math.nan, 0, 0, 0]}, r"noise_std\[2\]"),
        ({"quant_x0": 0.0}, "quant_x0"),
        ({"quant_phi": -1e-3}, "quant_phi"),
        ({"velocity": "estimated"}, "velocity"),
        ({"velocity": True}, "velocity"),
        ({"velocity": "diff", "velocity_cutoff": 0.0}, "velocity_cutoff"),
        ({"velocity_cutoff": 50.0}, "velocity_cutoff"),  # needs velocity="diff"
        ({"tau_u": "0.1"}, "tau_u"),
    ],
)
def test_bad_values_name_the_field(kw, field):
    with pytest.raises(ValueError, match=rf"Realism\.{field}"):
        Realism(**kw)


def test_delay_whole_periods():
    assert Realism(delay=0.003).delay_periods(1e-3) == 3
    assert Realism(delay=0.02).delay_periods(0.01) == 2
    with pytest.raises(ValueError, match=r"Realism\.delay.*whole number"):
        Realism(delay=0.0015).delay_periods(1e-3)
    with pytest.raises(ValueError, match=r"Realism\.delay.*longer than the run"):
        Realism(delay=0.02).delay_periods(1e-3, n=10)
    assert Realism(delay=0.01).delay_periods(1e-3, n=10) == 10


def test_frozen_mapping_and_dict():
    r = Realism(tau_u=0.01, noise_std=1e-3, velocity="diff", velocity_cutoff=30.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.tau_u = 0.0  # type: ignore[misc]
    assert hash(r) == hash(Realism.from_mapping(r.to_dict()))
    assert Realism.from_mapping(r.to_dict()) == r
    assert r.to_dict()["noise_std"] == [1e-3] * 6
    with pytest.raises(ValueError, match="lag"):
        Realism.from_mapping({"lag": 0.1}, source="[realism]")
    assert r.replace(tau_u=0.0).tau_u == 0.0
