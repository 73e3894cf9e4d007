"""Bad input raises a Python exception with the engine's message; nothing panics across."""

from __future__ import annotations

import numpy as np
import pytest

import slosh


@pytest.fixture(scope="module")
def env(quick, cache_dir):
    e = slosh.VecEnv(case_toml=quick, num_envs=2, cache_dir=cache_dir, progress=False)
    e.reset(seed=0)
    return e


def test_wrong_action_shape(env):
    with pytest.raises(ValueError, match=r"actions of shape \[3, 1\] for 2 tanks"):
        env.step(np.zeros((3, 1)))
    with pytest.raises(ValueError, match=r"expected shape \(2, 1\) or \(2,\)"):
        env.step(np.zeros((2, 2)))


def test_nan_action(env):
    with pytest.raises(ValueError, match="action 1 is NaN: actions must be finite"):
        env.step(np.array([[0.0], [np.nan]]))
    with pytest.raises(ValueError, match="action 0 is inf"):
        env.step(np.array([np.inf, 0.0]))
    # The env is still usable after refused input.
    env.step(np.zeros(2))


def test_single_env_action_shape(quick, cache_dir):
    one = slosh.BaffleTankEnv(case_toml=quick, cache_dir=cache_dir, progress=False)
    one.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected shape \(1,\)"):
        one.step(np.zeros(2))


def test_unknown_case_key(quick, cache_dir):
    bad = quick.replace("viscosity = 1.0e-3", "viscosity = 1.0e-3\nviscocity = 2.0")
    with pytest.raises(ValueError, match="unknown field `viscocity`, expected one of"):
        slosh.VecEnv(case_toml=bad, cache_dir=cache_dir)


def test_invalid_case_value(quick, cache_dir):
    bad = quick.replace("dp = 0.012", "dp = -0.012")
    with pytest.raises(ValueError, match="dp"):
        slosh.VecEnv(case_toml=bad, cache_dir=cache_dir)


def test_missing_case_file(cache_dir):
    with pytest.raises(ValueError, match="no_such_case.toml"):
        slosh.VecEnv("no_such_case.toml", cache_dir=cache_dir)


def test_bad_arguments(quick, cache_dir):
    with pytest.raises(ValueError, match="unknown backend `tpu`"):
        slosh.VecEnv(case_toml=quick, backend="tpu", cache_dir=cache_dir)
    with pytest.raises(ValueError, match="num_envs must be at least 1"):
        slosh.VecEnv(case_toml=quick, num_envs=0, cache_dir=cache_dir)
    with pytest.raises(ValueError, match="not both"):
        slosh.VecEnv("test_tiny", case_toml=quick, cache_dir=cache_dir)
    with pytest.raises(ValueError, match="seed must be one int"):
        slosh.VecEnv(case_toml=quick, cache_dir=cache_dir, progress=False).reset(seed=[1, 2])


def test_a_failing_policy_raises_its_own_exception(quick, cache_dir):
    class Broken(RuntimeError):
        pass

    def act(obs, ctx):
        if ctx["control_time"] > 0.2:
            raise Broken("the policy gave up")
        return 0.0

    with pytest.raises(Broken, match="the policy gave up"):
        slosh.evaluate({"broken": act}, case_toml=quick, actions=80, periods=4,
                       cache_dir=cache_dir, progress=False)
    with pytest.raises(ValueError, match="returned NaN: actions must be finite"):
        slosh.evaluate({"nan": lambda obs, ctx: float("nan")}, case_toml=quick, actions=80,
                       periods=4, cache_dir=cache_dir, progress=False)
    with pytest.raises(ValueError, match="unknown policy `sometimes`"):
        slosh.evaluate({"x": "sometimes"}, case_toml=quick, actions=80, periods=4,
                       cache_dir=cache_dir, progress=False)
