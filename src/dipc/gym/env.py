"""``DIPCEnv``: the double inverted pendulum on a cart as a Gymnasium environment (``dipc/DIPC-v0``).

One env step is one control period ``dt`` of :func:`dipc.simulate`: the force is held (zero-order
hold) and the plant is integrated by ``substeps`` RK4 steps of the kernels, through the numpy loop's
own period (:func:`dipc.loop.advance`), so for the same controller, start and disturbance the env
and ``dipc.simulate(..., backend="numpy")`` give the same trajectory bit for bit.  With a non-ideal
:class:`dipc.Realism` the sensor and actuator carry state from one period to the next, so the env
keeps simulate's :class:`dipc.loop.RealismLoop` for the episode and steps it with the same kernels
in the same order (also bit for bit, tested).  The reward, the task's observation and the success
test are :mod:`dipc.gym.rules`, which the vector env (:class:`dipc.gym.DIPCVectorEnv`) compiles.
See ``docs/animation-gym-interop.md`` and ``docs/learning.md`` for the tables of the observation,
the action and the reward.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from .. import kernels
from ..sim.loop import RealismLoop, advance, applied_force
from ..tables import Status
from . import rules
from .config import DEFAULT_REWARD_WEIGHTS, OBS_HEADROOM, draw_episode, env_config, observation_high

__all__ = ["DIPCEnv", "DEFAULT_REWARD_WEIGHTS", "OBS_HEADROOM", "check_action"]


class DIPCEnv(gymnasium.Env):
    """The DIPC as a Gymnasium env: keep both links upright (``balance``) or bring them up from
    hanging (``swingup``), with the cart on the track.

    Parameters
    ----------
    params : DIPCParams, optional
        The plant (default: Table 1 of the paper).
    dt : float
        Control period = env step [s] (default 0.01).
    substeps : int
        RK4 steps per env step (default 10: RK4 at 1 ms, the simulator's default step).
    max_force : float
        Force at action +1 [N] (default 32: above the paper's 25 N peak; a power of two, so
        ``action = u / max_force`` and back is exact in floating point).
    track_limit : float or None
        Cart track half-length [m] (default 1); leaving it ends the episode.  ``None``: no track.
    disturbance : None, str, callable ``d(t)`` or array
        Additive force on the cart [N] as in :func:`dipc.simulate`: a callable is sampled at the
        step instants ``k dt``; an array holds one sample per step (0 beyond its end); a name of
        :data:`dipc.disturbances.DISTURBANCES` is generated each episode over
        ``episode_steps`` steps by :func:`dipc.disturbances.make_disturbance` with
        ``disturbance_params`` and the episode's seed (the ``reset`` seed, else one drawn from
        ``np_random``).
    disturbance_params : dict, optional
        Parameters of a named disturbance.
    episode_steps : int
        Length of an episode's generated signals (a named disturbance; the realism loop's
        horizon, against which its delay is checked), default 1000 = the registered time limit.
    initial_state : array_like (6,), optional
        Centre of the random start (default upright at the origin for ``balance``,
        :data:`dipc.tasks.HANGING_X0` for ``swingup``).
    init_noise : float
        Half-width of the uniform start perturbation of every state component (default 0.05).
    reward_weights : dict, optional
        Overrides of :data:`DEFAULT_REWARD_WEIGHTS`.
    realism : dipc.Realism or None
        Actuator lag and slew limit, measurement delay, sensor noise, quantisation and velocity
        estimation, as in :func:`dipc.simulate` (the noise seeded by the episode's seed).  With a
        sensor effect the observation is the *measurement* (what a controller would see); the
        true state is in ``info["state"]`` and drives the reward and the termination.
    task : {"balance", "swingup"}
        The task (:mod:`dipc.gym.rules`: its termination, reward and observation).
    randomization : dipc.gym.Randomization or None
        What is drawn anew each episode (plant, realism, start); the draw is in the ``reset``
        info as ``info["randomization"]``.
    render_mode : {None, "rgb_array", "human"}
        How :meth:`render` draws.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 100}

    def __init__(self, params=None, *, render_mode: str | None = None, **settings: Any) -> None:
        super().__init__()
        cfg = env_config(params, **settings)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.config = cfg
        self.params, self.realism, self.task = cfg.params, cfg.realism, cfg.task
        self.dt, self.substeps = cfg.dt, cfg.substeps
        self.max_force, self.track_limit = cfg.max_force, cfg.track_limit
        self.init_noise, self.initial_state, self.weights = cfg.init_noise, cfg.initial_state, cfg.weights
        self.metadata = {**type(self).metadata, "render_fps": _fps(self.dt)}
        self.render_mode = render_mode
        self._task = rules.TASK_CODES[cfg.task]
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        high = observation_high(cfg.track_limit)
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)
        self._high = tuple(float(v) for v in high)

        self.state = self.initial_state.copy()
        self.plant = self.params
        self.steps = 0
        self.force = 0.0
        self._d = np.zeros(0)
        self._P, self._F = self.params.as_array(), None
        self._loop = None
        self._scene = None
        self._window = None

    # ---- the Gymnasium API ----
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode.

        Parameters
        ----------
        seed : int, optional
            Seeds ``np_random`` (the start, the episode's seed, the randomisation's draws).
        options : dict, optional
            ``{"state": x0}``: start exactly at ``x0`` (6 numbers) instead of a random start.

        Returns
        -------
        observation : numpy.ndarray
            The first observation.
        info : dict
            ``t``, ``seed`` (the episode's), ``state`` (the true state) and ``randomization``
            (the drawn values by name, empty without randomisation).
        """
        super().reset(seed=seed)
        options = options or {}
        unknown = sorted(set(options) - {"state"})
        if unknown:
            raise ValueError(f"reset options: unknown key(s) {', '.join(unknown)}; valid: state")
        ep = draw_episode(self.config, self.np_random, seed, options.get("state"))
        self.state, self.steps, self.force, self._d = ep.x, 0, 0.0, ep.disturbance
        self.plant = ep.params
        self._P = ep.params.as_array()
        self._F = ep.params.friction() if ep.params.has_friction else None
        self._loop = None
        if not ep.realism.is_ideal:  # the sensor and actuator state of dipc.simulate's loop
            cfg = self.config
            self._loop = RealismLoop(ep.realism, ep.x, cfg.episode_steps, self.dt, self.substeps, ep.seed)
        if self.render_mode == "human":
            self._show()
        info = {"t": 0.0, "seed": ep.seed, "state": self.state.copy(), "randomization": dict(ep.values)}
        return self._observe(), info

    def step(self, action):
        """Advance one control period with the force ``max_force * clip(action, -1, 1)``.

        Parameters
        ----------
        action : array_like
            One finite number (shape ``(1,)`` or a scalar).

        Returns
        -------
        observation : numpy.ndarray
            The state, or with a sensor effect the measurement, after the period.
        reward : float
            The sum of ``info["reward_terms"]`` (:func:`dipc.gym.rules.reward_terms`).
        terminated : bool
            The task's failure check (:func:`dipc.kernels.failure_code`).
        truncated : bool
            Always False here (the registered ``TimeLimit`` truncates).
        info : dict
            ``t``, ``state``, ``force``, ``disturbance``, ``applied_force``, ``status``, ``reason``,
            ``reward_terms`` and ``is_success`` (:func:`dipc.gym.rules.success`).
        """
        a = check_action(action)
        self.force = a * self.max_force
        d = self._disturbance_at(self.steps)
        applied = applied_force(self.force, d, self._loop)
        h = self.dt / self.substeps
        self.state = advance(self.state, self.force, d, self._P, self._F, h, self.substeps, self.steps, self._loop)
        self.steps += 1
        status = Status(kernels.failure_code(self.state, self.config.track, self.config.fall_angle))
        terminated = status != Status.OK
        terms = self.reward_terms(self.state, a, terminated)
        info = {
            "t": self.steps * self.dt,
            "state": self.state.copy(),
            "force": self.force,
            "disturbance": d,
            "applied_force": applied,
            "status": status.label,
            "reason": status.reason,
            "reward_terms": terms,
            "is_success": bool(rules.success(self.state)),
        }
        if self.render_mode == "human":
            self._show()
        alive, angle, position, effort = terms.values()
        return self._observe(), float(alive + angle + position + effort), terminated, False, info

    def _observe(self) -> np.ndarray:
        """What the agent sees: the state, or with sensor effects the measurement of this sample,
        as the task observes it (:func:`dipc.gym.rules.observed`)."""
        y = self.state if self._loop is None or not self._loop.sens else self._loop.observe(self.steps, self.state)
        return np.array(rules.observed(tuple(float(v) for v in y), self._task), dtype=np.float64)

    def reward_terms(self, x: np.ndarray, action: float, terminated: bool) -> dict[str, float]:
        """The reward's terms ``alive``, ``angle``, ``position``, ``effort`` of the task
        (:func:`dipc.gym.rules.reward_terms`); the reward is their sum."""
        t = rules.reward_terms(
            tuple(float(v) for v in x), float(action), terminated, self._task, self.config.weight_tuple,
            self.config.track, self._high,
        )  # fmt: skip
        return dict(zip(("alive", "angle", "position", "effort"), (float(v) for v in t), strict=True))

    def render(self):
        if self.render_mode == "rgb_array":
            return self._frame()
        if self.render_mode == "human":
            self._show()
        return None

    def close(self) -> None:
        if self._scene is not None:
            self._scene.close()
            self._scene = None
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None

    # ---- internals ----
    def _disturbance_at(self, k: int) -> float:
        kind, value, _, _ = self.config.disturbance
        if kind == "callable":
            d = float(value(k * self.dt))
            if not math.isfinite(d):
                raise ValueError(f"disturbance must be finite, got {d!r} at t = {k * self.dt:g} s")
            return d
        return float(self._d[k]) if k < self._d.size else 0.0

    def _frame(self) -> np.ndarray:
        from ..animation import CART_WIDTH, Scene

        if self._scene is None:
            reach = self.plant.L1 + self.plant.L2 + CART_WIDTH / 2
            half = (1.03 * self.track_limit if self.track_limit is not None else 1.0) + reach
            self._scene = Scene(
                [self.plant],
                ["dipc/DIPC-v0"],
                x_range=(-half, half),
                track_limits=[self.track_limit],
                u_scale=self.max_force,
            )
        return self._scene.frame([self.state], [self.force], self.steps * self.dt)

    def _show(self) -> None:
        import matplotlib.pyplot as plt

        frame = self._frame()
        if self._window is None:
            fig, ax = plt.subplots(figsize=(frame.shape[1] / 100, frame.shape[0] / 100), dpi=100)
            ax.set_axis_off()
            fig.subplots_adjust(0, 0, 1, 1)
            self._window = (fig, ax.imshow(frame))
            plt.show(block=False)
        else:
            self._window[1].set_data(frame)
        self._window[0].canvas.draw_idle()
        self._window[0].canvas.flush_events()


def check_action(action) -> float:
    """The action of a single env as a float clipped to ``[-1, 1]``; ``ValueError`` naming ``action``
    unless it is one finite real number."""
    a = np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"action must be real numbers (a float or integer dtype), got dtype {a.dtype}")
    if a.size != 1:
        raise ValueError(f"action must hold one number, got shape {a.shape}")
    v = float(a.reshape(-1)[0])
    if not math.isfinite(v):
        raise ValueError(f"action must be finite, got {v!r}")
    return min(max(v, -1.0), 1.0)


def _fps(dt: float) -> int | float:
    fps = 1.0 / dt
    return int(round(fps)) if abs(fps - round(fps)) < 1e-9 else fps
