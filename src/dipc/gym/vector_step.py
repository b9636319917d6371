"""The compiled step of :class:`dipc.gym.DIPCVectorEnv`: one control period of every env, the
autoresets included, without the GIL (the vector env calls :func:`step_envs` once on each of its
threads; the calls share the envs by claiming ranges of them from one counter).

Each env's period is :func:`dipc.sim.loop.advance` and :meth:`dipc.sim.loop.RealismLoop.measure` written
with the same kernels in the same order (:func:`dipc.kernels.rk4_stages3`,
:func:`dipc.kernels.actuator_at`, :func:`dipc.kernels.sense`, :func:`dipc.kernels.sensor_noise`,
:func:`dipc.kernels.delay_slots`, the periodic :func:`dipc.kernels.flush_tiny`), then the task's
failure check, reward and observation of :mod:`dipc.gym.rules`; so each env gives the single
env's numbers bit for bit (tested).  Two paths compute that period:

* **Lanes** (:func:`_lanes_period`): the envs with an ideal actuator and no friction (the nominal
  plant; a sensor effect is fine, it acts after the period) go through :data:`LANES` lanes in lock
  step, their states in the rows of one workspace array (structure of arrays), each RK4 substep a
  loop over the lanes that LLVM vectorises: the stage sines and cosines come from the branch-free
  polynomial shifts of :func:`dipc.kernels.rk4_stages`, and a lane whose stage offsets reach
  ``SHIFT_POLY_MAX`` is redone with libm, which is what :func:`dipc.kernels.rk4_step3` computes (as
  the batch engine's lanes, :mod:`dipc.engine.lanes`), in a loop entered only when a lane needs it.
  The workspace has a constant shape, allocated in the call, so LLVM knows its rows apart.
* **One env at a time** (:func:`_step_one`): an env with a lagging actuator or friction, whose
  branches do not vectorise.

An env whose episode ended is reset in the same call (``mode`` 1): its start, seed and randomisation
drawn from its own generator by :mod:`dipc.gym.vector_draws`.  Every output is written here, for every
env of the range, into arrays the caller allocated: the observations, the true states, the step's
numbers by rows of ``FO`` (:data:`F_REWARD`, ...), its flags by rows of ``BO`` (:data:`B_TERMINATED`,
...), the failure codes and the reset envs' seeds and drawn values; the caller checks every input
(the actions finite, the shapes) before the call.

The functions are cached by :func:`dipc.engine.cache.jit` in a directory of their own, keyed by
this file, :mod:`dipc.gym.rules` and :mod:`dipc.gym.vector_draws` (which numba inlines) on top of
the engine's own key.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numba
import numpy as np
from numba import types
from numba.core.extending import intrinsic

from .. import kernels
from ..engine.cache import jit, law_cache_dir
from ..engine.lanes import lane_params, lane_state, lanes_trig
from . import rules
from .vector_draws import draw_episode_row

__all__ = [
    "SOURCE_KEY",
    "LANES",
    "F_REWARD",
    "F_T",
    "F_FORCE",
    "F_DISTURBANCE",
    "F_APPLIED",
    "F_TERMS",
    "F_ROWS",
    "B_TERMINATED",
    "B_TRUNCATED",
    "B_SUCCESS",
    "B_ROWS",
    "MODE_STEP",
    "MODE_RESET",
    "MODE_STARTED",
    "step_envs",
    "reset_envs",
    "start_envs",
]

_HERE = Path(__file__).resolve().parent
#: 16 hex digits of SHA-256 over this file, ``rules.py`` and ``vector_draws.py``: the cache directory's name.
SOURCE_KEY = hashlib.sha256(
    b"".join((_HERE / f).read_bytes() for f in ("vector_step.py", "rules.py", "vector_draws.py"))
).hexdigest()[:16]

#: Envs advanced together in the lanes' workspace (a multiple of the SIMD width).
LANES = 64
#: Rows of the step's float outputs ``FO`` (``FO[row, env]``): the reward, the time after the step,
#: the commanded force, the disturbance, the applied force, then the four reward terms.
F_REWARD, F_T, F_FORCE, F_DISTURBANCE, F_APPLIED, F_TERMS = 0, 1, 2, 3, 4, 5
F_ROWS = F_TERMS + 4
#: Rows of the step's flags ``BO``: terminated, truncated, is_success.
B_TERMINATED, B_TRUNCATED, B_SUCCESS = 0, 1, 2
B_ROWS = 3
#: ``mode[i]`` of :func:`step_envs`: step env ``i``; reset it here (its draws compiled); it was reset
#: by the caller (its observation and seed written already): only its step outputs are set.
MODE_STEP, MODE_RESET, MODE_STARTED = 0, 1, 2

# rows of the lanes' workspace WS[row, lane]
_WX = 0  # state (6)
_WXO = 6  # state at the start of the substep (6)
_WS = 12  # sin phi1, cos phi1, sin phi2, cos phi2 at the state (4)
_WUA = 16  # the force on the cart
_WM = 17  # largest stage offset of the substep (kernels.rk4_stages)
_WA = 18  # the clipped action
_WF = 19  # the commanded force
_WD = 20  # the disturbance
_WP = 21  # plant parameters (10)
_WROWS = _WP + 10


@intrinsic
def _claim(typingctx, work, chunk):
    """``work[0]``'s value before adding ``chunk`` to it, atomically (threads share the counter)."""
    if not (isinstance(work, types.Array) and work.dtype == types.int64 and isinstance(chunk, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        step = context.cast(builder, args[1], sig.args[1], types.int64)
        return builder.atomic_rmw("add", ary.data, step, "seq_cst")

    return types.int64(work, chunk), codegen


if numba.config.DISABLE_JIT:  # numba's switch to plain Python: the counter in Python (one thread steps)

    def _claim(work, chunk):
        lo = int(work[0])
        work[0] = lo + chunk
        return lo


with law_cache_dir(f"gym-vector-{SOURCE_KEY}"):

    @jit(inline="always")
    def _measure(k, x, dt, rp, sseed, mem, buf):
        """:meth:`dipc.sim.loop.RealismLoop.observe` of env ``x`` at sample ``k``: its memory ``mem``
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
        """:func:`dipc.sim.loop.advance` of one env (``F``: its 6 friction coefficients, all 0 for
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
    def _is_lane(F, rp):
        """True for an env the lanes step: an ideal actuator and no friction."""
        fric = F[0] != 0.0 or F[1] != 0.0 or F[2] != 0.0 or F[3] != 0.0 or F[4] != 0.0 or F[5] != 0.0
        return rp[kernels.RL_ACT] == 0.0 and not fric

    @jit(inline="always")
    def _command(i, actions, K, D, DLEN, max_force):
        """Env ``i``'s clipped action, force and disturbance of this period."""
        a = min(max(actions[i], -1.0), 1.0)
        k = K[i]
        d = D[i, k] if k < DLEN[i] else 0.0
        return a, a * max_force, d

    @jit(inline="always")
    def _finish(i, x, k, a, force, d, applied, rp, SSEED, MEM, BUF, cfg, W, HIGH, OBS, STATE, FO, BO, CODES):
        """The outputs of env ``i`` after its period, at sample ``k`` in the true state ``x``."""
        dt, _, _, track, fall, task, max_steps = cfg
        code = kernels.failure_code(x, track, fall)
        term = code != 0
        t = rules.reward_terms(x, a, term, task, W, track, HIGH)
        y = x
        if rp[kernels.RL_SENSE] != 0.0:
            y = _measure(k, x, dt, rp, SSEED[i], MEM[i], BUF[i])
        o = rules.observed(y, task)
        for j in range(6):
            OBS[i, j] = o[j]
            STATE[i, j] = x[j]
        FO[F_REWARD, i] = t[0] + t[1] + t[2] + t[3]
        FO[F_T, i] = k * dt
        FO[F_FORCE, i] = force
        FO[F_DISTURBANCE, i] = d
        FO[F_APPLIED, i] = applied
        for j in range(4):
            FO[F_TERMS + j, i] = t[j]
        BO[B_TERMINATED, i] = term
        BO[B_TRUNCATED, i] = k >= max_steps
        BO[B_SUCCESS, i] = rules.success(x)
        CODES[i] = code

    @jit(inline="always")
    def _step_one(i, actions, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, OBS, STATE, FO, BO, CODES):
        """One period of env ``i`` on its own (a lagging actuator or friction)."""
        dt, substeps, max_force = cfg[0], cfg[1], cfg[2]
        h = dt / substeps
        a, force, d = _command(i, actions, K, D, DLEN, max_force)
        k = K[i]
        rp = RP[i]
        u = U[i]
        applied = u + (0.0 + d) if rp[kernels.RL_ACT] != 0.0 else force + d
        x = (X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5])
        # the plant as a tuple: values LLVM may hoist out of the substeps (kernels.params_tuple)
        x, u = _advance(x, force, d, kernels.params_tuple(P[i]), F[i], rp, u, h, substeps, k)
        U[i] = u
        K[i] = k + 1
        for j in range(6):
            X[i, j] = x[j]
        _finish(i, x, k + 1, a, force, d, applied, rp, SSEED, MEM, BUF, cfg, W, HIGH, OBS, STATE, FO, BO, CODES)

    @jit(inline="always")
    def _lanes_period(WS, nl, h, substeps):
        """``substeps`` RK4 steps of lanes ``0 .. nl-1`` with their forces held: per substep the
        sines and cosines (libm), the polynomial RK4 over the lanes (SIMD), and the exact step of
        any lane whose stage offsets reached ``SHIFT_POLY_MAX`` (:func:`dipc.kernels.rk4_step3`'s
        rule, so each lane's state is the single env's)."""
        for _ in range(substeps):
            lanes_trig(WS, nl, _WX, _WS)
            for j in range(nl):
                for c in range(6):
                    WS[_WXO + c, j] = WS[_WX + c, j]
            for j in range(nl):
                r, m = kernels.rk4_stages(
                    lane_state(WS, _WXO, j), WS[_WUA, j], lane_params(WS, _WP, j), h, WS[_WS, j], WS[_WS + 1, j],
                    WS[_WS + 2, j], WS[_WS + 3, j], False,
                )  # fmt: skip
                WS[_WX, j] = r[0]
                WS[_WX + 1, j] = r[1]
                WS[_WX + 2, j] = r[2]
                WS[_WX + 3, j] = r[3]
                WS[_WX + 4, j] = r[4]
                WS[_WX + 5, j] = r[5]
                WS[_WM, j] = m
            # the exact steps are rare: a loop apart, entered only when one is due (LLVM would
            # otherwise if-convert it into the SIMD loop and compute them for every lane)
            redo = 0
            for j in range(nl):
                redo += not (WS[_WM, j] < kernels.SHIFT_POLY_MAX)
            if redo == 0:
                continue
            for j in range(nl):
                if not (WS[_WM, j] < kernels.SHIFT_POLY_MAX):
                    r, _ = kernels.rk4_stages(
                        lane_state(WS, _WXO, j), WS[_WUA, j], lane_params(WS, _WP, j), h, WS[_WS, j],
                        WS[_WS + 1, j], WS[_WS + 2, j], WS[_WS + 3, j], True,
                    )  # fmt: skip
                    for c in range(6):
                        WS[_WX + c, j] = r[c]

    @jit(inline="always")
    def _lanes_block(
        idx, nl, WS, actions, X, K, MEM, BUF, SSEED, P, RP, D, DLEN, cfg, W, HIGH, OBS, STATE, FO, BO, CODES
    ):
        """One period of the envs ``idx[:nl]`` (ideal actuators, no friction) through the lanes."""
        dt, substeps, max_force = cfg[0], cfg[1], cfg[2]
        for j in range(nl):
            i = idx[j]
            a, force, d = _command(i, actions, K, D, DLEN, max_force)
            WS[_WA, j] = a
            WS[_WF, j] = force
            WS[_WD, j] = d
            WS[_WUA, j] = force + d
            for c in range(6):
                WS[_WX + c, j] = X[i, c]
            for c in range(10):
                WS[_WP + c, j] = P[i, c]
        _lanes_period(WS, nl, dt / substeps, substeps)
        for j in range(nl):
            i = idx[j]
            k = K[i]
            x = lane_state(WS, _WX, j)
            if kernels.flush_due(k):
                x = kernels.flush_tiny(x)
            for c in range(6):
                X[i, c] = x[c]
            K[i] = k + 1
            _finish(
                i, x, k + 1, WS[_WA, j], WS[_WF, j], WS[_WD, j], WS[_WUA, j], RP[i], SSEED, MEM, BUF, cfg, W, HIGH,
                OBS, STATE, FO, BO, CODES,
            )  # fmt: skip

    @jit(inline="always")
    def _start(i, x, seed, X, U, K, MEM, BUF, SSEED, RP, dt, task, OBS):
        """Start env ``i`` at ``x`` with the episode seed ``seed``: its state, actuator, sensor memory
        and first measurement (sample 0); its observation into ``OBS``."""
        for c in range(6):
            X[i, c] = x[c]
        U[i] = 0.0
        K[i] = 0
        m = kernels.sense_init(x)
        for c in range(6):
            MEM[i, c] = m[c]
        SSEED[i] = kernels.sensor_seed(np.uint64(seed))
        y = (x[0], x[1], x[2], x[3], x[4], x[5])
        if RP[i, kernels.RL_SENSE] != 0.0:
            y = _measure(0, x, dt, RP[i], SSEED[i], MEM[i], BUF[i])
        o = rules.observed(y, task)
        for c in range(6):
            OBS[i, c] = o[c]

    @jit(inline="always")
    def _reset_one(i, seed, G, X, U, K, MEM, BUF, SSEED, P, F, RP, dt, task, RS, OBS, SEEDS, VALS):
        """Draw env ``i``'s episode from its generator ``G[i]`` (:func:`draw_episode_row`; ``seed < 0``:
        drawn) and start it; its observation, seed and drawn values into ``OBS``, ``SEEDS``, ``VALS``."""
        start, spec, flags, base, rp_base, h = RS
        x, s = draw_episode_row(G[i], seed, start, spec, flags, base, rp_base, h, P[i], F[i], RP[i], VALS[i])
        _start(i, x, s, X, U, K, MEM, BUF, SSEED, RP, dt, task, OBS)
        SEEDS[i] = s

    @jit(inline="always")
    def _no_step(i, X, STATE, FO, BO, CODES):
        """The step outputs of env ``i``, reset instead of stepped: its state at ``t = 0``, the rest 0."""
        for c in range(6):
            STATE[i, c] = X[i, c]
        for r in range(F_ROWS):
            FO[r, i] = 0.0
        for r in range(B_ROWS):
            BO[r, i] = False
        CODES[i] = 0

    @jit(inline="always")
    def _step_range(lo, hi, WS, idx, mode, actions, G, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, RS,
                    OBS, STATE, FO, BO, CODES, SEEDS, VALS):  # fmt: skip
        """Envs ``lo <= i < hi`` of :func:`step_envs`."""
        dt, task = cfg[0], cfg[5]
        nl = 0
        for i in range(lo, hi):
            m = mode[i]
            if m == MODE_STEP:
                if _is_lane(F[i], RP[i]):
                    idx[nl] = i
                    nl += 1
                    if nl == LANES:
                        _lanes_block(
                            idx, nl, WS, actions, X, K, MEM, BUF, SSEED, P, RP, D, DLEN, cfg, W, HIGH, OBS, STATE,
                            FO, BO, CODES,
                        )  # fmt: skip
                        nl = 0
                else:
                    _step_one(
                        i, actions, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, OBS, STATE, FO, BO,
                        CODES,
                    )  # fmt: skip
                continue
            if m == MODE_RESET:
                _reset_one(i, -1, G, X, U, K, MEM, BUF, SSEED, P, F, RP, dt, task, RS, OBS, SEEDS, VALS)
            _no_step(i, X, STATE, FO, BO, CODES)
        if nl > 0:
            _lanes_block(
                idx, nl, WS, actions, X, K, MEM, BUF, SSEED, P, RP, D, DLEN, cfg, W, HIGH, OBS, STATE, FO, BO, CODES
            )

    @jit(nogil=True)
    def step_envs(
        work, chunk, mode, actions, G, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, RS, OBS, STATE,
        FO, BO, CODES, SEEDS, VALS,
    ):  # fmt: skip
        """One period of every env ``i`` by its ``mode[i]`` (:data:`MODE_STEP`: stepped,
        :data:`MODE_RESET`: reset here, :data:`MODE_STARTED`: reset by the caller), without the GIL.

        The envs are taken in ranges of ``chunk`` from the counter ``work`` (int64 ``[next, end]``):
        each call claims the next range (an atomic add) until none is left, so calls running on
        several threads at once share the envs, a thread the machine holds up doing fewer.

        ``actions`` (N,): finite; ``G`` (N, G_LEN) the envs' generators
        (:func:`dipc.gym.vector_draws.generator_row`); ``X`` (N, 6) the true states, ``U`` the
        actuators' forces, ``K`` the periods done, ``MEM`` (N, 6) / ``BUF`` (N, d + 1, 6) / ``SSEED``
        the sensors, ``P`` (N, 10) / ``F`` (N, 6) the plants, ``RP`` (N, RL_LEN) the realisms, ``D``
        (N, L) / ``DLEN`` the disturbances, all updated in place; ``cfg = (dt, substeps, max_force,
        track, fall_angle, task, max_steps)``; ``W`` the reward weights, ``HIGH`` the box's bounds;
        ``RS`` the reset's settings (:class:`dipc.gym.vector_draws.ResetSpec`'s arrays and ``h``).
        Outputs: ``OBS`` and ``STATE`` (N, 6), ``FO`` (F_ROWS, N), ``BO`` (B_ROWS, N), ``CODES`` (N,)
        the failure codes, and for the envs reset here ``SEEDS`` (N,) and ``VALS`` (N, values).
        Returns the number of envs this call did.
        """
        WS = np.empty((_WROWS, LANES))
        idx = np.empty(LANES, dtype=np.int64)
        end = work[1]
        done = 0
        while True:
            lo = _claim(work, chunk)
            if lo >= end:
                return done
            hi = min(lo + chunk, end)
            _step_range(
                lo, hi, WS, idx, mode, actions, G, X, U, K, MEM, BUF, SSEED, P, F, RP, D, DLEN, cfg, W, HIGH, RS, OBS,
                STATE, FO, BO, CODES, SEEDS, VALS,
            )  # fmt: skip
            done += hi - lo

    @jit(nogil=True)
    def reset_envs(ids, seeds, G, X, U, K, MEM, BUF, SSEED, P, F, RP, dt, task, RS, OBS, SEEDS, VALS):
        """Draw and start the episodes of envs ``ids`` (``seeds[j]`` for env ``ids[j]``, ``< 0``: drawn
        from its generator), as :func:`step_envs` resets an env; their observations, seeds and drawn
        values into ``OBS``, ``SEEDS``, ``VALS``."""
        for j in range(ids.shape[0]):
            _reset_one(ids[j], seeds[j], G, X, U, K, MEM, BUF, SSEED, P, F, RP, dt, task, RS, OBS, SEEDS, VALS)

    @jit()
    def start_envs(ids, X0, seeds, X, U, K, MEM, BUF, SSEED, RP, dt, task, OBS):
        """Start env ``ids[j]`` at ``X0[j]`` with the episode seed ``seeds[j]`` (drawn in Python,
        :func:`dipc.gym.config.draw_episode`); its observation into ``OBS``."""
        for j in range(ids.shape[0]):
            _start(ids[j], X0[j], seeds[j], X, U, K, MEM, BUF, SSEED, RP, dt, task, OBS)
