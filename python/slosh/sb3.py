"""`slosh.VecEnv` as a Stable-Baselines3 vector env (SB3 has its own VecEnv API, not
Gymnasium's). Needs stable-baselines3 (and so the full torch): ``scripts/setup-python-examples``.

    from stable_baselines3 import TD3
    from slosh.sb3 import SB3VecEnv
    model = TD3("MlpPolicy", SB3VecEnv(slosh.VecEnv("test_tiny", num_envs=2)))

SB3's contract: ``step_wait`` returns ``(obs, rewards, dones, infos)`` with one info dict per
tank; an ended episode's last observation is ``infos[k]["terminal_observation"]`` and
``infos[k]["TimeLimit.truncated"]`` says it was cut by the episode length (SB3 then bootstraps
from it). A blow-up has no valid last state: it is passed on as a terminal transition (no
bootstrap) of reward 0 whose last observation is the restarted tank's first, with
``infos[k]["blow_up"]`` set; count them with ``env.blow_ups``.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _SB3VecEnv

from .env import INFO_KEYS, VecEnv


class SB3VecEnv(_SB3VecEnv):
    """Wraps a :class:`slosh.VecEnv` for Stable-Baselines3."""

    def __init__(self, env: VecEnv) -> None:
        self.env = env
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self._actions: np.ndarray | None = None

    @property
    def blow_ups(self) -> int:
        return self.env.blow_ups

    def reset(self) -> np.ndarray:
        seed = self._seeds[0] if self._seeds and self._seeds[0] is not None else None
        obs, _ = self.env.reset(seed=seed)
        self._reset_seeds()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.env.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = []
        for k in range(self.num_envs):
            d = {key: info[key][k] for key in INFO_KEYS}
            if dones[k]:
                valid = bool(info["_final_obs"][k])
                d["terminal_observation"] = info["final_obs"][k] if valid else obs[k]
                d["TimeLimit.truncated"] = bool(truncated[k] and not terminated[k] and valid)
            infos.append(d)
        return obs, reward, dones, infos

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.env, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list[Any]:
        return [getattr(self.env, method_name)(*args, **kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def _indices(self, indices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
