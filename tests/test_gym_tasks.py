"""dipc.gym's tasks and domain randomisation in the single env: the swing-up's rules, the draws
(reproducible from the seed, in the info, reaching the plant), bad settings and actions."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import dipc  # noqa: E402
import dipc.gym  # noqa: E402
from dipc.gym import DIPCEnv, Normal, Randomization, Uniform  # noqa: E402
from dipc.tasks import HANGING_X0  # noqa: E402

RANDOM = Randomization(
    plant={"m_c": (0.6, 1.0), "L1": (0.25, 0.35)}, tau_u=(0.0, 0.01), noise_std=(0.0, 1e-3), delay=(0, 2)
)


@pytest.mark.parametrize(
    "kwargs", [{"task": "swingup"}, {"randomization": RANDOM}, {"task": "swingup", "randomization": RANDOM}]
)
def test_check_env_passes_for_the_tasks_and_randomization(kwargs):
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("dipc/DIPC-v0", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def test_swingup_starts_hanging_never_falls_and_scores_the_height():
    env = gymnasium.make("dipc/DIPC-v0", task="swingup", init_noise=0.0, track_limit=None)
    obs, _ = env.reset(seed=0)
    assert np.array_equal(obs, np.array(HANGING_X0))
    total_terminated = False
    for k in range(300):  # pump the links round: a balance episode would have ended at once
        obs, reward, terminated, truncated, info = env.step(np.array([1.0 if (k // 25) % 2 == 0 else -1.0]))
        total_terminated |= terminated
        x = info["state"]
        expect = -(2.0 - math.cos(x[2]) - math.cos(x[4])) * 0.25
        assert info["reward_terms"]["angle"] == pytest.approx(expect, abs=1e-15)
        assert reward == pytest.approx(sum(info["reward_terms"].values()))
    assert not total_terminated and info["status"] == "ok"
    # hanging at rest: alive 1 and angle -1 (default weights), upright at rest: success
    env.reset(seed=0, options={"state": np.array(HANGING_X0)})
    _, reward, *_, info = env.step(np.array([0.0]))
    assert info["reward_terms"]["alive"] == 1.0 and info["reward_terms"]["angle"] == pytest.approx(-1.0)
    assert not info["is_success"]
    env.reset(seed=0, options={"state": np.zeros(6)})
    *_, info = env.step(np.array([0.0]))
    assert info["is_success"]
    # a full turn later the same upright counts as success too
    env.reset(seed=0, options={"state": np.array([0.0, 0.0, 2 * math.pi, 0.0, -2 * math.pi, 0.0])})
    obs, *_, info = env.step(np.array([0.0]))
    assert info["is_success"] and abs(obs[2]) < 1e-9 and abs(obs[4]) < 1e-9


def test_swingup_still_ends_at_the_track_edge():
    env = gymnasium.make("dipc/DIPC-v0", task="swingup", track_limit=0.05)
    env.reset(seed=0)
    for _ in range(100):
        *_, terminated, _, info = env.step(np.array([1.0]))
        if terminated:
            break
    assert terminated and info["reason"] == "left_track"


def test_draws_reproducible_and_reach_the_plant_and_realism():
    env = DIPCEnv(randomization=RANDOM)
    _, a = env.reset(seed=4)
    plant_a, loop_a = env.plant, env._loop
    _, b = env.reset(seed=4)
    _, c = env.reset(seed=5)
    assert a["randomization"] == b["randomization"] != c["randomization"]
    r = a["randomization"]
    assert set(r) == {"m_c", "L1", "tau_u", "noise_std", "delay_periods"}
    assert plant_a.m_c == r["m_c"] and plant_a.L1 == r["L1"]
    assert plant_a.r1 == pytest.approx(dipc.DIPCParams().r1 * r["L1"] / 0.3)  # r1 keeps its ratio to L1
    assert loop_a.rp[dipc.kernels.RL_TAU] == r["tau_u"] and loop_a.nd == r["delay_periods"]
    # a later episode without a seed draws afresh from np_random
    _, d = env.reset()
    assert d["randomization"] != c["randomization"]


def test_randomized_episode_is_simulate_of_the_drawn_plant():
    env = DIPCEnv(randomization=Randomization(plant={"m_p2": Normal(0.3, 0.05, 0.2, 0.4), "b1": (0.0, 0.01)}))
    x0 = dipc.tables.paper_x0()
    env.reset(seed=2, options={"state": x0})
    states = [x0]
    for _ in range(40):
        _, _, terminated, _, info = env.step(np.array([0.0]))
        states.append(info["state"])
        if terminated:
            break
    t_final = (len(states) - 1) * env.dt
    ref = dipc.simulate(None, x0, params=env.plant, t_final=t_final, dt=env.dt, substeps=env.substeps, backend="numpy")
    assert env.plant != dipc.DIPCParams() and np.array_equal(np.array(states), ref.x)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"plant": {"m_c": (-0.1, 1.0)}}, r"randomization.plant\['m_c'\].*positive"),
        ({"plant": {"m_c": Normal(0.8, 0.1)}}, r"m_c.*low bound"),
        ({"plant": {"b0": (-1.0, 0.0)}}, r"b0.*non-negative"),
        ({"plant": {"mass": (1.0, 2.0)}}, "unknown field"),
        ({"plant": {"m_c": (1.0, 0.5)}}, "low must not exceed high"),
        ({"plant": {"m_c": (0.5, math.inf)}}, "finite"),
        ({"plant": {"m_c": "heavy"}}, "pair"),
        ({"plant": {"r1": (0.1, 0.3), "L1": (0.2, 0.4)}}, r"r1.*exceeds"),
        ({"tau_u": (-0.01, 0.01)}, "tau_u"),
        ({"noise_std": Normal(0.0, -1.0)}, "noise_std"),
        ({"delay": (2, 1)}, "delay"),
        ({"delay": (0.5, 1)}, "delay"),
        ({"start": -0.1}, "start"),
        ({"plant": [("m_c", (1, 2))]}, "mapping"),
    ],
)
def test_bad_randomization_names_the_field(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        Randomization(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"randomization": {"m_c": (1, 2)}}, "randomization"),
        ({"randomization": Randomization(plant={"r1": (0.1, 0.35)})}, r"r1.*L1"),
        ({"randomization": Randomization(delay=(0, 2000))}, "outlast"),
        ({"randomization": Randomization(delay=(0, 1)), "realism": dipc.Realism(delay=0.01)}, "replaces"),
        ({"task": "hover"}, "task"),
        ({"substeps": True}, "substeps"),
    ],
)
def test_bad_env_settings(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        DIPCEnv(**kwargs)


@pytest.mark.parametrize(
    ("action", "needle"),
    [
        (np.array([np.nan]), "finite"),
        (np.array([0.1, 0.2]), "one number"),
        (np.array(["a"]), "dtype"),
        ([None], "dtype"),
    ],
)
def test_bad_single_actions(action, needle):
    env = DIPCEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=needle):
        env.step(action)


def test_uniform_and_normal_draws_stay_in_bounds():
    rng = np.random.default_rng(0)
    n = Normal(0.0, 10.0, -1.0, 1.0)
    draws = [n.sample(rng) for _ in range(200)]
    assert min(draws) == -1.0 and max(draws) == 1.0
    u = Uniform(2.0, 3.0)
    assert all(2.0 <= u.sample(rng) <= 3.0 for _ in range(100))
