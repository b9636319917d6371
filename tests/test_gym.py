"""dipc.gym: Gymnasium's API checks, the env against dipc.simulate, reward, termination, rendering."""

from __future__ import annotations

import runpy
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import dipc  # noqa: E402
import dipc.gym  # noqa: E402
from dipc.disturbances import make_disturbance  # noqa: E402
from dipc.tables import paper_x0  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def drive(env, controller, n, x0=None, seed=0):
    """Run ``controller`` (u in N) through the env for up to ``n`` steps; the observations, infos."""
    base = env.unwrapped
    obs, _ = env.reset(seed=seed, options=None if x0 is None else {"state": x0})
    xs, infos = [obs], []
    for k in range(n):
        obs, reward, terminated, truncated, info = env.step(np.array([controller(k * base.dt, obs) / base.max_force]))
        xs.append(obs)
        infos.append((reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return np.array(xs), infos


@pytest.mark.parametrize("realism", [None, dipc.Realism(noise_std=1e-3, delay=0.02, tau_u=0.01)])
def test_check_env_passes_without_warnings(realism):
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("dipc/DIPC-v0", realism=realism)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning of the checker fails the test
        check_env(env.unwrapped)
    env.close()


def test_registration_and_spaces():
    env = gymnasium.make("dipc/DIPC-v0")
    assert env.spec.id == "dipc/DIPC-v0" and env.spec.max_episode_steps == dipc.gym.MAX_EPISODE_STEPS
    base = env.unwrapped
    assert isinstance(base, dipc.gym.DIPCEnv)
    assert base.action_space.low.tolist() == [-1.0] and base.action_space.high.tolist() == [1.0]
    assert base.observation_space.dtype == np.float64
    obs, info = env.reset(seed=5)
    assert obs.dtype == base.observation_space.dtype and obs in base.observation_space
    assert base.metadata["render_fps"] == 100
    assert set(base.metadata["render_modes"]) == {"rgb_array", "human"}


def test_env_equals_simulate_bit_for_bit():
    """Same controller, start and step: the env's trajectory is dipc.simulate's, exactly."""
    env = gymnasium.make("dipc/DIPC-v0")
    base = env.unwrapped
    for name in ("dbsmc", "lqr", "smc"):
        ctrl = dipc.make_controller(name)
        xs, _ = drive(env, ctrl, 300, x0=paper_x0())
        ref = dipc.simulate(
            ctrl,
            paper_x0(),
            t_final=300 * base.dt,
            dt=base.dt,
            substeps=base.substeps,
            u_max=base.max_force,
            track_limit=base.track_limit,
            backend="numpy",
        )
        assert ref.status == "ok"
        assert np.array_equal(xs, ref.x), name
        # the compiled engine agrees to rounding
        fast = dipc.simulate(
            ctrl, paper_x0(), t_final=3.0, dt=base.dt, substeps=base.substeps, u_max=base.max_force, backend="compiled"
        )
        assert np.allclose(xs, fast.x, rtol=0, atol=1e-10)


def test_env_equals_simulate_with_seeded_start_and_noise():
    env = gymnasium.make("dipc/DIPC-v0", disturbance="noise", disturbance_params={"sigma": 2.0})
    base = env.unwrapped
    ctrl = dipc.make_controller("lqr")
    xs, infos = drive(env, ctrl, 200, seed=11)
    x0 = xs[0]
    d = make_disturbance("noise", base.dt * 1000, base.dt, seed=11, sigma=2.0)
    assert [i[3]["disturbance"] for i in infos] == d[:200].tolist()
    ref = dipc.simulate(
        ctrl,
        x0,
        t_final=2.0,
        dt=base.dt,
        substeps=base.substeps,
        disturbance=d[:200],
        u_max=base.max_force,
        backend="numpy",
    )
    assert np.array_equal(xs, ref.x)
    # another seed: another start and another disturbance
    xs2, infos2 = drive(env, ctrl, 5, seed=12)
    assert not np.array_equal(xs2[0], x0) and infos2[0][3]["disturbance"] != infos[0][3]["disturbance"]


REALISMS = [
    dipc.Realism(tau_u=0.02),
    dipc.Realism(tau_u=0.01, du_max=400.0),
    dipc.Realism(delay=0.02),
    dipc.Realism(noise_std=(1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2), quant_x0=1e-4, quant_phi=1e-3),
    dipc.Realism(velocity="diff", velocity_cutoff=20.0, delay=0.01, tau_u=0.01, noise_std=1e-4),
]


@pytest.mark.parametrize(
    "realism",
    REALISMS,
    ids=lambda r: ",".join(f"{k}" for k, v in r.to_dict().items() if v not in (0.0, None, "true", [0.0] * 6)),
)
def test_env_equals_simulate_with_realism_and_friction(realism):
    """With actuator and sensor effects and a plant with friction, the env's true states are
    dipc.simulate's x and its observations the measurements y, bit for bit (same seed)."""
    plant = dipc.DIPCParams(b0=0.2, b1=0.002, cf0=0.1)
    env = gymnasium.make("dipc/DIPC-v0", params=plant, realism=realism)
    base = env.unwrapped
    ctrl = dipc.make_controller("dbsmc")
    obs, info = env.reset(seed=9, options={"state": paper_x0()})
    observations, states = [obs], [info["state"]]
    for k in range(150):
        obs, _, terminated, _, info = env.step(np.array([ctrl(k * base.dt, obs) / base.max_force]))
        observations.append(obs)
        states.append(info["state"])
        if terminated:
            break
    ref = dipc.simulate(
        lambda t, y: ctrl(t, y),  # a plain policy of the observation, as the agent above
        paper_x0(),
        params=plant,
        t_final=1.5,
        dt=base.dt,
        substeps=base.substeps,
        u_max=base.max_force,
        track_limit=base.track_limit,
        realism=realism,
        seed=9,
        backend="numpy",
    )
    n = len(states)
    assert ref.x.shape[0] == n
    assert np.array_equal(np.array(states), ref.x)
    if realism.has_sensor:
        assert np.array_equal(np.array(observations), ref.y)
        assert not np.array_equal(np.array(observations), ref.x)
    else:
        assert np.array_equal(np.array(observations), ref.x)


def test_reset_seed_determinism_and_start_noise():
    env = gymnasium.make("dipc/DIPC-v0", init_noise=0.02)
    a, _ = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    c, _ = env.reset(seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.all(np.abs(a) <= 0.02)
    exact, _ = env.reset(seed=3, options={"state": paper_x0()})
    assert np.array_equal(exact, paper_x0())


def test_action_scaling_and_clipping():
    env = gymnasium.make("dipc/DIPC-v0", max_force=20.0)
    env.reset(seed=0, options={"state": np.zeros(6)})
    _, _, _, _, info = env.step(np.array([0.5]))
    assert info["force"] == 10.0 and info["applied_force"] == 10.0
    _, _, _, _, info = env.step(np.array([3.0]))
    assert info["force"] == 20.0


def test_fall_terminates_without_alive_bonus():
    env = gymnasium.make("dipc/DIPC-v0")
    xs, infos = drive(env, lambda t, x: 0.0, 500, x0=paper_x0())
    reward, terminated, truncated, info = infos[-1]
    assert terminated and not truncated
    assert info["status"] == "fell" and info["reason"] == "pendulum_fell"
    assert info["reward_terms"]["alive"] == 0.0
    assert reward == pytest.approx(sum(info["reward_terms"].values()))
    # every step before the last paid the alive bonus
    assert all(i[3]["reward_terms"]["alive"] == 1.0 for i in infos[:-1])
    assert max(abs(xs[-1][2]), abs(xs[-1][4])) > np.pi / 2


def test_leaving_the_track_terminates():
    env = gymnasium.make("dipc/DIPC-v0", track_limit=0.02)
    _, infos = drive(env, lambda t, x: 32.0, 100, x0=np.zeros(6))
    _, terminated, _, info = infos[-1]
    assert terminated and info["reason"] == "left_track" and info["status"] == "fell"


def test_time_limit_truncates():
    env = gymnasium.make("dipc/DIPC-v0")
    _, infos = drive(env, dipc.make_controller("lqr"), 2000, x0=paper_x0())
    assert len(infos) == 1000
    _, terminated, truncated, info = infos[-1]
    assert truncated and not terminated and info["status"] == "ok"


def test_plant_and_options_reach_the_env():
    heavy = dipc.DIPCParams(m_c=1.5)
    env = gymnasium.make("dipc/DIPC-v0", params=heavy, dt=0.02, substeps=5, track_limit=None, realism=dipc.Realism())
    base = env.unwrapped
    assert base.params is heavy and base.metadata["render_fps"] == 50
    ctrl = dipc.make_controller("lqr", model=heavy)
    xs, _ = drive(env, ctrl, 50, x0=paper_x0())
    ref = dipc.simulate(ctrl, paper_x0(), params=heavy, t_final=1.0, dt=0.02, substeps=5, u_max=32.0, backend="numpy")
    assert np.array_equal(xs, ref.x)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"realism": object()}, "realism"),
        ({"realism": dipc.Realism(delay=0.015)}, "delay"),
        ({"dt": -1.0}, "dt"),
        ({"max_force": 0.0}, "max_force"),
        ({"track_limit": float("nan")}, "track_limit"),
        ({"disturbance": "wind"}, "disturbance"),
        ({"reward_weights": {"speed": 1.0}}, "reward_weights"),
        ({"render_mode": "ansi"}, "render_mode"),
        ({"params": {"m_c": 1.0}}, "params"),
    ],
)
def test_bad_arguments(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        dipc.gym.DIPCEnv(**kwargs)


def test_render_rgb_array_and_human():
    env = gymnasium.make("dipc/DIPC-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([0.5]))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.close()
    env.close()
    human = gymnasium.make("dipc/DIPC-v0", render_mode="human")
    human.reset(seed=0)
    human.step(np.array([0.0]))
    assert human.render() is None
    human.close()


def test_example_drives_the_env_with_a_controller(capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["gym_controller.py", "--controller", "lqr", "--steps", "50"])
    with pytest.raises(SystemExit) as exc:
        runpy.run_path(str(ROOT / "examples" / "gym_controller.py"), run_name="__main__")
    assert exc.value.code == 0
    assert "lqr: 50 steps" in capsys.readouterr().out
