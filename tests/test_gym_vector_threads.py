"""The vector env leaves numba's threading layer unstarted (its OpenMP start would set the thread count
that a torch in the same process shares: docs/learning.md)."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytest.importorskip("gymnasium")

SCRIPT = """
import numba, numpy as np, gymnasium
import dipc.gym
env = gymnasium.make_vec(dipc.gym.ENV_ID, num_envs=256, vectorization_mode="vector_entry_point")
env.reset(seed=0)
for _ in range(3):
    env.step(np.zeros((256, 1)))
try:
    numba.threading_layer()
    print("started")
except ValueError:
    print("not started")
"""


def test_stepping_the_vector_env_does_not_start_numbas_threading_layer():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=600, check=True)
    assert out.stdout.strip().splitlines()[-1] == "not started", out.stderr[-2000:]
