"""``DIPCEnv``: the double inverted pendulum on a cart as a Gymnasium environment (``dipc/DIPC-v0``).

One env step is one control period ``dt`` of :func:`dipc.simulate`: the force is held (zero-order
hold) and the plant is integrated by ``substeps`` RK4 steps of the kernels, through the simulator
itself (a one-period ``dipc.simulate(..., backend="numpy")`` call from the current state), so for
the same controller, start and disturbance the env and ``dipc.simulate`` give the same trajectory
bit for bit.  With a non-ideal :class:`dipc.Realism` the sensor and actuator carry state from one
period to the next, so the env keeps simulate's :class:`dipc.loop.RealismLoop` for the episode
and steps it with the same kernels in the same order (also bit for bit, tested).  See ``docs/animation-gym-interop.md`` for the tables of the observation, the action
and the reward.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from .. import kernels
from ..loop import RealismLoop, advance, applied_force
from ..params import DIPCParams
from ..simulate import simulate
from ..tables import STATE_NAMES, Status

__all__ = ["DIPCEnv", "DEFAULT_REWARD_WEIGHTS", "OBS_HEADROOM"]

#: Reward weights (see :meth:`DIPCEnv.reward_terms`).
DEFAULT_REWARD_WEIGHTS: dict[str, float] = {"alive": 1.0, "angle": 1.0, "position": 0.1, "effort": 0.01}
#: Bounds of the observation box besides the cart position: |x0_dot| [m/s], |phi| [rad], |phi_dot| [rad/s].
OBS_HEADROOM: dict[str, float] = {"x0_dot": 20.0, "phi": math.pi, "phi_dot": 100.0}


class DIPCEnv(gymnasium.Env):
    """The DIPC balancing task: keep both links upright with the cart on the track.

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
    initial_state : array_like (6,), optional
        Centre of the random start (default upright at the origin).
    init_noise : float
        Half-width of the uniform start perturbation of every state component (default 0.05).
    reward_weights : dict, optional
        Overrides of :data:`DEFAULT_REWARD_WEIGHTS`.
    episode_steps : int
        Length of an episode's generated signals (a named disturbance; the realism loop's
        horizon, against which its delay is checked), default 1000 = the registered time limit.
    realism : dipc.Realism or None
        Actuator lag and slew limit, measurement delay, sensor noise, quantisation and velocity
        estimation, as in :func:`dipc.simulate` (the noise seeded by the episode's seed).  With a
        sensor effect the observation is the *measurement* (what a controller would see); the
        true state is in ``info["state"]`` and drives the reward and the termination.
    render_mode : {None, "rgb_array", "human"}
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 100}

    def __init__(
        self,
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
        realism=None,
        render_mode: str | None = None,
    ) -> None:
        super().__init__()
        self.params = DIPCParams() if params is None else params
        if not isinstance(self.params, DIPCParams):
            raise ValueError(f"params must be a DIPCParams, got {type(self.params).__name__}")
        self.realism = _check_realism(realism)
        for name, v in (("dt", dt), ("max_force", max_force)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive finite number, got {v!r}")
        if not (isinstance(init_noise, (int, float)) and math.isfinite(init_noise) and init_noise >= 0):
            raise ValueError(f"init_noise must be a non-negative finite number, got {init_noise!r}")
        if not (isinstance(substeps, int) and substeps >= 1):
            raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
        if track_limit is not None and not (math.isfinite(track_limit) and track_limit > 0):
            raise ValueError(f"track_limit must be a positive finite number or None, got {track_limit!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.dt, self.substeps = float(dt), int(substeps)
        self.max_force, self.track_limit = float(max_force), track_limit
        self.init_noise = float(init_noise)
        self.initial_state = np.zeros(6) if initial_state is None else np.array(initial_state, dtype=np.float64)
        if self.initial_state.shape != (6,) or not np.all(np.isfinite(self.initial_state)):
            raise ValueError(f"initial_state must be 6 finite numbers in the order {STATE_NAMES}")
        self.weights = {**DEFAULT_REWARD_WEIGHTS, **(reward_weights or {})}
        unknown = sorted(set(self.weights) - set(DEFAULT_REWARD_WEIGHTS))
        if unknown:
            raise ValueError(
                f"reward_weights: unknown term(s) {', '.join(unknown)}; valid: {', '.join(DEFAULT_REWARD_WEIGHTS)}"
            )
        self._disturbance_spec = _check_disturbance(disturbance, disturbance_params, episode_steps)
        self._episode_steps = episode_steps
        self.realism.delay_periods(self.dt, episode_steps)  # a whole number of env steps
        self.metadata = {**type(self).metadata, "render_fps": _fps(self.dt)}
        self.render_mode = render_mode

        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        x_bound = np.inf if track_limit is None else 1.5 * track_limit
        h = OBS_HEADROOM
        high = np.array([x_bound, h["x0_dot"], h["phi"], h["phi_dot"], h["phi"], h["phi_dot"]])
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)

        self.state = self.initial_state.copy()
        self.steps = 0
        self.force = 0.0
        self._d = np.zeros(0)
        self._loop = None
        self._scene = None
        self._window = None

    # ---- the Gymnasium API ----
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = sorted(set(options) - {"state"})
        if unknown:
            raise ValueError(f"reset options: unknown key(s) {', '.join(unknown)}; valid: state")
        if "state" in options:
            x = np.array(options["state"], dtype=np.float64)
            if x.shape != (6,) or not np.all(np.isfinite(x)):
                raise ValueError(f"reset options['state'] must be 6 finite numbers in the order {STATE_NAMES}")
        else:
            x = self.initial_state + self.np_random.uniform(-self.init_noise, self.init_noise, 6)
        self.state, self.steps, self.force = x, 0, 0.0
        episode_seed = seed if seed is not None else int(self.np_random.integers(2**31 - 1))
        self._d = self._episode_disturbance(episode_seed)
        self._loop = None
        if not self.realism.is_ideal:  # the sensor and actuator state of dipc.simulate's loop
            self._loop = RealismLoop(self.realism, x, self._episode_steps, self.dt, self.substeps, episode_seed)
        if self.render_mode == "human":
            self._show()
        return self._observe(), {"t": 0.0, "seed": episode_seed, "state": self.state.copy()}

    def step(self, action):
        a = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        if not math.isfinite(a):
            raise ValueError(f"action must be finite, got {action!r}")
        a = min(max(a, -1.0), 1.0)
        self.force = a * self.max_force
        d = self._disturbance_at(self.steps)
        if self._loop is not None:
            applied = self._advance_realism(self.force, d)
        else:
            applied = self._advance(self.force, d)
        self.steps += 1
        status = Status(kernels.failure_code(self.state, -1.0 if self.track_limit is None else self.track_limit))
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
        }
        if self.render_mode == "human":
            self._show()
        return self._observe(), float(sum(terms.values())), terminated, False, info

    def _advance(self, force: float, d: float) -> float:
        """One control period of :func:`dipc.simulate` itself from the current state; the applied force."""
        run = simulate(
            _Hold(force),
            self.state,
            params=self.params,
            t_final=self.dt,
            dt=self.dt,
            substeps=self.substeps,
            disturbance=np.array([d]),
            track_limit=self.track_limit,
            backend="numpy",
        )
        self.state = np.array(run.x[-1])
        return force + d

    def _advance_realism(self, force: float, d: float) -> float:
        """One control period with the actuator of :class:`dipc.loop.RealismLoop`, as the loop of
        ``dipc.simulate(..., realism=...)`` runs it (:func:`dipc.loop.applied_force`,
        :func:`dipc.loop.advance`); the applied force."""
        P = self.params.as_array()
        F = self.params.friction() if self.params.has_friction else None
        applied = applied_force(force, d, self._loop)
        self.state = advance(self.state, force, d, P, F, self.dt / self.substeps, self.substeps, self.steps, self._loop)
        return applied

    def _observe(self) -> np.ndarray:
        """What the agent sees: the state, or with sensor effects the measurement of this sample."""
        if self._loop is None or not self._loop.sens:
            return self.state.copy()
        return np.asarray(self._loop.observe(self.steps, self.state), dtype=np.float64).copy()

    def reward_terms(self, x: np.ndarray, action: float, terminated: bool) -> dict[str, float]:
        """The reward's terms; the reward is their sum.

        ``alive = w_alive`` on every step that does not end the episode (0 on the terminal
        step), ``angle = -w_angle (phi1^2 + phi2^2)``, ``position = -w_position (x0 / track)^2``
        (``x0^2`` without a track), ``effort = -w_effort action^2``; the state is taken inside the
        observation box (a non-finite state counts as its bounds).
        """
        w = self.weights
        xb = np.clip(np.nan_to_num(x, nan=np.inf), self.observation_space.low, self.observation_space.high)
        x0 = xb[0] if self.track_limit is None else xb[0] / self.track_limit
        return {
            "alive": 0.0 if terminated else w["alive"],
            "angle": -w["angle"] * float(xb[2] ** 2 + xb[4] ** 2),
            "position": -w["position"] * float(x0**2),
            "effort": -w["effort"] * action**2,
        }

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
    def _episode_disturbance(self, seed: int) -> np.ndarray:
        kind, value, extra, steps = self._disturbance_spec
        if kind == "name":
            from ..disturbances import make_disturbance

            return make_disturbance(value, steps * self.dt, self.dt, seed=seed, **extra)
        return value if kind == "array" else np.zeros(0)

    def _disturbance_at(self, k: int) -> float:
        kind, value, _, _ = self._disturbance_spec
        if kind == "callable":
            d = float(value(k * self.dt))
            if not math.isfinite(d):
                raise ValueError(f"disturbance must be finite, got {d!r} at t = {k * self.dt:g} s")
            return d
        return float(self._d[k]) if k < self._d.size else 0.0

    def _frame(self) -> np.ndarray:
        from ..animation import CART_WIDTH, Scene

        if self._scene is None:
            reach = self.params.L1 + self.params.L2 + CART_WIDTH / 2
            half = (1.03 * self.track_limit if self.track_limit is not None else 1.0) + reach
            self._scene = Scene(
                [self.params],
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


class _Hold:
    """The env's held force as a controller of :func:`dipc.simulate`."""

    name = "env_action"

    def __init__(self, force: float) -> None:
        self.force = force

    def __call__(self, t: float, x) -> float:
        return self.force


def _check_realism(realism):
    from ..realism import Realism

    if realism is None:
        return Realism()
    if not isinstance(realism, Realism):
        raise ValueError(f"realism must be a dipc.Realism or None, got {type(realism).__name__}")
    return realism


def _fps(dt: float) -> int | float:
    fps = 1.0 / dt
    return int(round(fps)) if abs(fps - round(fps)) < 1e-9 else fps


def _check_disturbance(disturbance, params, steps):
    from ..disturbances import DISTURBANCES

    if not (isinstance(steps, int) and steps >= 1):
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
