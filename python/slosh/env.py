"""The tank environments as Gymnasium environments: :class:`VecEnv` (N tanks stepped together,
on the CPU or the GPU backend) and :class:`BaffleTankEnv` (one tank, ``gymnasium.make``).

Both are thin: the tanks, their automatic reset, the seeding and the blow-up recovery are the
Rust engine's (``slosh train`` trains on the same code), and every array crosses the boundary
whole.

Episodes end after ``episode_actions`` actions (200 = 10 s, the control problem's length) as
*truncated*; nothing terminates. A guard trip in a tank (a particle faster than U_ref, a
non-finite value) resets that tank from its warm start and is reported in
``info["blow_up"]`` / ``info["blow_up_message"]``, with ``truncated = True``, reward 0 and no
final observation; it is never raised.
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _slosh

#: The keys of every step's ``info`` (arrays of one value per tank), the step's own values:
#: where a tank's episode ended in this step they describe its last interval, not the reset.
INFO_KEYS = (
    "eta_l",  # left gauge height (m)
    "eta_r",  # right gauge height (m)
    "command",  # applied actuator value at the end of the interval: base velocity (m/s) or χ
    "base_displacement",  # the base's displacement X_b (m)
    "action_clipped",  # the action was outside [-1, 1] and clipped
    "command_clipped",  # the command reached its limit
    "base_clipped",  # the base reached |X_b| = 0.2 m and stopped there
    "blow_up",  # a guard tripped; the tank was reset from its warm start
    "blow_up_message",  # what tripped, where and when (None where nothing did)
)


def _path(p: str | os.PathLike[str] | None) -> str | None:
    return None if p is None else os.fspath(p)


def _raw_env(
    case: str | os.PathLike[str] | None,
    case_toml: str | None,
    num_envs: int,
    backend: str,
    adapter: str | None,
    cache_dir: str | os.PathLike[str] | None,
    episode_actions: int,
    progress: bool,
) -> _slosh.RawVecEnv:
    return _slosh.RawVecEnv(
        case=_path(case),
        case_toml=case_toml,
        num_envs=int(num_envs),
        backend=backend,
        adapter=adapter,
        cache_dir=_path(cache_dir),
        episode_actions=int(episode_actions),
        progress=progress,
    )


def _actions(actions: Any) -> np.ndarray:
    """Actions as the engine takes them: float32, C-contiguous (shape is checked there)."""
    return np.ascontiguousarray(actions, dtype=np.float32)


def _observation_space(length: int) -> spaces.Box:
    # Heights (m), velocities (m/s), base state and deflections: no natural bounds.
    return spaces.Box(-np.inf, np.inf, shape=(length,), dtype=np.float32)


def _action_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)


def _seed_from(rng: np.random.Generator) -> int:
    return int(rng.integers(0, 2**63 - 1))


class VecEnv(gym.vector.VectorEnv):
    """N tanks of one case stepped together, a ``gymnasium.vector.VectorEnv``.

    Args:
        case: a case file, the name of a shipped case (``"baseline_medium"``, ``"test_tiny"``,
            see :func:`slosh.shipped_cases`) or ``None`` for the built-in default (the coarse
            baseline with its moving elastic baffle).
        num_envs: number of tanks N.
        backend: ``"cpu"`` (tanks in parallel on the cores) or ``"gpu"`` (one wgpu batch).
        adapter: the GPU adapter's name, or part of it (``backend="gpu"`` only).
        seed: if given, the first :meth:`reset` without a seed uses it.
        case_toml: the case as TOML text instead of ``case``.
        cache_dir: the warm-start cache folder (default ``cache``, as the CLI's ``--cache``);
            a missing warm start is computed there first (minutes on the coarse case).
        episode_actions: actions per episode (default 200).
        progress: show the warm-up's progress bar.

    Autoreset mode: ``AutoresetMode.SAME_STEP``. When tank k's episode ends, the step returns
    the new episode's first observation in ``obs[k]``, the ended episode's last one in
    ``info["final_obs"][k]`` (with ``info["_final_obs"][k] = True``), and the next ``step``
    acts in the new episode. A blow-up ends the episode with no final observation
    (``info["_final_obs"][k] = False``, ``info["blow_up"][k] = True``).

    ``info`` holds one array per key of :data:`INFO_KEYS` (one value per tank) besides
    ``final_obs``/``_final_obs``. Observations are float32, shape ``(N, 65)`` with the elastic
    baffle, ``(N, 61)`` with a rigid one or active strain, two more (the excitation's phase,
    ``cos ω_e t`` and ``sin ω_e t``) with ``observe_phase = true`` in the case's ``[control]``.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        case: str | os.PathLike[str] | None = None,
        num_envs: int = 1,
        backend: str = "cpu",
        adapter: str | None = None,
        seed: int | None = None,
        *,
        case_toml: str | None = None,
        cache_dir: str | os.PathLike[str] | None = None,
        episode_actions: int = 200,
        progress: bool = True,
    ) -> None:
        self.raw = _raw_env(
            case, case_toml, num_envs, backend, adapter, cache_dir, episode_actions, progress
        )
        self.num_envs = self.raw.num_envs
        self.single_observation_space = _observation_space(self.raw.observation_len)
        self.single_action_space = _action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self.spec = None
        self._first_seed = seed
        self.blow_ups = 0

    @property
    def case_name(self) -> str:
        return self.raw.case_name

    @property
    def backend(self) -> str:
        return self.raw.backend

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Restarts every tank from its warm start. One seed seeds all tanks (tank k's
        generator from ``(seed, k)``; it draws the variant of each episode). Without one, the
        constructor's seed is used first, then seeds drawn from ``np_random``."""
        if seed is None and self._first_seed is not None:
            seed, self._first_seed = self._first_seed, None
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise ValueError(
                f"seed must be one int (it seeds every tank), got {type(seed).__name__}"
            )
        super().reset(seed=None if seed is None else int(seed))
        raw_seed = int(seed) if seed is not None else _seed_from(self.np_random)
        obs = self.raw.reset(raw_seed % 2**64)
        return obs, {}

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        obs, reward, terminated, truncated, final_obs, has_final, info = self.raw.step(
            _actions(actions)
        )
        ended = terminated | truncated
        if ended.any():
            finals = np.full(self.num_envs, None, dtype=object)
            for k in np.flatnonzero(has_final):
                finals[k] = final_obs[k]
            info["final_obs"] = finals
            info["_final_obs"] = has_final
        self.blow_ups += int(info["blow_up"].sum())
        return obs, reward, terminated, truncated, info

    def expert_actions(self) -> np.ndarray | None:
        """The expert cosine's actions for the coming interval, shape ``(N, 1)`` (``None``
        where the case's baffle has no expert: fixed, or driven by active strain)."""
        return self.raw.expert_actions()

    def close_extras(self, **kwargs: Any) -> None:
        self.raw = None


class BaffleTankEnv(gym.Env):
    """One tank as a ``gymnasium.Env`` (registered as ``slosh/BaffleTank-v0``).

    Takes the arguments of :class:`VecEnv` but ``num_envs``. An episode is truncated after
    ``episode_actions`` actions; call :meth:`reset` then. A blow-up truncates the episode too,
    with ``info["blow_up"] = True``, reward 0, and as observation the warm start's (the
    tank has no valid last state).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        case: str | os.PathLike[str] | None = None,
        backend: str = "cpu",
        adapter: str | None = None,
        *,
        case_toml: str | None = None,
        cache_dir: str | os.PathLike[str] | None = None,
        episode_actions: int = 200,
        progress: bool = True,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError("slosh environments do not render; use `slosh simulate` output")
        self.raw = _raw_env(
            case, case_toml, 1, backend, adapter, cache_dir, episode_actions, progress
        )
        self.observation_space = _observation_space(self.raw.observation_len)
        self.action_space = _action_space()
        self.render_mode = None
        # The first observation of the episode the engine has already started (after the
        # end of the last one), returned by the next unseeded reset.
        self._started: np.ndarray | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is None and self._started is not None:
            obs = self._started
        else:
            raw_seed = int(seed) if seed is not None else _seed_from(self.np_random)
            obs = self.raw.reset(raw_seed % 2**64)[0]
        self._started = None
        return obs, {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = _actions(action).reshape(-1)
        if a.shape != (1,):
            raise ValueError(
                f"action of shape {np.shape(action)}: expected shape (1,), one value in [-1, 1]"
            )
        obs, reward, terminated, truncated, final_obs, has_final, info = self.raw.step(a)
        # This tank's values, as Python scalars.
        info = {k: v[0].item() if isinstance(v, np.ndarray) else v[0] for k, v in info.items()}
        done = bool(terminated[0] or truncated[0])
        if done:
            # The engine has already started the next episode: keep its first observation.
            self._started = obs[0]
            out = final_obs[0] if has_final[0] else obs[0]
        else:
            out = obs[0]
        return out, float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def expert_action(self) -> np.ndarray | None:
        """The expert cosine's action for the coming interval, shape ``(1,)``, or ``None``."""
        a = self.raw.expert_actions()
        return None if a is None else a[0]


def make_vec(num_envs: int = 1, **kwargs: Any) -> VecEnv:
    """The vector entry point of ``slosh/BaffleTank-v0`` (``gymnasium.make_vec``)."""
    kwargs.pop("render_mode", None)
    return VecEnv(num_envs=num_envs, **kwargs)

