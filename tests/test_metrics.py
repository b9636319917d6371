"""dipc.analysis.metrics against hand-computed cases (docs/metrics.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dipc import DBSMC, NoControl, simulate
from dipc.analysis import metrics as M


def test_nmae_nrmse_hand_computed():
    y = [2.0, -1.0, 0.0, 1.0]  # mean|y| = 1, rms = sqrt(6/4), range = 3
    assert M.nmae(y) == pytest.approx(1.0 / 3.0, rel=1e-15)
    assert M.nrmse(y) == pytest.approx(math.sqrt(1.5) / 3.0, rel=1e-15)


def test_normalisation_is_by_range_not_by_peak():
    # the same signal shifted so that its range doubles: the denominator follows the range
    a = np.array([1.0, 0.5, 0.0, 0.0])
    b = np.array([1.0, 0.5, 0.0, -1.0])  # range 2 instead of 1
    assert M.nmae(a) == pytest.approx(0.375)  # 1.5/4 / 1
    assert M.nmae(b) == pytest.approx(2.5 / 4 / 2)
    # a bigger overshoot lowers NMAE: what the normalisation rewards
    assert M.nmae(b) < M.nmae(a)


def test_normalisation_scale_invariant():
    y = np.sin(np.linspace(0, 3, 50)) * np.exp(-np.linspace(0, 3, 50))
    assert M.nmae(7.5 * y) == pytest.approx(M.nmae(y), rel=1e-12)
    assert M.nrmse(-2.0 * y) == pytest.approx(M.nrmse(y), rel=1e-12)


def test_degenerate_signals():
    assert M.nmae([0.0, 0.0, 0.0]) == 0.0
    assert M.nrmse([0.0, 0.0]) == 0.0
    assert math.isnan(M.nmae([0.3, 0.3]))
    assert math.isnan(M.nrmse([-1.0, -1.0, -1.0]))
    assert M.overshoot([0.0, 0.0]) == 0.0
    assert M.undershoot([0.0, 0.0]) == 0.0
    with pytest.raises(ValueError):
        M.nmae([])


def test_integrals_left_rectangle():
    t = np.array([0.0, 0.5, 1.0, 1.5])
    y = np.array([2.0, -1.0, 0.5, 100.0])  # the last sample is not integrated
    assert M.iae(t, y) == pytest.approx((2 + 1 + 0.5) * 0.5)
    assert M.ise(t, y) == pytest.approx((4 + 1 + 0.25) * 0.5)
    assert M.itae(t, y) == pytest.approx((0 * 2 + 0.5 * 1 + 1.0 * 0.5) * 0.5)
    assert M.peak(y) == 100.0
    with pytest.raises(ValueError):
        M.iae(t[:-1], y)


def test_overshoot_and_undershoot():
    # positive start: overshoot is the most negative excursion
    assert M.overshoot([0.2, 0.1, -0.05, -0.08, 0.01]) == pytest.approx(0.08)
    assert M.overshoot([0.2, 0.1, 0.0]) == 0.0  # monotone: no overshoot
    # negative start mirrors it
    assert M.overshoot([-0.2, 0.3, 0.0]) == pytest.approx(0.3)
    # start at zero: sign of the first non-zero sample
    assert M.overshoot([0.0, -0.1, -0.4, 0.25, 0.0]) == pytest.approx(0.25)
    assert M.undershoot([0.0, -0.1, -0.4, 0.25, 0.0]) == pytest.approx(0.4)
    assert M.undershoot([0.2, 0.35, 0.0]) == pytest.approx(0.15)
    assert M.undershoot([0.2, 0.1, -0.3]) == 0.0


def test_settling_time_cases():
    t = np.arange(6) * 0.1
    assert M.settling_time(t, [0.5, 0.2, 0.005, 0.02, 0.001, 0.0], 0.01) == pytest.approx(0.4)
    assert M.settling_time(t, [0.001] * 6, 0.01) == 0.0  # never outside
    assert M.settling_time(t, [0.5, 0.0, 0.0, 0.0, 0.0, 0.5], 0.01) is None  # outside at the end
    # the band is strict: |y| == band counts as inside
    assert M.settling_time(t, [0.5, 0.01, 0.01, 0.0, 0.0, 0.0], 0.01) == pytest.approx(0.1)


def test_force_metrics_ignores_last_sample():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    u = np.array([1.0, -2.0, 3.0, 1000.0])
    f = M.force_metrics(t, u)
    assert f["peak_u"] == 3.0
    assert f["effort"] == pytest.approx(1 + 4 + 9)
    # total variation |-2-1| + |3+2| = 8 over 3 s
    assert f["chattering"] == pytest.approx(8.0 / 3.0)
    assert M.force_metrics([0.0], [5.0]) == {"peak_u": 0.0, "effort": 0.0, "chattering": 0.0}


def test_run_metrics_keys_and_values_match_array_functions():
    r = simulate(DBSMC(), [0, 0, np.pi / 12, 0, 0.1, 0], t_final=2.0)
    m = M.run_metrics(r, settling_bands={"x0_dot": 0.01})
    assert list(m) == M.metric_names(settling_only=("x0_dot",))
    assert m["nmae_phi1"] == M.nmae(r.x[:, 2])
    assert m["settling_phi2"] == M.settling_time(r.t, r.x[:, 4], 0.01)
    assert m["peak_u"] == pytest.approx(np.max(np.abs(r.u[:-1])))
    assert m["peak_u"] > 20.0  # the paper's ~25 N surge is inside the first 2 s


def test_run_metrics_failed_run_is_measured_up_to_failure():
    r = simulate(NoControl(), [0, 0, 0.3, 0, 0.1, 0], t_final=5.0)
    assert r.status == "fell"
    m = M.run_metrics(r)
    assert m["settling_phi1"] is None  # fell outside the band
    assert m["peak_phi1"] > np.pi / 2 - 1e-9
    assert all(v is None or math.isfinite(v) for v in m.values())


def test_truncate_equals_shorter_run():
    c = DBSMC()
    x0 = [0, 0, np.pi / 12, 0, 0.1, 0]
    long = simulate(c, x0, t_final=3.0)
    short = simulate(c, x0, t_final=1.5)
    cut = M.truncate(long, 1.5)
    np.testing.assert_array_equal(cut.t, short.t)
    np.testing.assert_array_equal(cut.x, short.x)
    a, b = M.run_metrics(cut), M.run_metrics(short)
    assert a == b
