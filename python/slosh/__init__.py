"""slosh from Python: the sloshing tank with its baffle (SPH on the CPU or the GPU) as
Gymnasium environments.

>>> import slosh
>>> env = slosh.VecEnv("test_tiny", num_envs=2)
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

- :class:`VecEnv`: N tanks stepped together, a ``gymnasium.vector.VectorEnv`` (same-step
  autoreset).
- :class:`BaffleTankEnv`: one tank, ``gymnasium.make("slosh/BaffleTank-v0", case=...)``.
- :func:`evaluate`: policies (``"none"``, ``"expert"`` or Python callables) compared by η_mean
  as ``slosh eval`` does, with the table ``slosh train`` ends with.
- :func:`bench_env`: the Rust environment's throughput, timed as ``slosh bench --env`` times it.
"""

from __future__ import annotations

import gymnasium as _gym

from ._slosh import SloshError, __version__, shipped_cases
from .env import INFO_KEYS, BaffleTankEnv, VecEnv
from .evaluate import Evaluation, bench_env, evaluate

__all__ = [
    "BaffleTankEnv",
    "Evaluation",
    "INFO_KEYS",
    "SloshError",
    "VecEnv",
    "__version__",
    "bench_env",
    "evaluate",
    "shipped_cases",
]

ENV_ID = "slosh/BaffleTank-v0"

if ENV_ID not in _gym.registry:
    _gym.register(
        id=ENV_ID,
        entry_point="slosh.env:BaffleTankEnv",
        vector_entry_point="slosh.env:make_vec",
        # The engine truncates each episode itself (200 actions by default).
        max_episode_steps=None,
        disable_env_checker=False,
    )
