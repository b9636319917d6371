"""Drive the Gymnasium environment ``dipc/DIPC-v0`` with a controller: dipc's own, or yours.

The controller's force ``u`` [N] becomes the normalised action ``u / max_force`` (the env clips it
to [-1, 1], i.e. saturates the force at ``max_force``).  Run from the repository root::

    python examples/gym_controller.py --controller dbsmc --steps 1000 --gif episode.gif
    python examples/gym_controller.py --controller examples/user_lqr.py:lqr   # a user's law (or callable)
"""

from __future__ import annotations

import argparse

import gymnasium
import numpy as np

import dipc
import dipc.gym  # registers dipc/DIPC-v0
from dipc.tables import paper_x0


def run_episode(controller_name: str = "dbsmc", steps: int = 1000, seed: int = 0, gif: str | None = None) -> dict:
    env = gymnasium.make("dipc/DIPC-v0", render_mode="rgb_array" if gif else None)
    base = env.unwrapped
    controller = dipc.make_controller(controller_name, model=base.params)
    obs, info = env.reset(seed=seed, options={"state": paper_x0()})
    frames = [env.render()] if gif else []
    total, k, terminated, truncated = 0.0, 0, False, False
    while k < steps and not (terminated or truncated):
        u = controller(k * base.dt, obs)
        obs, reward, terminated, truncated, info = env.step(np.array([u / base.max_force]))
        total += reward
        k += 1
        if gif:
            frames.append(env.render())
    env.close()
    if gif:
        from dipc.animation import write_gif

        fps = env.metadata["render_fps"]
        stride = max(1, round(fps / 50))  # a GIF plays at most 50 frames/s
        write_gif(frames[::stride], gif, fps=fps / stride)
    return {"steps": k, "return": total, "status": info.get("status", "ok"), "final_state": obs.tolist()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--controller", default="dbsmc", help="a controller name, module:attr or file.py:attr (as dipc simulate)"
    )
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--gif", default=None, help="also save the episode as a GIF")
    args = p.parse_args(argv)
    out = run_episode(args.controller, args.steps, args.seed, args.gif)
    print(f"{args.controller}: {out['steps']} steps, return {out['return']:.2f}, status {out['status']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
