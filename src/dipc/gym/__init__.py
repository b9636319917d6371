"""dipc as a Gymnasium environment (optional extra ``gym``: ``pip install 'dipc[gym]'``).

``import dipc.gym`` registers ``dipc/DIPC-v0`` (:class:`DIPCEnv`, truncated by Gymnasium's
``TimeLimit`` at :data:`MAX_EPISODE_STEPS` steps)::

    import gymnasium
    import dipc.gym

    env = gymnasium.make("dipc/DIPC-v0", render_mode="rgb_array")
    obs, info = env.reset(seed=0)

Keyword arguments of ``gymnasium.make`` go to :class:`DIPCEnv` (``params=``, ``dt=``,
``max_force=``, ``track_limit=``, ``disturbance=``, ``task=``, ``randomization=``, ...).
``gymnasium.make_vec(ENV_ID, num_envs=N, vectorization_mode="vector_entry_point")`` builds
:class:`DIPCVectorEnv`, N envs stepped in one compiled call, each bit for bit the single env.
See ``docs/animation-gym-interop.md`` and ``docs/learning.md``.
"""

from __future__ import annotations

try:
    import gymnasium
except ModuleNotFoundError as exc:  # pragma: no cover - depends on the installation
    raise ModuleNotFoundError("dipc.gym needs gymnasium: pip install 'dipc[gym]'", name=exc.name) from None

from .env import DEFAULT_REWARD_WEIGHTS, OBS_HEADROOM, DIPCEnv
from .randomization import Normal, Randomization, Uniform
from .vector import DIPCVectorEnv

__all__ = [
    "DIPCEnv",
    "DIPCVectorEnv",
    "Randomization",
    "Uniform",
    "Normal",
    "ENV_ID",
    "MAX_EPISODE_STEPS",
    "DEFAULT_REWARD_WEIGHTS",
    "OBS_HEADROOM",
]

#: The registered id.
ENV_ID = "dipc/DIPC-v0"
#: Episode length at registration (10 s at the default step of 0.01 s).
MAX_EPISODE_STEPS = 1000

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="dipc.gym.env:DIPCEnv",
        vector_entry_point="dipc.gym.vector:DIPCVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
