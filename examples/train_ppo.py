"""Train a balance policy with PPO (stable-baselines3) on dipc's vector env, export it as dipc's MLP law.

Needs the optional extra ``rl`` (``pip install 'dipc[rl]'``: stable-baselines3 and torch).  Run from
the repository root::

    python examples/train_ppo.py --timesteps 1000000 --out docs/learning/policy.npz
    python examples/train_ppo.py --no-randomization --out docs/learning/policy_nominal.npz
    dipc simulate --controller mlp --set weights=docs/learning/policy.npz --phi1 0.1

The env is ``dipc/DIPC-v0`` as :class:`dipc.gym.DIPCVectorEnv` (``SAME_STEP`` autoreset, the
semantics of stable-baselines3's ``VecEnv``, through the small adapter :class:`SB3VecEnv`), the
balance task, with the domain randomisation :data:`RANDOMIZATION` unless ``--no-randomization``,
observations and rewards normalised by SB3's ``VecNormalize``.  The policy is SB3's ``MlpPolicy``
(two tanh layers of 64); its deterministic action is the mean of the Gaussian,
``W2 tanh(W1 tanh(W0 obs_n + b0) + b1) + b2`` with ``obs_n = (obs - mean) / std``, which is dipc's
MLP law with the normalisation folded into ``W0, b0`` and ``u_scale = max_force`` (the env and the
law both clip the action to [-1, 1]), so the exported ``.npz`` runs in ``dipc simulate``,
``dipc roa``, ``dipc montecarlo`` and ``dipc benchmark``.  With torch on one thread
(``--torch-threads 1``, the default) a second run with the same seed writes the same bytes.
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np

import dipc
import dipc.gym
from dipc.controllers import MLP
from dipc.gym import Randomization

#: The randomisation of the training episodes: the plant's masses within +-20 %, the first link's
#: length within +-10 %, an actuator lag up to 10 ms, sensor noise up to 1e-3 and a delay of up to
#: one period (10 ms); starts within +-0.1 of upright in every state.
RANDOMIZATION = Randomization(
    plant={"m_c": (0.64, 0.96), "m_p1": (0.4, 0.6), "m_p2": (0.24, 0.36), "L1": (0.27, 0.33)},
    tau_u=(0.0, 0.01),
    noise_std=(0.0, 1e-3),
    delay=(0, 1),
    start=0.1,
)


def sb3_vec_env(num_envs: int, randomization: bool, seed: int):
    """The adapter of :class:`dipc.gym.DIPCVectorEnv` to stable-baselines3's ``VecEnv`` (made
    here so that importing this file needs no stable-baselines3)."""
    from stable_baselines3.common.vec_env import VecEnv

    class SB3VecEnv(VecEnv):
        """SB3's ``VecEnv`` over a ``SAME_STEP`` DIPCVectorEnv: ``dones = terminated | truncated``,
        ``infos[i]["terminal_observation"]`` and ``"TimeLimit.truncated"`` for the envs that ended."""

        def __init__(self, env):
            self.render_mode = None  # the vector env does not render
            super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
            self.env, self._actions, self._next_seed = env, None, seed

        def reset(self):
            obs, _ = self.env.reset(seed=self._next_seed)
            self._next_seed = None
            return obs

        def step_async(self, actions):
            self._actions = np.asarray(actions, dtype=np.float64)

        def step_wait(self):
            obs, rew, term, trunc, info = self.env.step(self._actions)
            dones = term | trunc
            infos = [{} for _ in range(self.num_envs)]
            for i in np.flatnonzero(dones):
                infos[i] = {
                    "terminal_observation": info["final_obs"][i],
                    "TimeLimit.truncated": bool(trunc[i] and not term[i]),
                }
            return obs, rew.astype(np.float32), dones, infos

        def close(self):
            self.env.close()

        def get_attr(self, attr_name, indices=None):
            return [getattr(self.env, attr_name)] * len(self._get_indices(indices))

        def set_attr(self, attr_name, value, indices=None):
            setattr(self.env, attr_name, value)

        def env_method(self, method_name, *args, indices=None, **kwargs):
            return [getattr(self.env, method_name)(*args, **kwargs)] * len(self._get_indices(indices))

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * len(self._get_indices(indices))

    kwargs = {"randomization": RANDOMIZATION} if randomization else {}
    env = gymnasium.make_vec(
        dipc.gym.ENV_ID,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode="same_step",
        **kwargs,
    )
    return SB3VecEnv(env)


def export_mlp(model, path: str, obs_mean=None, obs_std=None) -> MLP:
    """The PPO policy's deterministic action as dipc's MLP law, written to ``path`` (``.npz``).

    The observation normalisation of training (``(obs - obs_mean) / obs_std``, SB3's
    ``VecNormalize``) is folded into the first layer, ``W0 / obs_std`` and
    ``b0 - (W0 / obs_std) obs_mean``, so the law takes the raw observation."""
    import torch

    layers = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    layers.append(model.policy.action_net)
    arrays = {}
    for i, lin in enumerate(layers):
        arrays[f"W{i}"] = lin.weight.detach().cpu().numpy().astype(np.float64)
        arrays[f"b{i}"] = lin.bias.detach().cpu().numpy().astype(np.float64)
    if obs_mean is not None:
        arrays = fold_normalization(arrays, obs_mean, obs_std)
    np.savez(path, **arrays)
    return MLP(weights=path, activation="tanh")


def fold_normalization(arrays: dict, mean, std) -> dict:
    """The layers ``{"W0", "b0", ...}`` of a network on ``(obs - mean) / std`` as a network on ``obs``:
    ``W0 / std`` (column by column) and ``b0 - (W0 / std) mean``; the other layers as they are."""
    out = dict(arrays)
    out["W0"] = np.asarray(arrays["W0"], dtype=np.float64) / np.asarray(std, dtype=np.float64)[None, :]
    out["b0"] = np.asarray(arrays["b0"], dtype=np.float64) - out["W0"] @ np.asarray(mean, dtype=np.float64)
    return out


def export_gap(model, venv, law: MLP, n: int = 256, seed: int = 7) -> float:
    """The largest ``|law(obs) - max_force clip(policy(normalise(obs)))|`` [N] over ``n`` observations
    near upright: the exported law is the trained policy (to float32 rounding)."""
    rng = np.random.default_rng(seed)
    obs = rng.uniform(-0.3, 0.3, size=(n, 6))
    act, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    ref = law.u_scale * np.clip(np.asarray(act, dtype=np.float64).reshape(-1), -1.0, 1.0)
    return float(max(abs(law(0.0, o) - r) for o, r in zip(obs, ref)))


def evaluate(law: MLP, episodes: int = 64, seed: int = 1000) -> dict:
    """Return and length of ``episodes`` balance episodes of the law in the nominal env, and the law
    from the paper's start through ``dipc.simulate`` (10 s, compiled)."""
    env = dipc.gym.DIPCVectorEnv(num_envs=episodes)
    obs, _ = env.reset(seed=seed)
    total, alive = np.zeros(episodes), np.ones(episodes, dtype=bool)
    steps = np.zeros(episodes, dtype=int)
    for k in range(env.max_episode_steps):
        u = np.array([law(k * env.config.dt, o) for o in obs]) / env.config.max_force
        obs, rew, term, trunc, _ = env.step(u)
        total += np.where(alive, rew, 0.0)
        steps += alive
        alive &= ~(term | trunc)
        if not alive.any():
            break
    run = dipc.simulate(law, dipc.tables.paper_x0(), t_final=10.0, dt=0.01, substeps=10, u_max=32.0)
    return {"mean_return": float(total.mean()), "full_episodes": int((steps == env.max_episode_steps).sum()),
            "paper_start_status": run.status}  # fmt: skip


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--timesteps", type=int, default=1_000_000, help="PPO timesteps (default 1e6)")
    p.add_argument("--num-envs", type=int, default=64, help="envs of the vector env (default 64)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--torch-threads", type=int, default=1,
                   help="torch's threads (default 1; 0 leaves torch's default)")  # fmt: skip
    p.add_argument("--no-randomization", action="store_true", help="train on the nominal plant and an ideal loop")
    p.add_argument("--out", default="policy.npz", help="the exported MLP law's weights (.npz)")
    args = p.parse_args(argv)
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    venv = VecMonitor(sb3_vec_env(args.num_envs, not args.no_randomization, args.seed))
    venv.reset()  # seeded; then one step at zero force (the sequence docs/learning/*.npz were trained with)
    venv.step(np.zeros((args.num_envs, 1)))
    if args.torch_threads > 0:  # numba's OpenMP start (dipc's batch engine) sets the count torch shares
        torch.set_num_threads(args.torch_threads)
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=np.inf, gamma=0.99)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=1024, n_epochs=10, learning_rate=3e-4, gamma=0.99,
                gae_lambda=0.95, policy_kwargs={"log_std_init": -1.0}, seed=args.seed, device="cpu", verbose=0)  # fmt: skip
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.timesteps)
    wall = time.perf_counter() - t0
    rms = venv.obs_rms
    law = export_mlp(model, args.out, rms.mean, np.sqrt(rms.var + venv.epsilon))
    gap = export_gap(model, venv, law)
    result = evaluate(law)
    print(
        f"PPO {args.timesteps} timesteps on {args.num_envs} envs "
        f"({'nominal' if args.no_randomization else 'randomised'}): {wall:.1f} s; wrote {args.out}; "
        f"nominal env: mean return {result['mean_return']:.1f} over 64 episodes, "
        f"{result['full_episodes']}/64 balanced the full 1000 steps; from the paper's start: {result['paper_start_status']}; "
        f"the law against the policy: max |du| {gap:.1e} N"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
