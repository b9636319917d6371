"""The settings of an env, checked once for the single and the vector env (:func:`env_config`), and
the draws that start an episode (:func:`draw_episode`), shared by both so that the same seed gives
the same episode in either."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..params import DIPCParams
from ..realism import Realism
from ..tables import STATE_NAMES
from ..tasks import HANGING_X0, check_task, fall_angle
from .randomization import Randomization

__all__ = [
    "DEFAULT_REWARD_WEIGHTS",
    "OBS_HEADROOM",
    "EnvConfig",
    "Episode",
    "env_config",
    "draw_episode",
    "draw_start",
    "observation_high",
]

#: Reward weights (see :func:`dipc.gym.rules.reward_terms`).
DEFAULT_REWARD_WEIGHTS: dict[str, float] = {"alive": 1.0, "angle": 1.0, "position": 0.1, "effort": 0.01}
#: Bounds of the observation box besides the cart position: ``x0_dot`` [m/s], ``phi`` [rad] and
#: ``phi_dot`` [rad/s], each the magnitude the box allows.
OBS_HEADROOM: dict[str, float] = {"x0_dot": 20.0, "phi": math.pi, "phi_dot": 100.0}


@dataclass(frozen=True)
class EnvConfig:
    """The checked settings of an env (the keyword arguments of :class:`dipc.gym.DIPCEnv`)."""

    params: DIPCParams
    dt: float
    substeps: int
    max_force: float
    track_limit: float | None
    disturbance: tuple
    episode_steps: int
    initial_state: np.ndarray
    init_noise: float
    weights: dict[str, float]
    realism: Realism
    task: str
    randomization: Randomization

    @property
    def fall_angle(self) -> float:
        """The task's fall check (:func:`dipc.tasks.fall_angle`)."""
        return fall_angle(self.task)

    @property
    def track(self) -> float:
        """The track half-length as the kernels take it (``-1``: no track)."""
        return -1.0 if self.track_limit is None else float(self.track_limit)

    @property
    def weight_tuple(self) -> tuple[float, float, float, float]:
        w = self.weights
        return (w["alive"], w["angle"], w["position"], w["effort"])


@dataclass(frozen=True)
class Episode:
    """The start of an episode: the state, its seed, plant, realism, randomised values, disturbance."""

    x: np.ndarray
    seed: int
    params: DIPCParams
    realism: Realism
    values: dict[str, float]
    disturbance: np.ndarray


def _positive(name: str, v) -> float:
    if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    return float(v)


def env_config(
    params: DIPCParams | None = None,
    *,
    dt: float = 0.01,
    substeps: int = 10,
    max_force: float = 32.0,
    track_limit: float | None = 1.0,
    disturbance: None | str | Callable[[float], float] | np.ndarray = None,
    disturbance_params: dict[str, float] | None = None,
    episode_steps: int = 1000,
    initial_state=None,
    init_noise: float = 0.05,
    reward_weights: dict[str, float] | None = None,
    realism: Realism | None = None,
    task: str = "balance",
    randomization: Randomization | None = None,
) -> EnvConfig:
    """The checked settings (``ValueError`` naming the argument); arguments as :class:`dipc.gym.DIPCEnv`."""
    params = DIPCParams() if params is None else params
    if not isinstance(params, DIPCParams):
        raise ValueError(f"params must be a DIPCParams, got {type(params).__name__}")
    realism = Realism() if realism is None else realism
    if not isinstance(realism, Realism):
        raise ValueError(f"realism must be a dipc.Realism or None, got {type(realism).__name__}")
    task = check_task(task)
    if not (isinstance(init_noise, (int, float)) and math.isfinite(init_noise) and init_noise >= 0):
        raise ValueError(f"init_noise must be a non-negative finite number, got {init_noise!r}")
    if not (isinstance(substeps, int) and not isinstance(substeps, bool) and substeps >= 1):
        raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
    if track_limit is not None:
        track_limit = _positive("track_limit", track_limit)
    x0 = np.array(HANGING_X0 if task == "swingup" else np.zeros(6)) if initial_state is None else initial_state
    x0 = np.array(x0, dtype=np.float64)
    if x0.shape != (6,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"initial_state must be 6 finite numbers in the order {STATE_NAMES}")
    weights = {**DEFAULT_REWARD_WEIGHTS, **(reward_weights or {})}
    unknown = sorted(set(weights) - set(DEFAULT_REWARD_WEIGHTS))
    if unknown:
        raise ValueError(
            f"reward_weights: unknown term(s) {', '.join(unknown)}; valid: {', '.join(DEFAULT_REWARD_WEIGHTS)}"
        )
    randomization = Randomization() if randomization is None else randomization
    if not isinstance(randomization, Randomization):
        raise ValueError(f"randomization must be a dipc.gym.Randomization or None, got {type(randomization).__name__}")
    dt = _positive("dt", dt)
    spec = _check_disturbance(disturbance, disturbance_params, episode_steps)
    realism.delay_periods(dt, episode_steps)  # a whole number of env steps
    randomization.check_against(params, realism, episode_steps)
    return EnvConfig(
        params, dt, substeps, _positive("max_force", max_force), track_limit, spec, episode_steps, x0,
        float(init_noise), weights, realism, task, randomization,
    )  # fmt: skip


def observation_high(track_limit: float | None) -> np.ndarray:
    """The upper bounds of the (symmetric) observation box."""
    x_bound = np.inf if track_limit is None else 1.5 * track_limit
    h = OBS_HEADROOM
    return np.array([x_bound, h["x0_dot"], h["phi"], h["phi_dot"], h["phi"], h["phi_dot"]])


def draw_episode(cfg: EnvConfig, rng: np.random.Generator, seed: int | None, state=None) -> Episode:
    """The draws that start an episode, in the order of :class:`Randomization`'s notes: the start
    (unless ``state`` is given), the episode's seed (``seed``, else one drawn), the randomisation."""
    x, episode_seed = draw_start(cfg, rng, seed, state)
    params, realism, values = cfg.params, cfg.realism, {}
    if not cfg.randomization.is_empty:
        draw = cfg.randomization.draw(rng, cfg.params, cfg.realism, cfg.dt)
        params, realism, values = draw.params, draw.realism, draw.values
    return Episode(x, episode_seed, params, realism, values, _episode_disturbance(cfg, episode_seed))


def draw_start(cfg: EnvConfig, rng: np.random.Generator, seed: int | None, state=None) -> tuple[np.ndarray, int]:
    """The first draws of :func:`draw_episode`: the start (``state`` if given) and the episode's seed."""
    if state is not None:
        x = np.array(state, dtype=np.float64)
        if x.shape != (6,) or not np.all(np.isfinite(x)):
            raise ValueError(f"reset options['state'] must be 6 finite numbers in the order {STATE_NAMES}")
    elif cfg.randomization.start is not None:
        w = np.array(cfg.randomization.start)
        x = cfg.initial_state + rng.uniform(-w, w, 6)
    else:
        x = cfg.initial_state + rng.uniform(-cfg.init_noise, cfg.init_noise, 6)
    return x, (int(seed) if seed is not None else int(rng.integers(2**31 - 1)))


def _episode_disturbance(cfg: EnvConfig, seed: int) -> np.ndarray:
    kind, value, extra, steps = cfg.disturbance
    if kind == "name":
        from ..disturbances import make_disturbance

        return make_disturbance(value, steps * cfg.dt, cfg.dt, seed=seed, **extra)
    return value if kind == "array" else np.zeros(0)


def _check_disturbance(disturbance, params, steps) -> tuple[str, Any, dict, int]:
    from ..disturbances import DISTURBANCES

    if not (isinstance(steps, int) and not isinstance(steps, bool) and steps >= 1):
        raise ValueError(f"episode_steps must be an integer >= 1, got {steps!r}")
    if params is not None and not isinstance(disturbance, str):
        raise ValueError("disturbance_params needs a disturbance name")
    if disturbance is None:
        return ("none", None, {}, steps)
    if isinstance(disturbance, str):
        if disturbance not in DISTURBANCES:
            raise ValueError(f"unknown disturbance {disturbance!r}; choose from {', '.join(DISTURBANCES)}")
        return ("name", disturbance, dict(params or {}), steps)
    if callable(disturbance):
        return ("callable", disturbance, {}, steps)
    d = np.asarray(disturbance, dtype=np.float64).reshape(-1)
    if not np.all(np.isfinite(d)):
        raise ValueError("disturbance must be finite at every sample")
    return ("array", d, {}, steps)
