"""The ``vector-env`` row of ``dipc bench``: env-steps per second of the Gymnasium vector env.

``vector-env``
    :class:`dipc.gym.DIPCVectorEnv` of :data:`NUM_ENVS` envs (the registered defaults: balance,
    ``dt = 0.01`` s with 10 RK4 substeps, episodes of up to 1000 steps, ``NEXT_STEP`` autoreset),
    stepped :data:`STEPS` times with actions given as an array (uniform in ``[-1, 1]``, drawn once
    from seed 0 before the clock starts, so the policy's own cost is not counted and the episodes
    end, and reset, as an untrained policy's do).  ``env_steps_per_s = num_envs * steps / wall``,
    the median of :data:`REPEATS` timed runs after one untimed step (compile or cache load).
``vector-env-sync``
    Gymnasium's ``SyncVectorEnv`` of the single env :class:`dipc.gym.DIPCEnv`
    (``gymnasium.make_vec(..., vectorization_mode="sync")``), which steps its envs one after the
    other in Python (each through the numpy loop's period, about a millisecond), so its env-steps
    per second do not depend on their number: :data:`SYNC_NUM_ENVS` envs, :data:`SYNC_STEPS` steps a
    run, the same kind of actions, in the same process.
``vector-env-mujoco``
    Gymnasium's ``SyncVectorEnv`` of MuJoCo's ``InvertedDoublePendulum-v5`` (its defaults: a cart
    with two links, one action in ``[-1, 1]``, float32), the same sizes and kind of actions as
    ``vector-env-sync``: the reference the field has for this plant.  Optional: skipped, with the
    reason printed, when ``mujoco`` is not installed (the ``mujoco`` extra) and with ``--quick``.

The rows are in ``--json`` (``method``, ``num_envs``, ``steps``, ``env_steps_per_s``), and the
ratios of the vector env to the others are printed.  ``--quick``: 64 and 8 envs, a few steps
(numbers not meaningful).  Without gymnasium (the ``gym`` extra) the row is skipped.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import Any

from .model import BenchReport, BenchSettings, Log

__all__ = [
    "MUJOCO_ID",
    "MUJOCO_ROW",
    "NUM_ENVS",
    "STEPS",
    "SYNC_NUM_ENVS",
    "SYNC_STEPS",
    "REPEATS",
    "EnvRate",
    "VectorEnvTiming",
    "time_vector_env",
    "time_mujoco_env",
]

#: Envs of the row (the issue's N).
NUM_ENVS = 1024
#: Timed steps of one run of the vector env.
STEPS = 200
#: Envs and timed steps of one run of the SyncVectorEnv.
SYNC_NUM_ENVS = 64
SYNC_STEPS = 10
#: Timed runs of each (their median is reported).
REPEATS = 5
#: The MuJoCo env of the optional row and the row's name.
MUJOCO_ID = "InvertedDoublePendulum-v5"
MUJOCO_ROW = "vector-env-mujoco"


@dataclass(frozen=True)
class EnvRate:
    """One vector env's runs: ``num_envs`` envs, ``steps`` steps a run, the wall time of each run [s]."""

    method: str
    num_envs: int
    steps: int
    walls: tuple[float, ...]

    @property
    def env_steps_per_s(self) -> float:
        """``num_envs * steps / median wall``."""
        return self.num_envs * self.steps / statistics.median(self.walls)

    def json_row(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "num_envs": self.num_envs,
            "steps": self.steps,
            "env_steps_per_s": self.env_steps_per_s,
        }


@dataclass(frozen=True)
class VectorEnvTiming:
    """The ``vector-env`` row and its ``SyncVectorEnv`` comparison, with the threads numba used; the
    optional MuJoCo row (``mujoco``), or why it was skipped (``mujoco_skipped``)."""

    vector: EnvRate
    sync: EnvRate
    threads: int
    mujoco: EnvRate | None = None
    mujoco_skipped: str = ""

    @property
    def ratio(self) -> float:
        """Env-steps per second of the vector env / those of the SyncVectorEnv."""
        return self.vector.env_steps_per_s / self.sync.env_steps_per_s

    def json_rows(self) -> list[dict[str, Any]]:
        return [self.vector.json_row(), self.sync.json_row()] + (
            [] if self.mujoco is None else [self.mujoco.json_row()]
        )

    def lines(self) -> list[str]:
        """What ``dipc bench`` prints of the row."""
        v, s, m = self.vector, self.sync, self.mujoco
        out = [
            f"vector-env: DIPCVectorEnv, {v.num_envs} envs, {v.steps} steps a run, {self.threads} threads: "
            f"{v.env_steps_per_s:.3e} env-steps/s (median of {len(v.walls)} runs)",
            f"vector-env-sync: SyncVectorEnv(DIPCEnv), {s.num_envs} envs, {s.steps} steps a run: "
            f"{s.env_steps_per_s:.3e} env-steps/s (median of {len(s.walls)} runs); "
            f"the vector env gives {self.ratio:,.1f}x its env-steps/s",
        ]
        if m is not None:
            out.append(
                f"{MUJOCO_ROW}: SyncVectorEnv({MUJOCO_ID}), {m.num_envs} envs, {m.steps} steps a run: "
                f"{m.env_steps_per_s:.3e} env-steps/s (median of {len(m.walls)} runs); "
                f"the vector env gives {v.env_steps_per_s / m.env_steps_per_s:,.1f}x its env-steps/s"
            )
        elif self.mujoco_skipped:
            out.append(f"{MUJOCO_ROW}: skipped: {self.mujoco_skipped}")
        return out


def _rate(env, method: str, actions, steps: int, repeats: int, log: Log) -> EnvRate:
    """Reset ``env`` (seed 0), one untimed step, then ``repeats`` timed runs of ``steps`` steps."""
    env.reset(seed=0)
    env.step(actions[0])
    walls = []
    for r in range(repeats):
        log(f"{method}: run {r + 1}/{repeats}")
        t0 = time.perf_counter()
        for k in range(steps):
            env.step(actions[k])
        walls.append(time.perf_counter() - t0)
    return EnvRate(method, env.num_envs, steps, tuple(walls))


def time_vector_env(s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """The ``vector-env`` row (module docstring): sets ``rep.vector_env``, or says why it is skipped."""
    try:
        import gymnasium

        from ..gym import ENV_ID
    except ModuleNotFoundError:
        rep.skipped["vector-env"] = "needs gymnasium (pip install 'dipc[gym]')"
        return
    import numba
    import numpy as np

    n, steps, n_sync, sync_steps, repeats = (
        (64, 5, 8, 2, 2) if s.quick else (NUM_ENVS, STEPS, SYNC_NUM_ENVS, SYNC_STEPS, REPEATS)
    )
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps, n, 1))
    log(f"vector-env: {n} envs (compiling or loading the step)")
    vec = gymnasium.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    vector = _rate(vec, "vector-env", actions, steps, repeats, log)
    vec.close()
    sync = gymnasium.make_vec(ENV_ID, num_envs=n_sync, vectorization_mode="sync")
    synced = _rate(sync, "vector-env-sync", actions[:, :n_sync], sync_steps, repeats, log)
    sync.close()
    mujoco, why = (None, "not timed with --quick") if s.quick else time_mujoco_env(n_sync, sync_steps, repeats, log)
    rep.vector_env = VectorEnvTiming(vector, synced, numba.get_num_threads(), mujoco, why)


def time_mujoco_env(n: int, steps: int, repeats: int, log: Log) -> tuple[EnvRate | None, str]:
    """The ``vector-env-mujoco`` row: ``SyncVectorEnv`` of :data:`MUJOCO_ID` with ``n`` envs, or
    ``(None, why)`` when MuJoCo (or what Gymnasium's MuJoCo envs import) is not installed."""
    import importlib.util

    import gymnasium
    import numpy as np

    if importlib.util.find_spec("mujoco") is None:
        return None, "needs mujoco (pip install 'dipc[mujoco]')"
    try:
        env = gymnasium.make_vec(MUJOCO_ID, num_envs=n, vectorization_mode="sync")
    except (ImportError, gymnasium.error.DependencyNotInstalled) as exc:
        return None, f"{MUJOCO_ID} cannot be made: {exc} (pip install 'dipc[mujoco]')"
    low, high = env.single_action_space.low, env.single_action_space.high
    actions = np.random.default_rng(0).uniform(low, high, (steps, n, *low.shape)).astype(env.single_action_space.dtype)
    rate = _rate(env, MUJOCO_ROW, actions, steps, repeats, log)
    env.close()
    return rate, ""
