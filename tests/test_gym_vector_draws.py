"""dipc.gym.vector_draws: the compiled reset draws what Python draws from the same numpy Generator
(uniform, the ziggurat normal with its tails, Lemire's integers), leaves the generator in the same
state, and gives draw_episode's start, seed, plant, realism and values bit for bit."""

from __future__ import annotations

import numba
import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import dipc  # noqa: E402
from dipc import kernels  # noqa: E402
from dipc.gym import DIPCVectorEnv, Normal, Randomization  # noqa: E402
from dipc.gym import vector_draws as vd  # noqa: E402
from dipc.gym.config import draw_episode  # noqa: E402


@numba.njit
def _draws(g, kinds, a, b):
    """Draw kinds[j] (0 uniform(a, b), 1 standard normal, 2 integers(a, b)) in order."""
    out = np.empty(kinds.size)
    for j in range(kinds.size):
        if kinds[j] == 0:
            out[j] = vd.uniform(g, a[j], b[j])
        elif kinds[j] == 1:
            out[j] = vd.standard_normal(g)
        else:
            out[j] = vd.integers(g, np.int64(a[j]), np.int64(b[j]))
    return out


def _numpy_draws(rng, kinds, a, b):
    out = []
    for k, lo, hi in zip(kinds, a, b, strict=True):
        if k == 0:
            out.append(rng.uniform(lo, hi))
        elif k == 1:
            out.append(rng.standard_normal())
        else:
            out.append(rng.integers(int(lo), int(hi)))
    return np.array(out, dtype=np.float64)


def test_compiled_draws_are_numpys_and_leave_the_same_state():
    """200 000 normals (the ziggurat's wedges and its tail beyond 3.65 included), uniforms and
    integers of several ranges (the seed's 2**31 - 1, a one-value range that draws nothing) mixed in
    one stream, so next_uint32's buffered half is shared as numpy shares it."""
    rng = np.random.default_rng(123)
    n = 200_000
    kinds = rng.integers(0, 3, n)
    a = np.where(kinds == 2, rng.choice([0, 2, 5], n), rng.uniform(-1, 0, n))
    b = np.where(kinds == 2, a + rng.choice([1, 4, 2**31 - 1 - 5], n), rng.uniform(0, 1, n))
    mine, ref = np.random.default_rng(9), np.random.default_rng(9)
    got = _draws(np.array(vd.generator_row(mine), dtype=np.uint64), kinds, a, b)
    want = _numpy_draws(ref, kinds, a, b)
    assert np.array_equal(got, want)
    assert np.abs(want[kinds == 1]).max() > 3.66  # the tail was drawn
    assert mine.bit_generator.state == ref.bit_generator.state
    assert mine.random() == ref.random()


CASES = {
    "plain": {},
    "start": {"randomization": Randomization(start=(0.2, 0.0, 0.1, 0.3, 0.05, 0.0))},
    "plant-realism": {
        "randomization": Randomization(
            plant={
                "m_c": (0.6, 1.0),
                "L1": Normal(0.3, 0.03, 0.2, 0.4),
                "L2": (0.3, 0.5),
                "b0": Normal(0, 0.2, 0, 0.3),
            },
            tau_u=Normal(0.0, 0.01, 0.0, 0.02),
            noise_std=(0.0, 2e-3),
            delay=(0, 3),
        ),
        "realism": dipc.Realism(du_max=500.0, quant_phi=1e-3),
    },
    "diff-velocities": {
        "randomization": Randomization(noise_std=(0.0, 1e-3), delay=(1, 1), plant={"cf1": (0.0, 0.01)}),
        "realism": dipc.Realism(velocity="diff", velocity_cutoff=30.0),
    },
    "swingup": {"task": "swingup", "randomization": Randomization(plant={"J1": (0.004, 0.006)})},
}


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_reset_is_draw_episode(case):
    """Each env's reset, seeded and then unseeded (the autoreset's), gives draw_episode's start,
    episode seed, plant, friction, packed realism and drawn values, and leaves its generator as
    draw_episode leaves a copy of it."""
    n = 6
    vec = DIPCVectorEnv(num_envs=n, **CASES[case])
    assert vec._compiled_draws
    cfg = vec.config
    _, info = vec.reset(seed=40)
    refs = [gymnasium.utils.seeding.np_random(40 + i)[0] for i in range(n)]
    seeds = [40 + i for i in range(n)]
    for round_ in range(30):
        for i in range(n):
            ep = draw_episode(cfg, refs[i], seeds[i])
            assert np.array_equal(vec._X[i], ep.x), (round_, i)
            assert info["seed"][i] == ep.seed
            assert np.array_equal(vec._P[i], ep.params.as_array())
            assert np.array_equal(vec._F[i], np.array(ep.params.friction()))
            rp = ep.realism.packed(cfg.dt, cfg.substeps, cfg.episode_steps)
            got = vec._RP[i]
            if ep.realism.is_ideal:  # what the step reads of an ideal realism: nothing is on
                assert got[kernels.RL_ACT] == 0.0 and got[kernels.RL_SENSE] == 0.0
            else:
                assert np.array_equal(got, rp), (round_, i, got, rp)
            for name, v in ep.values.items():
                assert info["randomization"][name][i] == v, name
            assert set(ep.values) == {k for k in info["randomization"] if not k.startswith("_")}
            assert vec._rngs[i].bit_generator.state == refs[i].bit_generator.state
        # the next round: the autoreset's draws (no seed given) of every env
        obs = np.zeros((n, 6))
        ep_seeds, values = np.zeros(n, dtype=np.int64), np.zeros((n, len(vec._names)))
        vec._reset_ids(np.arange(n), np.full(n, -1, dtype=np.int64), None, obs, ep_seeds, values)
        info = {"seed": ep_seeds, "randomization": {name: values[:, c] for c, name in enumerate(vec._names)}}
        seeds = [None] * n


def test_python_draws_remain_for_a_named_disturbance_and_a_given_start():
    vec = DIPCVectorEnv(num_envs=3, disturbance="noise", disturbance_params={"sigma": 1.0})
    assert not vec._compiled_draws
    x0 = np.array([0.1, 0.0, 0.05, 0.0, -0.05, 0.0])
    plain = DIPCVectorEnv(num_envs=3, randomization=CASES["plant-realism"]["randomization"])
    obs, info = plain.reset(seed=2, options={"state": x0})
    single = dipc.gym.DIPCEnv(randomization=CASES["plant-realism"]["randomization"])
    for i in range(3):
        o, inf = single.reset(seed=2 + i, options={"state": x0})
        assert np.array_equal(obs[i], o) and info["seed"][i] == inf["seed"]
        assert info["randomization"]["m_c"][i] == inf["randomization"]["m_c"]
    # the last env's generator went on as the single env's (reset last with the same seed)
    assert plain._rngs[2].bit_generator.state == single.np_random.bit_generator.state
