"""The vector-env row of dipc bench: the vector env's and SyncVectorEnv's env-steps per second."""

from __future__ import annotations

import pytest

pytest.importorskip("gymnasium")

from dipc.bench import BenchReport, BenchSettings, run_bench, time_vector_env  # noqa: E402
from dipc.bench.vector_env import EnvRate, VectorEnvTiming  # noqa: E402


def test_rates_and_ratio_of_known_times():
    v = EnvRate("vector-env", 1024, 200, (0.2, 0.1, 0.3))
    s = EnvRate("vector-env-sync", 64, 10, (1.0, 0.5, 2.0))
    t = VectorEnvTiming(v, s, 2)
    assert v.env_steps_per_s == pytest.approx(1024 * 200 / 0.2)
    assert t.ratio == pytest.approx((1024 * 200 / 0.2) / (64 * 10 / 1.0))
    assert [r["method"] for r in t.json_rows()] == ["vector-env", "vector-env-sync"]
    assert t.json_rows()[0] == {
        "method": "vector-env",
        "num_envs": 1024,
        "steps": 200,
        "env_steps_per_s": v.env_steps_per_s,
    }
    text = "\n".join(t.lines())
    assert "1024 envs" in text and f"{t.ratio:,.1f}x" in text and "target" not in text


def test_quick_row_measures_both_envs_and_skip_leaves_it_out():
    s = BenchSettings.make_quick()
    rep = BenchReport(s, s.n_steps)
    time_vector_env(s, rep, lambda _msg: None)
    vt = rep.vector_env
    assert (vt.vector.num_envs, vt.sync.num_envs) == (64, 8)
    assert vt.vector.env_steps_per_s > 0 and vt.sync.env_steps_per_s > 0 and vt.threads >= 1
    assert rep.json_rows()[-2:] == vt.json_rows()
    names = {"python-control", "solve_ivp", "numpy", "compiled", "compiled-realistic", "compiled-batch"}
    skip = frozenset(names | {"compiled-user-law", "compiled-batch-user-law", "roa", "tune", "vector-env"})
    rep = run_bench(BenchSettings.make_quick(skip=skip))
    assert rep.vector_env is None and rep.json_rows() == []


def test_mujoco_row_measures_or_says_why_not():
    """The optional vector-env-mujoco row: SyncVectorEnv of InvertedDoublePendulum-v5 when MuJoCo is
    installed (the mujoco extra), otherwise the reason it was skipped; printed either way."""
    from dipc.bench.vector_env import MUJOCO_ROW, time_mujoco_env

    rate, why = time_mujoco_env(2, 2, 1, lambda _msg: None)
    v = EnvRate("vector-env", 64, 5, (0.1,))
    if rate is None:
        assert why and "mujoco" in why
        t = VectorEnvTiming(v, v, 1, None, why)
        assert f"{MUJOCO_ROW}: skipped: {why}" in t.lines() and len(t.json_rows()) == 2
        return
    assert not why and rate.method == MUJOCO_ROW and rate.num_envs == 2 and rate.env_steps_per_s > 0
    t = VectorEnvTiming(v, v, 1, rate)
    assert t.json_rows()[-1]["method"] == MUJOCO_ROW and "InvertedDoublePendulum-v5" in t.lines()[-1]
