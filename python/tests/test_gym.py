"""The Gymnasium contract: the env checker, registration, spaces and same-step autoreset."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import slosh
from conftest import quick_case


def test_check_env_passes_on_the_single_env(quick, cache_dir):
    env = slosh.BaffleTankEnv(case_toml=quick, cache_dir=cache_dir, progress=False)
    check_env(env, skip_render_check=True)


def test_gymnasium_make_and_make_vec(quick, cache_dir):
    env = gym.make("slosh/BaffleTank-v0", case_toml=quick, cache_dir=cache_dir, progress=False)
    obs, info = env.reset(seed=3)
    assert obs.shape == (61,) and obs.dtype == np.float32
    obs, reward, terminated, truncated, info = env.step(np.array([0.5], dtype=np.float32))
    assert env.observation_space.contains(obs)
    assert isinstance(reward, float) and not terminated and not truncated
    assert set(info) == set(slosh.INFO_KEYS)
    assert info["blow_up"] is False and info["blow_up_message"] is None
    venv = gym.make_vec(
        "slosh/BaffleTank-v0",
        num_envs=3,
        vectorization_mode="vector_entry_point",
        case_toml=quick,
        cache_dir=cache_dir,
        progress=False,
    )
    assert isinstance(venv, slosh.VecEnv) and venv.num_envs == 3
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 61)


def test_spaces_follow_the_baffle_mode(cache_dir):
    rigid = slosh.VecEnv(case_toml=quick_case(), num_envs=2, cache_dir=cache_dir, progress=False)
    elastic = slosh.VecEnv(
        case_toml=quick_case("moving_elastic"), num_envs=2, cache_dir=cache_dir, progress=False
    )
    assert rigid.single_observation_space.shape == (61,)
    assert elastic.single_observation_space.shape == (65,)
    assert elastic.observation_space.shape == (2, 65)
    assert elastic.action_space.shape == (2, 1)
    assert elastic.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    obs, _ = elastic.reset(seed=1)
    assert elastic.observation_space.contains(obs)
    obs, *_ = elastic.step(elastic.action_space.sample())
    assert elastic.observation_space.contains(obs)


def test_same_step_autoreset(quick, cache_dir):
    env = slosh.VecEnv(
        case_toml=quick, num_envs=2, cache_dir=cache_dir, episode_actions=3, progress=False
    )
    first, _ = env.reset(seed=5)
    actions = np.array([[0.3], [-0.7]], dtype=np.float32)
    for k in range(3):
        obs, reward, terminated, truncated, info = env.step(actions)
        assert not terminated.any()
        if k < 2:
            assert not truncated.any() and "final_obs" not in info
            last = obs
    assert truncated.all()
    assert info["_final_obs"].all()
    # The ended episode's last observation is the final one, the new episode's first is obs.
    for k in range(2):
        assert info["final_obs"][k].shape == (61,)
        assert not np.array_equal(info["final_obs"][k], last[k])
    np.testing.assert_array_equal(obs, first)
    # The next step acts in the new episode.
    obs, reward, terminated, truncated, info = env.step(actions)
    assert not truncated.any()


def test_single_env_truncates_then_resets_to_the_started_episode(quick, cache_dir):
    env = slosh.BaffleTankEnv(case_toml=quick, cache_dir=cache_dir, episode_actions=2, progress=False)
    first, _ = env.reset(seed=0)
    env.step(np.array([1.0]))
    obs, reward, terminated, truncated, info = env.step(np.array([1.0]))
    assert truncated and not terminated
    assert not np.array_equal(obs, first)
    again, _ = env.reset()
    np.testing.assert_array_equal(again, first)


def test_the_expert_is_the_cosine_and_absent_without_a_moving_base(quick, cache_dir):
    env = slosh.VecEnv(case_toml=quick, num_envs=2, cache_dir=cache_dir, progress=False)
    env.reset(seed=0)
    a = env.expert_actions()
    assert a.shape == (2, 1) and np.all(np.abs(a) <= 1.0)
    fixed = slosh.VecEnv(case_toml=quick_case("fixed"), cache_dir=cache_dir, progress=False)
    assert fixed.expert_actions() is None


def test_a_blow_up_is_reported_and_resets_the_tank(quick, cache_dir):
    env = slosh.VecEnv(case_toml=quick, num_envs=2, cache_dir=cache_dir, progress=False)
    first, _ = env.reset(seed=0)
    zero = np.zeros((2, 1), dtype=np.float32)
    env.step(zero)
    env.raw._plant_blow_up(1)
    obs, reward, terminated, truncated, info = env.step(zero)
    assert list(info["blow_up"]) == [False, True]
    assert info["blow_up_message"][0] is None
    assert "tank 1" in info["blow_up_message"][1]
    assert truncated[1] and not truncated[0] and not terminated.any()
    assert reward[1] == 0.0
    assert list(info["_final_obs"]) == [False, False]
    assert info["final_obs"][1] is None
    np.testing.assert_array_equal(obs[1], first[1])
    assert env.blow_ups == 1
    obs, reward, terminated, truncated, info = env.step(zero)
    assert not info["blow_up"].any()
