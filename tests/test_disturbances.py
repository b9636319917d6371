"""Actuator-disturbance profiles: documented shapes, seeding, and use with dipc.simulate."""

from __future__ import annotations

import numpy as np
import pytest

from dipc import DBSMC, simulate
from dipc import disturbances as dist
from dipc.disturbances import DISTURBANCES, make_disturbance, noise, pulse, sample_times, sinusoid


def test_sample_times_match_simulate_grid():
    t = sample_times(2.0, 1e-3)
    assert t.size == 2000 and t[0] == 0.0 and t[-1] == pytest.approx(1.999)


def test_sinusoid_values():
    t = np.array([0.0, 0.125, 0.25])
    np.testing.assert_allclose(sinusoid(t, amplitude=2.0, freq=2.0), [0.0, 2.0, 0.0], atol=1e-12)


def test_bias_and_pulse_shapes():
    d = make_disturbance("bias", 1.0, 1e-3, value=-0.5, t_on=0.5)
    assert np.all(d[:500] == 0) and np.all(d[500:] == -0.5)
    t = sample_times(10.0, 1e-3)
    p = pulse(t, height=10.0, t_on=5.0, width=0.1)
    assert np.count_nonzero(p) == 100  # exactly width / dt samples
    assert p[5000] == 10.0 and p[4999] == 0.0 and p[5100] == 0.0
    assert np.sum(p) * 1e-3 == pytest.approx(1.0)  # impulse 1 N s


def test_noise_seeded_and_band_limited():
    t = sample_times(20.0, 1e-3)
    a, b, c = noise(t, seed=3), noise(t, seed=3), noise(t, seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.std(a) == pytest.approx(1.0, rel=1e-12)
    # power above 3x the cutoff is a tiny fraction of the total (4th-order roll-off)
    spec = np.abs(np.fft.rfft(a)) ** 2
    f = np.fft.rfftfreq(a.size, 1e-3)
    assert spec[f > 15.0].sum() / spec.sum() < 1e-3
    assert spec[f < 5.0].sum() / spec.sum() > 0.8


def test_registry_and_errors():
    assert set(DISTURBANCES) == {"sinusoid", "noise", "bias", "pulse"}
    with pytest.raises(ValueError, match="unknown disturbance"):
        make_disturbance("gust", 1.0)
    with pytest.raises(ValueError, match="cutoff"):
        make_disturbance("noise", 1.0, 1e-3, cutoff=600.0)


@pytest.mark.parametrize("name", sorted(DISTURBANCES))
def test_profiles_drive_simulate(name):
    d = make_disturbance(name, 6.0, 1e-3, seed=1)
    r = simulate(DBSMC(), [0, 0, 0.1, 0, 0.05, 0], t_final=6.0, disturbance=d, seed=1)
    ref = simulate(DBSMC(), [0, 0, 0.1, 0, 0.05, 0], t_final=6.0)
    assert r.status == "ok"
    np.testing.assert_allclose(r.u[:-1] - r.u_cmd[:-1], d, atol=1e-12)
    assert not np.allclose(r.x, ref.x)


def test_sweep_pulse_trains_are_the_pulse_profile():
    """dipc.sweeps.runset.pulse_series sums dipc.disturbances.pulse: the same samples, the edge tolerance
    included (an edge 0.5 ns after a sample time still covers that sample)."""
    from dipc.sweeps.runset import pulse_series

    dt, n = 1e-3, 40
    t = np.arange(n) * dt
    trains = np.array(
        [
            [[0.005 + 5e-10, 0.010, 3.0], [0.020, 0.0045, -1.5]],
            [[0.0123, 0.0031 + 5e-10, 2.0], [0.0, 0.0, 0.0]],
        ]
    )
    got = pulse_series(trains, n, dt)
    for row, train in zip(got, trains):
        expected = sum(pulse(t, t_on=on, width=width, height=height) for on, width, height in train)
        np.testing.assert_array_equal(row, expected)
    assert got[0, 5] == 3.0 and got[0, 15] == 0.0  # [t_on, t_on + width) within 1e-9 s
    assert got[1, 16] == 0.0 and got[1, 15] == 2.0


def test_the_engine_and_the_profiles_share_one_definition():
    """The compiled disturbance and the numpy profiles are the formulas of dipc.kernels.disturbance:
    the same samples bit for bit, edges a fraction of a nanosecond off the grid included."""
    from dipc import engine

    n, dt = 3000, 1e-3
    t = np.arange(n) * dt
    fields = engine.DIST_FIELDS
    cases = (
        ({"sin_amp": 1.3, "sin_freq": 2.0, "sin_phase": 0.3}, dist.sinusoid(t, amplitude=1.3, freq=2.0, phase=0.3)),
        ({"bias": 2.0, "bias_t_on": 1.0000000000004}, dist.bias(t, value=2.0, t_on=1.0000000000004)),
        ({"pulse_height": 5.0, "pulse_t_on": 0.9999999995, "pulse_width": 0.2},
         dist.pulse(t, height=5.0, t_on=0.9999999995, width=0.2)),
    )  # fmt: skip
    for kw, profile in cases:
        dp = np.zeros(len(fields))
        for k, v in kw.items():
            dp[fields.index(k)] = v
        assert engine.disturbance_series(dp, 0, n, dt).tobytes() == profile.tobytes(), kw
