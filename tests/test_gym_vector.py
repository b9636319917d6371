"""dipc.gym.DIPCVectorEnv: each env bit for bit the single env (Gymnasium's SyncVectorEnv of it),
with realism, randomisation and both tasks; NEXT_STEP autoreset; bad input."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import dipc  # noqa: E402
import dipc.gym  # noqa: E402
from dipc.gym import DIPCVectorEnv, Normal, Randomization, Uniform  # noqa: E402

ID = dipc.gym.ENV_ID

REALISM = dipc.Realism(tau_u=0.01, du_max=400.0, delay=0.02, noise_std=1e-3, quant_x0=1e-4, quant_phi=1e-3)
RANDOM = Randomization(
    plant={"m_c": (0.6, 1.0), "L1": Normal(0.3, 0.03, 0.2, 0.4), "J2": (0.004, 0.008), "b0": (0.0, 0.3)},
    tau_u=(0.0, 0.02),
    noise_std=(0.0, 2e-3),
    delay=(0, 3),
    start=(0.1, 0.1, 0.05, 0.1, 0.05, 0.1),
)
CASES = {
    "balance": {},
    "balance-realism-friction": {"realism": REALISM, "params": dipc.DIPCParams(b0=0.2, b1=0.002, cf0=0.1)},
    "balance-diff-noise-disturbance": {
        "realism": dipc.Realism(velocity="diff", velocity_cutoff=20.0, delay=0.01, noise_std=1e-4),
        "disturbance": "noise",
        "disturbance_params": {"sigma": 2.0},
    },
    "balance-randomized": {"randomization": RANDOM},
    "swingup-randomized": {"task": "swingup", "randomization": RANDOM, "realism": dipc.Realism(quant_phi=1e-3)},
}


def both(n, steps_limit, **kwargs):
    """The vector env and Gymnasium's SyncVectorEnv of the single env, the same settings."""
    vec = gymnasium.make_vec(
        ID, num_envs=n, vectorization_mode="vector_entry_point", max_episode_steps=steps_limit, **kwargs
    )
    sync = gymnasium.make_vec(ID, num_envs=n, vectorization_mode="sync", max_episode_steps=steps_limit, **kwargs)
    return vec, sync


def same_infos(a, b, keys):
    for key in keys:
        if f"_{key}" not in b:  # SyncVectorEnv leaves out a key no env has this step
            assert not a.get(f"_{key}", np.zeros(1, bool)).any(), key
            continue
        assert np.array_equal(a[f"_{key}"], b[f"_{key}"]), key
        m = a[f"_{key}"]
        assert np.array_equal(np.asarray(a[key])[m], np.asarray(b[key])[m]), key


@pytest.mark.parametrize("case", list(CASES))
def test_each_env_is_the_single_env_bit_for_bit(case):
    """Same seeds and actions: observations, rewards, both flags, the true states, the reward terms
    and the resets' draws equal those of SyncVectorEnv(DIPCEnv) exactly, over several episodes."""
    kwargs = CASES[case]
    n, steps = 4, 260
    vec, sync = both(n, 60 if case.startswith("swingup") else 200, **kwargs)
    assert isinstance(vec, DIPCVectorEnv)
    assert vec.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    ov, iv = vec.reset(seed=7)
    os_, is_ = sync.reset(seed=7)
    assert np.array_equal(ov, os_)
    same_infos(iv, is_, ["t", "state", "seed"])
    rng = np.random.default_rng(3)
    ends = 0
    for _ in range(steps):
        a = rng.uniform(-0.6, 0.6, (n, 1))
        rv = vec.step(a)
        rs = sync.step(a)
        for x, y, what in zip(rv[:4], rs[:4], ("obs", "reward", "terminated", "truncated"), strict=True):
            assert np.array_equal(x, y), what
        same_infos(rv[4], rs[4], ["t", "state", "force", "disturbance", "applied_force", "status", "is_success"])
        if "reward_terms" in rs[4]:
            same_infos(rv[4]["reward_terms"], rs[4]["reward_terms"], ["alive", "angle", "position", "effort"])
        if "_seed" in rs[4]:
            same_infos(rv[4], rs[4], ["seed"])
            for name, v in rs[4]["randomization"].items():
                if not name.startswith("_"):
                    m = rs[4]["_randomization"]
                    assert np.array_equal(rv[4]["randomization"][name][m], v[m]), name
        ends += int(np.sum(rv[2] | rv[3]))
    assert ends >= 2  # the comparison spans autoresets
    vec.close()
    sync.close()


def test_swingup_winds_through_the_bottom_and_observes_wrapped_angles():
    """The swing-up has no fall check: a hanging start with pumping actions runs the whole episode,
    the observed angles stay in (-pi, pi] while the true ones leave it, and it matches the single env."""
    n = 2
    vec, sync = both(n, 400, task="swingup", init_noise=0.0, track_limit=None)
    ov, _ = vec.reset(seed=1)
    os_, _ = sync.reset(seed=1)
    assert np.allclose(ov[:, 2], np.pi) and np.array_equal(ov, os_)
    wound = False
    for k in range(300):
        a = np.full((n, 1), 1.0 if (k // 25) % 2 == 0 else -1.0)
        rv, rs = vec.step(a), sync.step(a)
        assert np.array_equal(rv[0], rs[0]) and np.array_equal(rv[1], rs[1])
        assert not rv[2].any()
        assert np.all(np.abs(rv[0][:, [2, 4]]) <= np.pi)
        wound |= bool(np.any(np.abs(rv[4]["state"][:, [2, 4]]) > np.pi))
    assert wound


def test_next_step_autoreset_ignores_the_action_and_restarts():
    vec = gymnasium.make_vec(ID, num_envs=3, vectorization_mode="vector_entry_point", max_episode_steps=5)
    obs, _ = vec.reset(seed=0)
    for _ in range(5):
        obs, rew, term, trunc, info = vec.step(np.zeros((3, 1)))
    assert trunc.all() and not term.any()
    obs, rew, term, trunc, info = vec.step(np.full((3, 1), np.float64(1.0)))
    assert np.array_equal(rew, np.zeros(3)) and not term.any() and not trunc.any()
    assert info["_seed"].all() and not info["_force"].any()
    assert np.array_equal(info["t"], np.zeros(3)) and np.array_equal(obs, info["state"])
    # the next episode starts afresh: one step later every env is at t = dt again
    _, _, _, _, info = vec.step(np.zeros((3, 1)))
    assert np.array_equal(info["t"], np.full(3, vec.unwrapped.config.dt))


def test_randomized_draws_reproducible_from_the_seed_and_in_the_info():
    vec = gymnasium.make_vec(ID, num_envs=3, vectorization_mode="vector_entry_point", randomization=RANDOM)
    _, a = vec.reset(seed=11)
    _, b = vec.reset(seed=11)
    _, c = vec.reset(seed=12)
    for name in ("m_c", "L1", "J2", "b0", "tau_u", "noise_std", "delay_periods"):
        assert np.array_equal(a["randomization"][name], b["randomization"][name]), name
    assert not np.array_equal(a["randomization"]["m_c"], c["randomization"]["m_c"])
    assert np.all((a["randomization"]["m_c"] >= 0.6) & (a["randomization"]["m_c"] <= 1.0))
    assert set(a["randomization"]["delay_periods"]) <= {0.0, 1.0, 2.0, 3.0}
    single = dipc.gym.DIPCEnv(randomization=RANDOM)
    _, info = single.reset(seed=12)
    assert info["randomization"]["m_c"] == c["randomization"]["m_c"][0]


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda: DIPCVectorEnv(num_envs=0), "num_envs"),
        (lambda: DIPCVectorEnv(num_envs=2.5), "num_envs"),
        (lambda: DIPCVectorEnv(num_envs=True), "num_envs"),
        (lambda: DIPCVectorEnv(num_envs=2, max_episode_steps=0), "max_episode_steps"),
        (lambda: DIPCVectorEnv(num_envs=2, disturbance=lambda t: 0.0), "disturbance"),
        (lambda: DIPCVectorEnv(num_envs=2, render_mode="rgb_array"), "render_mode"),
        (lambda: DIPCVectorEnv(num_envs=2, task="hover"), "task"),
        (lambda: DIPCVectorEnv(num_envs=2, randomization={"m_c": (1, 2)}), "randomization"),
    ],
)
def test_bad_construction(make, needle):
    with pytest.raises(ValueError, match=needle):
        make()


@pytest.mark.parametrize(
    ("actions", "needle"),
    [
        (np.zeros((3, 2)), r"shape \(3, 1\)"),
        (np.zeros(4), "shape"),
        (np.zeros((1, 3)), "shape"),
        (np.array([[0.0], [np.nan], [0.0]]), "finite.*env 1"),
        (np.array([0.0, np.inf, 0.0]), "finite"),
        (np.array([["a"], ["b"], ["c"]]), "dtype"),
        (np.array([[1 + 0j], [0j], [0j]]), "dtype"),
        ([[None], [0.0], [0.0]], "dtype"),
    ],
)
def test_bad_actions_are_refused_before_the_compiled_call(actions, needle):
    vec = DIPCVectorEnv(num_envs=3)
    vec.reset(seed=0)
    before = vec.step(np.zeros((3, 1)))[4]["state"]
    with pytest.raises(ValueError, match=needle):
        vec.step(actions)
    # nothing moved: the next good step goes on from where the env was
    after = vec.step(np.zeros(3))[4]["t"]
    assert np.array_equal(after, np.full(3, 2 * vec.config.dt)) and before.shape == (3, 6)


def test_step_before_reset_and_bad_seed_list():
    vec = DIPCVectorEnv(num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        vec.step(np.zeros(2))
    with pytest.raises(ValueError, match="seed"):
        vec.reset(seed=[1, 2, 3])
    obs, _ = vec.reset(seed=[5, None])
    single = dipc.gym.DIPCEnv()
    assert np.array_equal(obs[0], single.reset(seed=5)[0])


def test_uniform_spec_forms():
    assert Randomization(plant={"m_c": Uniform(0.5, 1.0)}).plant["m_c"] == Uniform(0.5, 1.0)
    assert Randomization(plant={"m_c": [0.5, 1.0]}).plant["m_c"] == Uniform(0.5, 1.0)


def test_same_step_autoreset_is_sync_vector_envs():
    """SAME_STEP (what stable-baselines3 expects): an ended episode restarts within its last step,
    its last observation and info in final_obs / final_info, as SyncVectorEnv(autoreset_mode=SAME_STEP)."""
    mode = gymnasium.vector.AutoresetMode.SAME_STEP
    kwargs = {"num_envs": 3, "max_episode_steps": 40, "randomization": RANDOM}
    vec = gymnasium.make_vec(ID, vectorization_mode="vector_entry_point", autoreset_mode="same_step", **kwargs)
    sync = gymnasium.make_vec(ID, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, **kwargs)
    assert vec.metadata["autoreset_mode"] == mode
    assert np.array_equal(vec.reset(seed=2)[0], sync.reset(seed=2)[0])
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(120):
        a = rng.uniform(-1, 1, (3, 1))
        rv, rs = vec.step(a), sync.step(a)
        for x, y in zip(rv[:4], rs[:4], strict=True):
            assert np.array_equal(x, y)
        same_infos(rv[4], rs[4], ["t", "state", "force", "seed"])
        if "_final_obs" in rs[4]:
            m = rs[4]["_final_obs"]
            assert np.array_equal(rv[4]["_final_obs"], m)
            assert np.array_equal(rv[4]["final_obs"][m], np.stack(rs[4]["final_obs"][m]))  # theirs: objects
            same_infos(rv[4]["final_info"], rs[4]["final_info"], ["t", "state", "force", "status", "is_success"])
            same_infos(rv[4]["final_info"]["reward_terms"], rs[4]["final_info"]["reward_terms"], ["alive", "angle"])
            ends += int(m.sum())
    assert ends >= 3
    with pytest.raises(ValueError, match="autoreset_mode"):
        DIPCVectorEnv(num_envs=2, autoreset_mode="sometimes")


def test_threaded_step_is_the_single_env(monkeypatch):
    """The step split over threads (one range of envs each) gives SyncVectorEnv's numbers."""
    import numba

    import dipc.gym.vector as vector

    monkeypatch.setattr(vector, "ENVS_PER_THREAD", 1)
    vec, sync = both(5, 50, realism=REALISM)
    assert np.array_equal(vec.reset(seed=3)[0], sync.reset(seed=3)[0])
    rng = np.random.default_rng(1)
    for _ in range(80):
        a = rng.uniform(-1, 1, (5, 1))
        rv, rs = vec.step(a), sync.step(a)
        for x, y in zip(rv[:4], rs[:4], strict=True):
            assert np.array_equal(x, y)
    assert vec.unwrapped._pool_size == (min(numba.get_num_threads(), 5) if numba.get_num_threads() > 1 else 0)
    vec.close()
    assert vec.unwrapped._pool is None


def _same_steps(vec, sync, steps, rng, low=-1.0, high=1.0):
    """Step both with the same uniform actions; every returned array equal; the true states seen."""
    states = []
    n = vec.num_envs
    for _ in range(steps):
        a = rng.uniform(low, high, (n, 1))
        rv, rs = vec.step(a), sync.step(a)
        for x, y, what in zip(rv[:4], rs[:4], ("obs", "reward", "terminated", "truncated"), strict=True):
            assert np.array_equal(x, y), what
        same_infos(rv[4], rs[4], ["t", "state", "force", "applied_force", "status", "reason", "is_success"])
        states.append(rv[4]["state"])
    return np.array(states)


def test_lanes_and_one_env_at_a_time_mixed_in_one_step(monkeypatch):
    """Envs whose drawn friction and lag are 0 go through the SIMD lanes, the others one at a time,
    within the same step and the same range of envs (37 envs: a part-filled block of lanes; threads
    claiming ranges of 4): each is the single env."""
    import dipc.gym.vector as vector

    monkeypatch.setattr(vector, "ENVS_PER_THREAD", 4)
    mixed = Randomization(plant={"b0": Normal(0.0, 0.2, 0.0, 0.3)}, tau_u=Normal(0.0, 0.01, 0.0, 0.02))
    vec, sync = both(37, 40, randomization=mixed, realism=dipc.Realism(noise_std=1e-3))
    assert np.array_equal(vec.reset(seed=5)[0], sync.reset(seed=5)[0])
    u = vec.unwrapped
    lane = (u._F == 0.0).all(axis=1) & (u._RP[:, dipc.kernels.RL_ACT] == 0.0)
    assert lane.any() and not lane.all()
    _same_steps(vec, sync, 90, np.random.default_rng(2))


def test_lanes_redo_a_step_exactly_where_the_stage_offsets_are_large():
    """One RK4 step of 10 ms a period and a pumping swing-up: the links turn fast enough that the
    polynomial stage shifts give way to libm's (rk4_step3's rule) in the lanes, still the single env."""
    vec, sync = both(8, 300, task="swingup", substeps=1, track_limit=None)
    assert np.array_equal(vec.reset(seed=1)[0], sync.reset(seed=1)[0])
    states = _same_steps(vec, sync, 250, np.random.default_rng(4))
    h = vec.unwrapped.config.dt
    assert h * np.abs(states[:, :, [3, 5]]).max() > 2 * dipc.kernels.SHIFT_POLY_MAX


def test_disabled_autoreset_is_sync_vector_envs():
    """DISABLED: no autoreset; the caller resets the ended episodes with options={'reset_mask': ...}
    (and seeds for them), as with SyncVectorEnv(autoreset_mode=DISABLED); stepping an ended episode
    is a ValueError naming it."""
    mode = gymnasium.vector.AutoresetMode.DISABLED
    kwargs = {"num_envs": 4, "max_episode_steps": 30, "randomization": RANDOM}
    vec = gymnasium.make_vec(ID, vectorization_mode="vector_entry_point", autoreset_mode="disabled", **kwargs)
    sync = gymnasium.make_vec(ID, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, **kwargs)
    assert vec.metadata["autoreset_mode"] == mode
    assert np.array_equal(vec.reset(seed=3)[0], sync.reset(seed=3)[0])
    rng = np.random.default_rng(6)
    resets = 0
    for k in range(120):
        a = rng.uniform(-1, 1, (4, 1))
        rv, rs = vec.step(a), sync.step(a)
        for x, y in zip(rv[:4], rs[:4], strict=True):
            assert np.array_equal(x, y)
        done = rv[2] | rv[3]
        if done.any():
            if resets == 0:
                with pytest.raises(ValueError, match=r"actions: env \d+'s episode has ended"):
                    vec.step(a)
            seed = [100 + k + i for i in range(4)] if resets % 2 else None
            ov, iv = vec.reset(seed=seed, options={"reset_mask": done})
            os_, is_ = sync.reset(seed=seed, options={"reset_mask": done})
            assert np.array_equal(ov, os_)
            same_infos(iv, is_, ["t", "state", "seed"])
            m = is_["_randomization"]
            assert np.array_equal(iv["randomization"]["m_c"][m], is_["randomization"]["m_c"][m])
            resets += 1
    assert resets >= 3
    with pytest.raises(ValueError, match="reset_mask"):
        vec.reset(options={"reset_mask": np.zeros(4, dtype=bool)})
    with pytest.raises(ValueError, match="reset_mask"):
        vec.reset(options={"reset_mask": [True] * 4})
