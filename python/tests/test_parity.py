"""The Python env against the engine's CPU env stepped in Rust (`_slosh.reference_rollout`):
for one seed and one action sequence, the same observations, rewards and dones, bit for bit."""

from __future__ import annotations

import numpy as np

import slosh
from slosh import _slosh


def test_python_env_equals_the_rust_env(quick, cache_dir):
    n, steps, episode = 3, 9, 4
    rng = np.random.default_rng(11)
    # Values outside [-1, 1] too: the clipping is the engine's on both paths.
    actions = rng.uniform(-1.3, 1.3, size=(steps, n)).astype(np.float32)
    ref = _slosh.reference_rollout(
        actions, 42, case_toml=quick, cache_dir=cache_dir, episode_actions=episode
    )
    env = slosh.VecEnv(
        case_toml=quick, num_envs=n, cache_dir=cache_dir, episode_actions=episode, progress=False
    )
    obs, _ = env.reset(seed=42)
    np.testing.assert_array_equal(obs, ref["first_obs"])
    ended_seen = 0
    for t in range(steps):
        obs, reward, terminated, truncated, info = env.step(actions[t][:, None])
        np.testing.assert_array_equal(obs, ref["obs"][t])
        np.testing.assert_array_equal(reward, ref["reward"][t])
        np.testing.assert_array_equal(terminated, ref["terminated"][t])
        np.testing.assert_array_equal(truncated, ref["truncated"][t])
        if truncated.any():
            ended_seen += 1
            for k in range(n):
                assert info["_final_obs"][k] == ref["has_final_obs"][t][k]
                if info["_final_obs"][k]:
                    np.testing.assert_array_equal(info["final_obs"][k], ref["final_obs"][t][k])
    assert ended_seen == steps // episode, "the sequence crosses episode ends"
    assert obs.dtype == np.float32 and reward.dtype == np.float32


def test_the_single_env_follows_the_same_trajectory(quick, cache_dir):
    actions = np.linspace(-1.0, 1.0, 5, dtype=np.float32)[:, None]
    ref = _slosh.reference_rollout(actions, 0, case_toml=quick, cache_dir=cache_dir)
    env = slosh.BaffleTankEnv(case_toml=quick, cache_dir=cache_dir, progress=False)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, ref["first_obs"][0])
    for t in range(5):
        obs, reward, *_ = env.step(actions[t])
        np.testing.assert_array_equal(obs, ref["obs"][t][0])
        assert reward == float(ref["reward"][t][0])
