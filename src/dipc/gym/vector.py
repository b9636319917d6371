"""``DIPCVectorEnv``: N copies of :class:`dipc.gym.DIPCEnv` stepped in one compiled call.

``gymnasium.make_vec("dipc/DIPC-v0", num_envs=N, vectorization_mode="vector_entry_point")`` builds
it (the registered ``vector_entry_point``).  Each env is the single env: the same settings, the
same draws from its own ``np_random`` at each reset (seeded ``seed + i`` by ``reset(seed=seed)``, as
Gymnasium's ``SyncVectorEnv`` seeds its envs), and the period of :mod:`dipc.gym.vector_step`, which
compiles the kernels the single env steps with; env ``i`` gives the trajectory, rewards and flags
of a single env with the same seed and actions, bit for bit (``tests/test_gym_vector.py``).
Autoreset is Gymnasium's ``NEXT_STEP``: the step after an episode ends resets that env, ignores its
action and returns its first observation with reward 0 and both flags False.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import kernels
from ..tables import Status
from . import rules
from .config import draw_episode, draw_start, env_config, observation_high
from .vector_step import reset_envs, step_envs

__all__ = ["DIPCVectorEnv", "check_actions"]

_LABELS = np.array([Status(c).label for c in range(4)])
_REASONS = np.array([Status(c).reason for c in range(4)])
_TERMS = ("alive", "angle", "position", "effort")
#: The fewest envs a thread of the step gets (below it, fewer threads: a thread's start costs more).
ENVS_PER_THREAD = 64
#: Ranges of envs per thread of the step (taken in turn, so a busy machine's slow thread does fewer).
CHUNKS_PER_THREAD = 4
#: The autoreset modes the vector env offers, by their names (``"next_step"``, ``"NextStep"``, ...).
_MODES = {
    key: mode
    for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
    for key in (mode, mode.value.lower(), mode.name.lower())
}


class DIPCVectorEnv(VectorEnv):
    """``num_envs`` DIPC envs with one compiled step (Gymnasium's ``VectorEnv``, ``NEXT_STEP`` autoreset).

    Parameters
    ----------
    num_envs : int
        The number of envs, ``>= 1``.
    max_episode_steps : int
        Truncation after this many steps of an episode (``gymnasium.make_vec`` passes the registered
        1000), as the single env's ``TimeLimit``.
    render_mode : None
        The vector env does not render; anything but ``None`` is refused.
    autoreset_mode : gymnasium.vector.AutoresetMode or str
        ``NEXT_STEP`` (default, Gymnasium's own) or ``SAME_STEP`` (an ended episode is reset within
        its last step, its last observation and info in ``infos["final_obs"]`` and
        ``infos["final_info"]``, as stable-baselines3 expects).
    **settings
        The keyword arguments of :class:`dipc.gym.DIPCEnv` (``params``, ``dt``, ``task``,
        ``realism``, ``randomization``, ...), the same for every env, except a callable
        ``disturbance`` (it cannot run inside the compiled step; an array or a name can) and a
        ``render_mode``; each is refused with a ``ValueError``.

    Notes
    -----
    ``step`` takes an array of ``num_envs`` finite actions (shape ``(num_envs, 1)`` or
    ``(num_envs,)``); anything else is a ``ValueError`` naming ``actions`` before the compiled call.
    ``infos`` is a dict of arrays, each with its boolean ``_key`` mask: ``t`` and ``state`` for
    every env, the step keys of :meth:`dipc.gym.DIPCEnv.step` for the envs stepped, ``seed`` and
    ``randomization`` for the envs reset.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int = 1000,
        render_mode=None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **settings: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, int) or max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be an integer >= 1, got {max_episode_steps!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode: the vector env does not render, got {render_mode!r}")
        mode = _MODES.get(autoreset_mode if isinstance(autoreset_mode, AutoresetMode) else str(autoreset_mode).lower())
        if mode is None:
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {autoreset_mode!r}")
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self._same_step = mode == AutoresetMode.SAME_STEP
        cfg = env_config(settings.pop("params", None), **settings)
        if cfg.disturbance[0] == "callable":
            raise ValueError("disturbance: a callable cannot run in the compiled vector step; give an array or a name")
        self.config, self.num_envs, self.max_episode_steps = cfg, int(num_envs), max_episode_steps
        self.render_mode = None
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        high = observation_high(cfg.track_limit)
        self.single_observation_space = spaces.Box(-high, high, dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._high = tuple(float(v) for v in high)
        self._static = (cfg.dt, cfg.substeps, cfg.max_force, cfg.track, cfg.fall_angle, rules.TASK_CODES[cfg.task])
        self._allocate()

    def _allocate(self) -> None:
        n, cfg = self.num_envs, self.config
        nbuf = max(cfg.realism.delay_periods(cfg.dt), cfg.randomization.max_delay) + 1
        kind, value, _, steps = cfg.disturbance
        dlen = {"name": steps, "array": 0 if value is None else np.size(value)}.get(kind, 0)
        self._X, self._U, self._K = np.zeros((n, 6)), np.zeros(n), np.zeros(n, dtype=np.int64)
        self._MEM, self._BUF, self._SSEED = np.zeros((n, 6)), np.zeros((n, nbuf, 6)), np.zeros(n, dtype=np.uint64)
        self._P = np.tile(cfg.params.as_array(), (n, 1))
        self._F = np.tile(np.array(cfg.params.friction()), (n, 1))
        self._rp0 = np.zeros(kernels.RL_LEN) if cfg.realism.is_ideal else self._packed(cfg.realism)
        self._RP = np.tile(self._rp0, (n, 1))
        self._D = np.zeros((n, dlen))
        if kind == "array":
            self._D[:] = value
        self._DLEN = np.full(n, dlen, dtype=np.int64)
        self._done = np.zeros(n, dtype=bool)
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._started = False
        self._pool: ThreadPoolExecutor | None = None
        self._pool_size = 0

    def _packed(self, realism) -> np.ndarray:
        cfg = self.config
        return np.zeros(kernels.RL_LEN) if realism.is_ideal else realism.packed(cfg.dt, cfg.substeps, cfg.episode_steps)

    # ---- the Gymnasium API ----
    def reset(self, *, seed: int | list | None = None, options: dict[str, Any] | None = None):
        """Start an episode in every env: ``seed`` an int (env ``i`` seeded ``seed + i``), a list of
        ``num_envs`` ints or ``None``s, or ``None``; ``options={"state": x0}`` starts every env at
        ``x0`` (6 numbers, or ``(num_envs, 6)``).  Returns the observations and the infos."""
        super().reset(seed=seed if isinstance(seed, int) else None)
        n = self.num_envs
        seeds = [seed + i for i in range(n)] if isinstance(seed, int) else [None] * n if seed is None else list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed: a list of seeds must have num_envs = {n} entries, got {len(seeds)}")
        options = options or {}
        unknown = sorted(set(options) - {"state"})
        if unknown:
            raise ValueError(f"reset options: unknown key(s) {', '.join(unknown)}; valid: state")
        states = options.get("state")
        if states is not None:
            states = np.broadcast_to(np.asarray(states, dtype=np.float64), (n, 6)) if np.ndim(states) <= 2 else states
        for i, s in enumerate(seeds):
            if s is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(s)
        self._done[:] = False
        self._started = True
        out = np.zeros((n, 6))
        reset = self._reset_some(np.arange(n), out, seeds, states)
        every = reset["mask"]
        infos = {"t": np.zeros(n), "_t": every, "state": self._X.copy(), "_state": every}
        self._add_reset(infos, reset)
        return out, infos

    def step(self, actions):
        """One period of every env (``NEXT_STEP`` autoreset: an env whose episode ended on the last
        step is reset instead).  Returns ``(observations, rewards, terminations, truncations,
        infos)``, arrays of ``num_envs`` rows."""
        if not self._started:
            raise RuntimeError("call reset before step")
        a = check_actions(actions, self.num_envs)
        n = self.num_envs
        skip = self._done.copy()
        out = np.zeros((n, 16))
        codes = np.zeros(n, dtype=np.int64)
        succ = np.zeros(n, dtype=bool)
        ids = np.flatnonzero(skip)
        reset_info = self._reset_some(ids, out, [None] * ids.size, None) if ids.size else None
        args = (skip, a, self._X, self._U, self._K, self._MEM, self._BUF, self._SSEED, self._P, self._F, self._RP,
                self._D, self._DLEN, (*self._static, self.max_episode_steps), self.config.weight_tuple, self._high,
                out, codes, succ)  # fmt: skip
        self._run(args)
        obs = out[:, :6].copy()
        terminated, truncated = out[:, 7] != 0.0, out[:, 8] != 0.0
        done = terminated | truncated
        if self._same_step:
            return obs, out[:, 6].copy(), terminated, truncated, self._same_step_reset(done, obs, out, codes, succ)
        self._done = done
        return obs, out[:, 6].copy(), terminated, truncated, self._step_infos(~skip, out, codes, succ, reset_info)

    def _same_step_reset(self, done, obs, out, codes, succ) -> dict:
        """``SAME_STEP``: reset the envs ``done`` within this step, their last observation and step
        info in ``infos["final_obs"]`` and ``infos["final_info"]`` (arrays and a dict of arrays, masked
        by ``done``, as ``SyncVectorEnv`` gives them)."""
        n = self.num_envs
        if not done.any():
            return self._step_infos(np.ones(n, dtype=bool), out, codes, succ, None)
        ids = np.flatnonzero(done)
        final_info = self._step_infos(done, out, codes, succ, None, every=done)
        final_obs = np.zeros((n, 6))
        final_obs[ids] = obs[ids]
        fresh = np.zeros((n, 6))
        reset = self._reset_some(ids, fresh, [None] * ids.size, None)
        obs[ids] = fresh[ids]
        infos = self._step_infos(~done, out, codes, succ, reset)
        infos["final_obs"], infos["_final_obs"] = final_obs, done
        infos["final_info"], infos["_final_info"] = final_info, done
        return infos

    # ---- internals ----
    def _run(self, args) -> None:
        """:func:`dipc.gym.vector_step.step_envs` over every env, without the GIL, on
        ``numba.get_num_threads()`` threads: the envs in :data:`CHUNKS_PER_THREAD` ranges per thread
        (each of at least :data:`ENVS_PER_THREAD` envs) that the threads take in turn, so a thread
        the machine holds up leaves its later ranges to the others; waiting threads block (no
        spinning)."""
        n = self.num_envs
        threads = max(1, min(numba.get_num_threads(), n // ENVS_PER_THREAD))
        if threads == 1:
            step_envs(0, n, *args)
            return
        if self._pool is None or self._pool_size != threads:
            if self._pool is not None:
                self._pool.shutdown()
            self._pool, self._pool_size = ThreadPoolExecutor(threads, thread_name_prefix="dipc-vector"), threads
        chunks = max(threads, min(threads * CHUNKS_PER_THREAD, n // ENVS_PER_THREAD))
        edges = np.linspace(0, n, chunks + 1).astype(int)
        jobs = [self._pool.submit(step_envs, edges[c], edges[c + 1], *args) for c in range(chunks)]
        for job in jobs:
            job.result()

    def _reset_some(self, ids: np.ndarray, out: np.ndarray, seeds: list, states) -> dict:
        """Draw and start the episodes of envs ``ids`` (their observations into ``out``); their infos."""
        cfg, m = self.config, ids.size
        X0 = np.empty((m, 6))
        ep_seeds = np.empty(m, dtype=np.uint64)
        values: dict[str, np.ndarray] = {}
        plain = states is None and cfg.randomization.is_empty and cfg.disturbance[0] != "name"
        for j, i in enumerate(ids):
            if plain:  # draw_episode's draws without its records: the common case, faster
                X0[j], ep_seeds[j] = draw_start(cfg, self._rngs[i], seeds[j])
                continue
            ep = draw_episode(cfg, self._rngs[i], seeds[j], None if states is None else states[i])
            X0[j] = ep.x
            ep_seeds[j] = ep.seed
            if ep.values or cfg.disturbance[0] == "name":
                self._episode_arrays(i, ep)
                for name, v in ep.values.items():
                    values.setdefault(name, np.zeros(self.num_envs))[i] = v
        reset_envs(ids, X0, ep_seeds, self._X, self._U, self._K, self._MEM, self._BUF, self._SSEED, self._RP,
                   cfg.dt, self._static[5], out)  # fmt: skip
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[ids] = True
        seed_arr = np.zeros(self.num_envs, dtype=np.int64)
        seed_arr[ids] = ep_seeds.astype(np.int64)
        rand = {**values, **{f"_{k}": mask for k in values}}
        return {"mask": mask, "seed": seed_arr, "randomization": rand}

    def _episode_arrays(self, i: int, ep) -> None:
        """Env ``i``'s rows of the plant, the realism and the disturbance for the episode ``ep``."""
        self._P[i] = ep.params.as_array()
        self._F[i] = ep.params.friction()
        self._RP[i] = self._rp0 if ep.realism is self.config.realism else self._packed(ep.realism)
        if self.config.disturbance[0] == "name":
            d = ep.disturbance[: self._D.shape[1]]
            self._D[i, : d.size] = d
            self._DLEN[i] = d.size

    def _step_infos(self, stepped, out, codes, succ, reset, every=None) -> dict:
        """The infos of a step: ``t`` and ``state`` masked by ``every`` (default all envs), the step
        keys by ``stepped``, the reset keys by the envs ``reset`` started."""
        n = self.num_envs
        every = np.ones(n, dtype=bool) if every is None else every
        state = self._X.copy()
        t = self._K * self.config.dt
        infos: dict[str, Any] = {"t": t, "_t": every, "state": state, "_state": every}
        for key, col in (("force", 13), ("disturbance", 14), ("applied_force", 15)):
            infos[key], infos[f"_{key}"] = out[:, col].copy(), stepped
        infos["status"], infos["_status"] = _LABELS[codes], stepped
        infos["reason"], infos["_reason"] = _REASONS[codes], stepped
        terms = {name: out[:, 9 + j].copy() for j, name in enumerate(_TERMS)}
        infos["reward_terms"] = {**terms, **{f"_{name}": stepped for name in _TERMS}}
        infos["_reward_terms"] = stepped
        infos["is_success"], infos["_is_success"] = succ, stepped
        if reset is not None:
            self._add_reset(infos, reset)
        return infos

    @staticmethod
    def _add_reset(infos: dict, reset: dict) -> None:
        mask = reset["mask"]
        infos["seed"], infos["_seed"] = reset["seed"], mask
        infos["randomization"], infos["_randomization"] = reset["randomization"], mask

    def close_extras(self, **kwargs: Any) -> None:
        """Stop the step's threads (no windows, no processes to release)."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


def check_actions(actions, num_envs: int) -> np.ndarray:
    """The actions of ``num_envs`` envs as a float64 array of shape ``(num_envs,)``; ``ValueError``
    naming ``actions`` on a wrong shape, a non-real dtype or a non-finite entry."""
    a = np.asarray(actions)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"actions must be real numbers (a float or integer dtype), got dtype {a.dtype}")
    if a.shape not in ((num_envs, 1), (num_envs,)):
        raise ValueError(f"actions must have shape ({num_envs}, 1) or ({num_envs},), got {a.shape}")
    a = np.ascontiguousarray(a.reshape(num_envs), dtype=np.float64)
    bad = ~np.isfinite(a)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"actions must be finite, got {a[i]!r} for env {i}")
    return a
