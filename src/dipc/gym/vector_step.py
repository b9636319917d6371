"""The compiled step of :class:`dipc.gym.DIPCVectorEnv`: one control period of a range of envs in one
call, without the GIL (the vector env runs one range on each of its threads, over the cores).

Each env's period is :func:`dipc.loop.advance` and :meth:`dipc.loop.RealismLoop.measure` written
with the same kernels in the same order (:func:`dipc.kernels.rk4_step3`,
:func:`dipc.kernels.actuator_at`, :func:`dipc.kernels.sense`, :func:`dipc.kernels.sensor_noise`,
:func:`dipc.kernels.delay_slots`, the periodic :func:`dipc.kernels.flush_tiny`), then the task's
failure check, reward and observation of :mod:`dipc.gym.rules`; so each env gives the single
env's numbers bit for bit (tested).  Arrays hold one row per env; the caller checks every input
(the actions finite, the shapes) before the call.

The functions are cached by :func:`dipc.engine.cache.jit` in a directory of their own, keyed by
this file and :mod:`dipc.gym.rules` (which numba inlines) on top of the engine's own key.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

from .. import kernels
from ..engine.cache import jit, law_cache_dir
from . import rules

__all__ = ["SOURCE_KEY", "step_envs", "reset_envs"]

_HERE = Path(__file__).resolve().parent
#: 16 hex digits of SHA-256 over this file and ``rules.py``: the cache directory's name.
SOURCE_KEY = hashlib.sha256(b"".join((_HERE / f).read_bytes() for f in ("vector_step.py", "rules.py"))).hexdigest()[:16]

with law_cache_dir(f"gym-vector-{SOURCE_KEY}"):

    @jit(inline="always")
    def _measure(k, x, dt, rp, sseed, mem, buf):
        """:meth:`dipc.loop.RealismLoop.observe` of env ``x`` at sample ``k``: its memory ``mem``
        (a row) and delay ring ``buf`` (rows of 6) updated in place; returns what it sees."""
        s1, c1, s2, c2 = math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4])
        n = kernels.sensor_noise(sseed, k, rp)
        m = (mem[0], mem[1], mem[2], mem[3], mem[4], mem[5])
        # qp = rp: quantize(v, q) returns v itself where q = 0, as the loop's qp = None does
        y, _, m = kernels.sense(x, k, dt, rp, rp, n, m, s1, c1, s2, c2)
        for j in range(6):
            mem[j] = m[j]
        w, r = kernels.delay_slots(k, np.int64(rp[kernels.RL_DELAY]))
        for j in range(6):
            buf[w, j] = y[j]
        return buf[r, 0], buf[r, 1], buf[r, 2], buf[r, 3], buf[r, 4], buf[r, 5]

    @jit(inline="always")
    def _advance(x, ucmd, dk, P, F, rp, u_state, h, substeps, k):
        """:func:`dipc.loop.advance` of one env (``F``: its 6 friction coefficients, all 0 for
        none, where the loop passes ``None``); returns the state and the actuator's force."""
        act = rp[kernels.RL_ACT] != 0.0
        fric = F[0] != 0.0 or F[1] != 0.0 or F[2] != 0.0 or F[3] != 0.0 or F[4] != 0.0 or F[5] != 0.0
        Ft = (F[0], F[1], F[2], F[3], F[4], F[5])
        dist = 0.0 + dk
        ua = ucmd + dk
        u1 = u2 = u4 = ua
        for _ in range(substeps):
            if act:
                u1 = u_state
                u2 = kernels.actuator_at(u1, ucmd, 0.5 * h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EH])
                u4 = kernels.actuator_at(u1, ucmd, h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EF])
                u_state = u4
                u1, u2, u4 = u1 + dist, u2 + dist, u4 + dist
            if fric:
                x = kernels.rk4_step3(x, u1, u2, u4, P, Ft, h)
            else:
                x = kernels.rk4_step3(x, u1, u2, u4, P, None, h)
        if kernels.flush_due(k):
            x = kernels.flush_tiny(x)
        return x, u_state

    @jit(inline="always")
    def _step_one(i, actions, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, out, codes, succ):
        """One period of env ``i`` (:func:`step_envs`)."""
        dt, substeps, max_force, track, fall, task, max_steps = cfg
        h = dt / substeps
        a = min(max(actions[i], -1.0), 1.0)
        force = a * max_force
        k = K[i]
        d = D[i, k] if k < DLEN[i] else 0.0
        rp = RP[i]
        u = U[i]
        applied = u + (0.0 + d) if rp[kernels.RL_ACT] != 0.0 else force + d
        x = (X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5])
        # the plant as a tuple: values LLVM may hoist out of the substeps (kernels.params_tuple)
        x, u = _advance(x, force, d, kernels.params_tuple(P[i]), F[i], rp, u, h, substeps, k)
        U[i] = u
        k += 1
        K[i] = k
        for j in range(6):
            X[i, j] = x[j]
        code = kernels.failure_code(x, track, fall)
        term = code != 0
        t = rules.reward_terms(x, a, term, task, W, track, HIGH)
        y = x
        if rp[kernels.RL_SENSE] != 0.0:
            y = _measure(k, x, dt, rp, SSEED[i], MEM[i], BUF[i])
        o = rules.observed(y, task)
        for j in range(6):
            out[i, j] = o[j]
        out[i, 6] = t[0] + t[1] + t[2] + t[3]
        out[i, 7] = 1.0 if term else 0.0
        out[i, 8] = 1.0 if k >= max_steps else 0.0
        for j in range(4):
            out[i, 9 + j] = t[j]
        out[i, 13] = force
        out[i, 14] = d
        out[i, 15] = applied
        codes[i] = code
        succ[i] = rules.success(x)

    @jit(nogil=True)
    def step_envs(lo, hi, skip, actions, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, out, codes, succ):
        """One period of every env ``lo <= i < hi`` with ``not skip[i]`` (without the GIL: the vector
        env runs a range of envs on each of its threads).

        ``actions`` (N,): finite; ``X`` (N, 6) the true states, ``U`` the actuators' forces, ``K``
        the periods done, ``MEM`` (N, 6) / ``BUF`` (N, d + 1, 6) / ``SSEED`` the sensors, ``P``
        (N, 10) / ``F`` (N, 6) the plants, ``RP`` (N, RL_LEN) the realisms, ``D`` (N, L) / ``DLEN``
        the disturbances, all updated in place; ``cfg = (dt, substeps, max_force, track,
        fall_angle, task, max_steps)``; ``W`` the reward weights, ``HIGH`` the box's bounds.
        ``out`` (N, 16): the observation (0-5), reward, terminated, truncated, the four terms
        (9-12), force, disturbance, applied force; ``codes`` the failure codes, ``succ`` success.
        """
        for i in range(lo, hi):
            if not skip[i]:
                _step_one(i, actions, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, out, codes, succ)

    @jit()
    def reset_envs(ids, X0, seeds, X, U, K, MEM, BUF, SSEED, RP, dt, task, out):
        """Start env ``ids[j]`` at ``X0[j]`` with the episode seed ``seeds[j]`` (uint64): its state,
        actuator, sensor memory and first measurement (sample 0); its observation into ``out``."""
        for j in range(ids.shape[0]):
            i = ids[j]
            x = (X0[j, 0], X0[j, 1], X0[j, 2], X0[j, 3], X0[j, 4], X0[j, 5])
            for c in range(6):
                X[i, c] = x[c]
            U[i] = 0.0
            K[i] = 0
            m = kernels.sense_init(x)
            for c in range(6):
                MEM[i, c] = m[c]
            SSEED[i] = kernels.sensor_seed(seeds[j])
            y = x
            if RP[i, kernels.RL_SENSE] != 0.0:
                y = _measure(0, x, dt, RP[i], SSEED[i], MEM[i], BUF[i])
            o = rules.observed(y, task)
            for c in range(6):
                out[i, c] = o[c]
