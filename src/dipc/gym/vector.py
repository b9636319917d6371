"""``DIPCVectorEnv``: N copies of :class:`dipc.gym.DIPCEnv` stepped in one compiled call.

``gymnasium.make_vec("dipc/DIPC-v0", num_envs=N, vectorization_mode="vector_entry_point")`` builds
it (the registered ``vector_entry_point``).  Each env is the single env: the same settings, the
same draws from its own ``np_random`` at each reset (seeded ``seed + i`` by ``reset(seed=seed)``, as
Gymnasium's ``SyncVectorEnv`` seeds its envs), and the period of :mod:`dipc.gym.vector_step`, which
compiles the kernels the single env steps with; env ``i`` gives the trajectory, rewards and flags
of a single env with the same seed and actions, bit for bit (``tests/test_gym_vector.py``).
Autoreset is Gymnasium's ``NEXT_STEP`` by default: the step after an episode ends resets that env,
ignores its action and returns its first observation with reward 0 and both flags False.

A step is one compiled call per range of envs (on the step's threads) that resets the envs whose
episode ended, with their draws compiled (:mod:`dipc.gym.vector_draws`), steps the others and writes
every output array; the Python around it checks the actions and puts the arrays into the infos.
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
from .config import draw_episode, env_config, observation_high
from .vector_draws import G_LEN, generator_row, reset_spec
from .vector_step import (
    B_ROWS,
    B_SUCCESS,
    B_TERMINATED,
    B_TRUNCATED,
    F_APPLIED,
    F_DISTURBANCE,
    F_FORCE,
    F_REWARD,
    F_ROWS,
    F_T,
    F_TERMS,
    MODE_RESET,
    MODE_STARTED,
    reset_envs,
    start_envs,
    step_envs,
)

__all__ = ["DIPCVectorEnv", "check_actions"]

_LABELS = np.array([Status(c).label for c in range(4)])
_REASONS = np.array([Status(c).reason for c in range(4)])
# the same strings as rows of code points: np.take of rows and a view is faster than a string take
_LABEL_ROWS = _LABELS.view(np.uint32).reshape(len(_LABELS), -1)
_REASON_ROWS = _REASONS.view(np.uint32).reshape(len(_REASONS), -1)
_TERMS = ("alive", "angle", "position", "effort")
#: The fewest envs a thread of the step gets (below it, fewer threads: a thread's start costs more).
ENVS_PER_THREAD = 64
#: Ranges of envs per thread of the step (taken in turn, so a busy machine's slow thread does fewer).
CHUNKS_PER_THREAD = 4
#: The most envs in one range (two blocks of the lanes, :data:`dipc.gym.vector_step.LANES`).
ENVS_PER_CHUNK = 128
#: The autoreset modes the vector env offers, by their names (``"next_step"``, ``"NextStep"``, ...).
_MODES = {
    key: mode
    for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED)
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
        ``NEXT_STEP`` (default, Gymnasium's own), ``SAME_STEP`` (an ended episode is reset within
        its last step, its last observation and info in ``infos["final_obs"]`` and
        ``infos["final_info"]``, as stable-baselines3 expects) or ``DISABLED`` (no autoreset: the
        caller resets ended episodes with ``reset(options={"reset_mask": mask})``; a step of an env
        whose episode ended is a ``ValueError``).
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
    ``randomization`` for the envs reset.  The arrays a step returns are its own (new each step).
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
            raise ValueError(f"autoreset_mode must be NEXT_STEP, SAME_STEP or DISABLED, got {autoreset_mode!r}")
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self._mode = mode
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
        self._static = (
            cfg.dt, cfg.substeps, cfg.max_force, cfg.track, cfg.fall_angle, rules.TASK_CODES[cfg.task],
            max_episode_steps,
        )  # fmt: skip
        spec = reset_spec(cfg)
        self._names = spec.names
        self._rs = (spec.start, spec.spec, spec.flags, spec.base, spec.rp_base, spec.h)
        # a named disturbance is made per episode in Python (dipc.disturbances), so are its draws
        self._compiled_draws = cfg.disturbance[0] != "name" and not numba.config.DISABLE_JIT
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
        self._obs = np.zeros((n, 6))
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._G = np.zeros((n, G_LEN), dtype=np.uint64)
        self._unstarted = np.ones(n, dtype=bool)  # envs never reset
        self._pool: ThreadPoolExecutor | None = None
        self._pool_size = 0

    def _packed(self, realism) -> np.ndarray:
        cfg = self.config
        return np.zeros(kernels.RL_LEN) if realism.is_ideal else realism.packed(cfg.dt, cfg.substeps, cfg.episode_steps)

    # ---- the Gymnasium API ----
    def reset(self, *, seed: int | list | None = None, options: dict[str, Any] | None = None):
        """Start an episode in every env: ``seed`` an int (env ``i`` seeded ``seed + i``), a list of
        ``num_envs`` ints or ``None``s, or ``None``; ``options={"state": x0}`` starts every env at
        ``x0`` (6 numbers, or ``(num_envs, 6)``); ``options={"reset_mask": mask}`` (a boolean array of
        ``num_envs``, as Gymnasium's vector envs take it) resets only the envs ``mask`` holds, the
        others keep their episode and observation.  Returns the observations and the infos."""
        super().reset(seed=seed if isinstance(seed, int) else None)
        n = self.num_envs
        seeds = [seed + i for i in range(n)] if isinstance(seed, int) else [None] * n if seed is None else list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed: a list of seeds must have num_envs = {n} entries, got {len(seeds)}")
        options = options or {}
        unknown = sorted(set(options) - {"state", "reset_mask"})
        if unknown:
            raise ValueError(f"reset options: unknown key(s) {', '.join(unknown)}; valid: state, reset_mask")
        mask = self._reset_mask(options.get("reset_mask"))
        states = options.get("state")
        if states is not None:
            states = np.broadcast_to(np.asarray(states, dtype=np.float64), (n, 6)) if np.ndim(states) <= 2 else states
        ids = np.flatnonzero(mask)
        for i in ids:
            s = seeds[i]
            if s is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(s)
                self._G[i] = generator_row(self._rngs[i])
        seed_in = np.array([-1 if seeds[i] is None else seeds[i] for i in ids], dtype=np.int64)
        obs, ep_seeds, values = self._obs, np.zeros(n, dtype=np.int64), np.zeros((n, len(self._names)))
        self._reset_ids(ids, seed_in, states, obs, ep_seeds, values)
        self._done[ids] = False
        self._unstarted[ids] = False
        t = self._K * self.config.dt
        infos = {"t": t, "_t": mask, "state": self._X.copy(), "_state": mask}
        self._add_reset(infos, mask, ep_seeds, values)
        return obs.copy(), infos

    def step(self, actions):
        """One period of every env (``NEXT_STEP`` autoreset: an env whose episode ended on the last
        step is reset instead).  Returns ``(observations, rewards, terminations, truncations,
        infos)``, arrays of ``num_envs`` rows."""
        if self._unstarted.any():
            i = int(np.flatnonzero(self._unstarted)[0])
            raise RuntimeError(f"call reset before step (env {i} has not been reset)")
        a = check_actions(actions, self.num_envs)
        n = self.num_envs
        skip = self._done
        any_skip = bool(skip.any())
        if any_skip and self._mode == AutoresetMode.DISABLED:
            i = int(np.flatnonzero(skip)[0])
            raise ValueError(
                f"actions: env {i}'s episode has ended and autoreset_mode is DISABLED; "
                "reset it first with reset(options={'reset_mask': mask})"
            )
        obs, state = np.empty((n, 6)), np.empty((n, 6))
        fo, bo, codes = np.empty((F_ROWS, n)), np.empty((B_ROWS, n), dtype=bool), np.empty(n, dtype=np.int64)
        ep_seeds, values = np.zeros(n, dtype=np.int64), np.zeros((n, len(self._names)))
        mode = skip.astype(np.int8)
        if any_skip:
            if self._compiled_draws:
                mode *= MODE_RESET
            else:
                mode *= MODE_STARTED
                ids = np.flatnonzero(skip)
                self._reset_ids(ids, np.full(ids.size, -1, dtype=np.int64), None, obs, ep_seeds, values)
        self._run(mode, a, obs, state, fo, bo, codes, ep_seeds, values)
        terminated, truncated = bo[B_TERMINATED], bo[B_TRUNCATED]
        done = terminated | truncated
        rewards = fo[F_REWARD]
        if self._mode == AutoresetMode.SAME_STEP:
            infos = self._same_step_reset(done, obs, state, fo, bo, codes)
        else:
            self._done = done
            infos = self._step_infos(~skip if any_skip else None, state, fo, bo, codes)
            if any_skip:
                self._add_reset(infos, skip, ep_seeds, values)
        np.copyto(self._obs, obs)
        return obs, rewards, terminated, truncated, infos

    def _same_step_reset(self, done, obs, state, fo, bo, codes) -> dict:
        """``SAME_STEP``: reset the envs ``done`` within this step, their last observation and step
        info in ``infos["final_obs"]`` and ``infos["final_info"]`` (arrays and a dict of arrays, masked
        by ``done``, as ``SyncVectorEnv`` gives them)."""
        n = self.num_envs
        if not done.any():
            return self._step_infos(None, state, fo, bo, codes)
        ids = np.flatnonzero(done)
        final_info = self._step_infos(done, state, fo, bo, codes, every=done)
        final_obs = np.zeros((n, 6))
        final_obs[ids] = obs[ids]
        ep_seeds, values = np.zeros(n, dtype=np.int64), np.zeros((n, len(self._names)))
        self._reset_ids(ids, np.full(ids.size, -1, dtype=np.int64), None, obs, ep_seeds, values)
        after = state.copy()
        after[ids] = self._X[ids]
        t = fo[F_T].copy()
        t[ids] = 0.0
        infos = self._step_infos(~done, after, fo, bo, codes, t=t)
        self._add_reset(infos, done, ep_seeds, values)
        infos["final_obs"], infos["_final_obs"] = final_obs, done
        infos["final_info"], infos["_final_info"] = final_info, done
        return infos

    # ---- internals ----
    def _reset_mask(self, mask) -> np.ndarray:
        n = self.num_envs
        if mask is None:
            return np.ones(n, dtype=bool)
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (n,):
            raise ValueError(f"reset options['reset_mask'] must be a boolean numpy array of shape ({n},), got {mask!r}")
        if not mask.any():
            raise ValueError("reset options['reset_mask'] must hold at least one True")
        return mask.copy()

    def _run(self, mode, a, obs, state, fo, bo, codes, ep_seeds, values) -> None:
        """:func:`dipc.gym.vector_step.step_envs` over every env, without the GIL, on
        ``NUMBA_NUM_THREADS`` threads (the caller and the pool's workers, at least
        :data:`ENVS_PER_THREAD` envs each): one call per thread, the calls claiming ranges of envs
        from one counter (about :data:`CHUNKS_PER_THREAD` per thread, at most :data:`ENVS_PER_CHUNK`
        envs each) until none is left, so a thread the machine holds up does fewer; waiting
        threads block (no spinning)."""
        n = self.num_envs
        # numba.config, not numba.get_num_threads(): that would start numba's OpenMP threading layer,
        # which sets the OpenMP thread count a torch in the same process shares (docs/learning.md)
        threads = 1 if numba.config.DISABLE_JIT else max(1, min(numba.config.NUMBA_NUM_THREADS, n // ENVS_PER_THREAD))
        chunk = max(1, min(ENVS_PER_CHUNK, n // (threads * CHUNKS_PER_THREAD)))
        args = (np.array([0, n], dtype=np.int64), chunk, mode, a, self._G, self._X, self._U, self._K, self._MEM,
                self._BUF, self._SSEED, self._P, self._F, self._RP, self._D, self._DLEN, self._static,
                self.config.weight_tuple, self._high, self._rs, obs, state, fo, bo, codes, ep_seeds, values)  # fmt: skip
        if threads == 1:
            step_envs(*args)
            return
        if self._pool is None or self._pool_size != threads:
            if self._pool is not None:
                self._pool.shutdown()
            # the caller is one of the step's threads: the pool has the others
            self._pool = ThreadPoolExecutor(threads - 1, thread_name_prefix="dipc-vector")
            self._pool_size = threads
        jobs = [self._pool.submit(step_envs, *args) for _ in range(threads - 1)]
        step_envs(*args)
        for job in jobs:
            job.result()

    def _reset_ids(self, ids: np.ndarray, seeds: np.ndarray, states, obs, ep_seeds, values) -> None:
        """Draw and start the episodes of envs ``ids`` (``seeds`` their reset seeds, ``-1`` for none;
        ``states`` given starts or ``None``): their observations into ``obs``, their episode seeds and
        drawn values into ``ep_seeds`` and ``values``.  Compiled draws unless a start is given or the
        disturbance is a name (then :func:`dipc.gym.config.draw_episode` per env)."""
        cfg = self.config
        if states is None and self._compiled_draws:
            reset_envs(ids, seeds, self._G, self._X, self._U, self._K, self._MEM, self._BUF, self._SSEED, self._P,
                       self._F, self._RP, cfg.dt, self._static[5], self._rs, obs, ep_seeds, values)  # fmt: skip
            return
        X0 = np.empty((ids.size, 6))
        for j, i in enumerate(ids):
            ep = draw_episode(
                cfg, self._rngs[i], None if seeds[j] < 0 else int(seeds[j]), None if states is None else states[i]
            )
            X0[j] = ep.x
            ep_seeds[i] = ep.seed
            self._episode_arrays(i, ep)
            for c, name in enumerate(self._names):
                values[i, c] = ep.values[name]
        start_envs(ids, X0, ep_seeds[ids].astype(np.uint64), self._X, self._U, self._K, self._MEM, self._BUF,
                   self._SSEED, self._RP, cfg.dt, self._static[5], obs)  # fmt: skip

    def _episode_arrays(self, i: int, ep) -> None:
        """Env ``i``'s rows of the plant, the realism and the disturbance for the episode ``ep``."""
        self._P[i] = ep.params.as_array()
        self._F[i] = ep.params.friction()
        self._RP[i] = self._rp0 if ep.realism is self.config.realism else self._packed(ep.realism)
        if self.config.disturbance[0] == "name":
            d = ep.disturbance[: self._D.shape[1]]
            self._D[i, : d.size] = d
            self._DLEN[i] = d.size

    def _step_infos(self, stepped, state, fo, bo, codes, every=None, t=None) -> dict:
        """The infos of a step: ``t`` and ``state`` masked by ``every`` (default all envs), the step
        keys by ``stepped`` (``None``: all envs)."""
        n = self.num_envs
        every = np.ones(n, dtype=bool) if every is None else every
        stepped = every if stepped is None else stepped
        infos: dict[str, Any] = {"t": fo[F_T] if t is None else t, "_t": every, "state": state, "_state": every}
        for key, row in (("force", F_FORCE), ("disturbance", F_DISTURBANCE), ("applied_force", F_APPLIED)):
            infos[key], infos[f"_{key}"] = fo[row], stepped
        infos["status"], infos["_status"] = _strings(_LABEL_ROWS, _LABELS.dtype, codes), stepped
        infos["reason"], infos["_reason"] = _strings(_REASON_ROWS, _REASONS.dtype, codes), stepped
        terms: dict[str, Any] = {}
        for j, name in enumerate(_TERMS):
            terms[name], terms[f"_{name}"] = fo[F_TERMS + j], stepped
        infos["reward_terms"], infos["_reward_terms"] = terms, stepped
        infos["is_success"], infos["_is_success"] = bo[B_SUCCESS], stepped
        return infos

    def _add_reset(self, infos: dict, mask, ep_seeds, values) -> None:
        """The reset keys of the envs ``mask``: their episode seeds and drawn values."""
        infos["seed"], infos["_seed"] = ep_seeds, mask
        rand: dict[str, Any] = {}
        for c, name in enumerate(self._names):
            rand[name], rand[f"_{name}"] = values[:, c].copy(), mask
        infos["randomization"], infos["_randomization"] = rand, mask

    def close_extras(self, **kwargs: Any) -> None:
        """Stop the step's threads (no windows, no processes to release)."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


def _strings(rows, dtype, codes) -> np.ndarray:
    """``table[codes]`` of the string table whose code points are ``rows`` (``dtype`` its dtype)."""
    return np.take(rows, codes, axis=0).view(dtype).reshape(-1)


def check_actions(actions, num_envs: int) -> np.ndarray:
    """The actions of ``num_envs`` envs as a float64 array of shape ``(num_envs,)``; ``ValueError``
    naming ``actions`` on a wrong shape, a non-real dtype or a non-finite entry."""
    a = np.asarray(actions)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"actions must be real numbers (a float or integer dtype), got dtype {a.dtype}")
    if a.shape not in ((num_envs, 1), (num_envs,)):
        raise ValueError(f"actions must have shape ({num_envs}, 1) or ({num_envs},), got {a.shape}")
    a = np.ascontiguousarray(a.reshape(num_envs), dtype=np.float64)
    if not np.isfinite(a).all():
        i = int(np.flatnonzero(~np.isfinite(a))[0])
        raise ValueError(f"actions must be finite, got {a[i]!r} for env {i}")
    return a
