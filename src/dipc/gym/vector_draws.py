"""The draws that start an episode of :class:`dipc.gym.DIPCVectorEnv`, compiled: the start, the episode's
seed and the domain randomisation, from each env's own ``numpy.random.Generator``.

Each env keeps the ``Generator`` that :func:`gymnasium.utils.seeding.np_random` made for it (the one a
single :class:`dipc.gym.DIPCEnv` has); the compiled code draws from it through its bit generator's C
functions (``Generator.bit_generator.ctypes``: the state's address and ``next_uint64``,
``next_uint32``, ``next_double``), with numpy's own algorithms for ``uniform``, ``normal`` (the
ziggurat, with numpy's tables as numba ships them) and ``integers`` (Lemire's bounded draw) written
out here.  So a compiled reset draws, in the same order, the numbers :func:`dipc.gym.config.draw_episode`
draws in Python, and leaves each generator in the state the Python draws would (tested bit for bit
against ``draw_episode`` and ``Randomization.draw``).  The Python draws stay for what cannot be
compiled: a start given by ``reset(options={"state": ...})`` and a named disturbance (made per episode by
:func:`dipc.disturbances.make_disturbance`).

A reset's settings are packed once per env by :func:`reset_spec` (:class:`ResetSpec`): the start's
centre and half-widths, one row per randomised quantity (:data:`SPEC_LEN` numbers: its kind, the
distribution's two numbers and the clip bounds), the plant's fields and the realism's packed row.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import numpy as np
from llvmlite import ir
from numba import types
from numba.core.extending import intrinsic, register_jitable
from numba.np.random._constants import fi_double, ki_double, wi_double, ziggurat_nor_inv_r, ziggurat_nor_r

from .. import kernels
from ..params import FIELD_NAMES, P_RIGID

__all__ = [
    "G_STATE",
    "G_LEN",
    "SPEC_LEN",
    "KIND_NONE",
    "KIND_UNIFORM",
    "KIND_NORMAL",
    "SEED_HIGH",
    "generator_row",
    "ResetSpec",
    "reset_spec",
    "uniform",
    "standard_normal",
    "integers",
    "draw_episode_row",
]

#: Columns of a generator's row (:func:`generator_row`): the state's address, then the addresses of
#: ``next_uint64``, ``next_uint32`` and ``next_double``.
G_STATE, G_U64, G_U32, G_DOUBLE = 0, 1, 2, 3
G_LEN = 4
#: Kinds of a randomised quantity (column 0 of its spec row).
KIND_NONE, KIND_UNIFORM, KIND_NORMAL = 0.0, 1.0, 2.0
#: Numbers in a spec row: kind, the distribution's two (low, high or mean, std), the clip bounds.
SPEC_LEN = 5
#: ``integers(SEED_HIGH)`` draws an episode's seed when ``reset`` got none (:func:`dipc.gym.config.draw_start`).
SEED_HIGH = 2**31 - 1
#: Rows of the spec after the plant's fields: the lag and the noise.
_S_TAU = len(FIELD_NAMES)
_S_NOISE = _S_TAU + 1
_S_ROWS = _S_NOISE + 1

_M32 = np.uint64(0xFFFFFFFF)
_ONE = np.uint64(1)
_FF = np.uint64(0xFF)
_M52 = np.uint64(0x000FFFFFFFFFFFFF)


def _fn_address(fn) -> int:
    return ctypes.cast(fn, ctypes.c_void_p).value


def generator_row(rng: np.random.Generator) -> tuple[int, int, int, int]:
    """The row of ``rng`` the compiled draws take (the ``G_*`` columns): the addresses of its bit
    generator's state and C functions.  The caller keeps ``rng`` alive while the row is used."""
    c = rng.bit_generator.ctypes
    return (c.state_address, _fn_address(c.next_uint64), _fn_address(c.next_uint32), _fn_address(c.next_double))


def _next_binding(ll_return):
    @intrinsic
    def call(typingctx, fn, state):
        if not (isinstance(fn, types.Integer) and isinstance(state, types.Integer)):
            return None
        ret = {64: types.uint64, 32: types.uint32}.get(getattr(ll_return, "width", None), types.float64)

        def codegen(context, builder, sig, args):
            word = context.get_value_type(types.uintp)
            fnty = ir.FunctionType(ll_return, (word,))
            f = builder.inttoptr(args[0], fnty.as_pointer())
            return builder.call(f, (args[1],))

        return ret(fn, state), codegen

    return call


_call_u64 = _next_binding(ir.IntType(64))
_call_u32 = _next_binding(ir.IntType(32))
_call_double = _next_binding(ir.DoubleType())


@register_jitable
def next_uint64(g):
    return _call_u64(g[G_U64], g[G_STATE])


@register_jitable
def next_uint32(g):
    return _call_u32(g[G_U32], g[G_STATE])


@register_jitable
def next_double(g):
    return _call_double(g[G_DOUBLE], g[G_STATE])


@register_jitable
def uniform(g, low, high):
    """``Generator.uniform(low, high)``: ``low + (high - low) * next_double``."""
    rng = high - low
    return low + rng * next_double(g)


@register_jitable
def standard_normal(g):
    """``Generator.standard_normal()``: numpy's ziggurat (``random_standard_normal``)."""
    while True:
        r = next_uint64(g)
        idx = np.int64(r & _FF)
        r = r >> np.uint64(8)
        sign = r & _ONE
        rabs = (r >> _ONE) & _M52
        x = rabs * wi_double[idx]
        if sign != 0:
            x = -x
        if rabs < ki_double[idx]:
            return x
        if idx == 0:
            while True:
                xx = -ziggurat_nor_inv_r * math.log1p(-next_double(g))
                yy = -math.log1p(-next_double(g))
                if yy + yy > xx * xx:
                    if ((rabs >> np.uint64(8)) & _ONE) != 0:
                        return -(ziggurat_nor_r + xx)
                    return ziggurat_nor_r + xx
        elif (fi_double[idx - 1] - fi_double[idx]) * next_double(g) + fi_double[idx] < math.exp(-0.5 * x * x):
            return x


@register_jitable
def integers(g, low, high):
    """``Generator.integers(low, high)`` (int64, ``high`` excluded) for ``high - 1 - low < 2**32 - 1``:
    numpy's ``random_bounded_uint64_fill`` of one value (no draw when ``high - 1 == low``; else
    Lemire's rejection on ``next_uint32``)."""
    rng = np.uint64(high - 1 - low)
    if rng == 0:
        return np.int64(low)
    rng_excl = rng + _ONE
    m = np.uint64(next_uint32(g)) * rng_excl
    leftover = m & _M32
    if leftover < rng_excl:
        threshold = (_M32 - rng) % rng_excl
        while leftover < threshold:
            m = np.uint64(next_uint32(g)) * rng_excl
            leftover = m & _M32
    return np.int64(low) + np.int64(m >> np.uint64(32))


@register_jitable
def _sample(g, spec):
    """One draw of a spec row (:class:`dipc.gym.Uniform` or :class:`dipc.gym.Normal`, clipped)."""
    if spec[0] == KIND_UNIFORM:
        return uniform(g, spec[1], spec[2])
    v = spec[1] + spec[2] * standard_normal(g)
    return min(max(v, spec[3]), spec[4])


@register_jitable
def draw_episode_row(g, seed, start, spec, flags, base, rp_base, h, P, F, RP, values):
    """:func:`dipc.gym.config.draw_episode` of one env from its generator row ``g``: returns the start
    and the episode's seed (``seed``, or drawn when ``seed < 0``); with a randomisation, writes the
    env's plant ``P`` (its :data:`P_RIGID` fields), friction ``F``, packed realism ``RP`` and the
    drawn values ``values`` (in the order of :attr:`ResetSpec.names`).

    ``start`` (2, 6): the start's centre and half-widths; ``spec`` (rows, :data:`SPEC_LEN`), ``flags``,
    ``base`` (the plant's fields) and ``rp_base`` (the realism's packed row): :class:`ResetSpec`.
    """
    x = np.empty(6)
    for c in range(6):
        w = start[1, c]
        x[c] = start[0, c] + uniform(g, -w, w)
    s = seed if seed >= 0 else integers(g, 0, SEED_HIGH)
    if flags[0] == 0:  # nothing randomised
        return x, s
    plant = base.copy()
    j = 0
    for f in range(_S_TAU):
        if spec[f, 0] != KIND_NONE:
            plant[f] = _sample(g, spec[f])
            values[j] = plant[f]
            j += 1
    for r in range(2):  # a length drawn without its r_i keeps the plant's ratio r_i / L_i
        if flags[1 + r] != 0:
            plant[5 + r] = base[5 + r] * (plant[3 + r] / base[3 + r])
    for f in range(P_RIGID):
        P[f] = plant[f]
    for f in range(len(F)):
        F[f] = plant[P_RIGID + f]
    for c in range(RP.shape[0]):
        RP[c] = rp_base[c]
    tau = rp_base[kernels.RL_TAU]
    if spec[_S_TAU, 0] != KIND_NONE:
        tau = _sample(g, spec[_S_TAU])
        values[j] = tau
        j += 1
        RP[kernels.RL_TAU] = tau
        RP[kernels.RL_EH] = math.exp(-0.5 * h / tau) if tau > 0.0 else 0.0
        RP[kernels.RL_EF] = math.exp(-h / tau) if tau > 0.0 else 0.0
    noisy = flags[5] != 0
    if spec[_S_NOISE, 0] != KIND_NONE:
        v = _sample(g, spec[_S_NOISE])
        values[j] = v
        j += 1
        noisy = v > 0.0
        for c in range(6):
            RP[kernels.RL_NOISE + c] = 0.0 if flags[3] != 0 and c % 2 == 1 else v
    delayed = flags[6] != 0
    if flags[7] != 0:
        d = integers(g, flags[8], flags[9] + 1)
        values[j] = d
        j += 1
        delayed = d > 0
        RP[kernels.RL_DELAY] = d
    RP[kernels.RL_ACT] = 1.0 if tau > 0.0 or flags[4] != 0 else 0.0
    RP[kernels.RL_SENSE] = 1.0 if delayed or noisy or flags[10] != 0 else 0.0
    return x, s


@dataclass(frozen=True)
class ResetSpec:
    """The settings of :func:`draw_episode_row` for an env config (:func:`reset_spec`).

    ``flags`` (int64): 0 anything randomised, 1-2 ``r1``/``r2`` scaled with their drawn lengths,
    3 differenced velocities, 4 a slew limit, 5 the realism's own noise, 6 its own delay, 7 the delay
    randomised, 8-9 its bounds, 10 another sensor effect (quantisation, differenced velocities).
    """

    start: np.ndarray
    spec: np.ndarray
    flags: np.ndarray
    base: np.ndarray
    rp_base: np.ndarray
    h: float
    names: tuple[str, ...]

    @property
    def randomized(self) -> bool:
        return bool(self.flags[0])


def _spec_row(dist) -> list[float]:
    from .randomization import Normal, Uniform

    if dist is None:
        return [KIND_NONE, 0.0, 0.0, 0.0, 0.0]
    if isinstance(dist, Uniform):
        return [KIND_UNIFORM, float(dist.low), float(dist.high), 0.0, 0.0]
    if isinstance(dist, Normal):
        return [KIND_NORMAL, float(dist.mean), float(dist.std), float(dist.low), float(dist.high)]
    raise TypeError(f"no compiled draw for {dist!r}")  # pragma: no cover - Randomization makes only these


def reset_spec(cfg) -> ResetSpec:
    """The :class:`ResetSpec` of an :class:`dipc.gym.config.EnvConfig`."""
    rnd, realism = cfg.randomization, cfg.realism
    widths = np.full(6, cfg.init_noise) if rnd.start is None else np.array(rnd.start, dtype=np.float64)
    start = np.stack([np.asarray(cfg.initial_state, dtype=np.float64), widths])
    spec = np.array(
        [_spec_row(rnd.plant.get(name)) for name in FIELD_NAMES] + [_spec_row(rnd.tau_u), _spec_row(rnd.noise_std)]
    )
    names = [name for name in FIELD_NAMES if name in rnd.plant]
    names += [name for name in ("tau_u", "noise_std") if getattr(rnd, name) is not None]
    if rnd.delay is not None:
        names.append("delay_periods")
    lo, hi = rnd.delay if rnd.delay is not None else (0, 0)
    flags = np.array(
        [
            not rnd.is_empty,
            "L1" in rnd.plant and "r1" not in rnd.plant,
            "L2" in rnd.plant and "r2" not in rnd.plant,
            realism.velocity == "diff",
            realism.du_max is not None,
            any(s > 0.0 for s in realism.noise_std),
            realism.delay > 0.0,
            rnd.delay is not None,
            lo,
            hi,
            realism.quant_x0 is not None or realism.quant_phi is not None or realism.velocity != "true",
        ],
        dtype=np.int64,
    )
    base = np.array([cfg.params.to_dict()[name] for name in FIELD_NAMES])
    rp_base = realism.packed(cfg.dt, cfg.substeps, cfg.episode_steps)
    return ResetSpec(start, spec, flags, base, rp_base, cfg.dt / cfg.substeps, tuple(names))
