"""Policies evaluated through the Python API by the engine's `slosh eval` code."""

from __future__ import annotations

import numpy as np

import slosh


def test_expert_and_random_policies(quick, cache_dir):
    rng = np.random.default_rng(0)
    seen = []

    def random_policy(obs, ctx):
        seen.append((obs.shape, obs.dtype, sorted(ctx)))
        return rng.uniform(-1.0, 1.0)

    ev = slosh.evaluate(
        {"expert": "expert", "random": random_policy},
        case_toml=quick,
        actions=80,
        periods=4,
        cache_dir=cache_dir,
        progress=False,
    )
    assert list(ev.reports) == ["expert", "random"]
    assert len(seen) == 80
    assert seen[0] == ((61,), np.float32, ["command", "control_time", "time"])
    e, r = ev.reports["expert"], ev.reports["random"]
    # One uncontrolled run shared by both rows.
    assert e["eta_mean_uncontrolled"] == r["eta_mean_uncontrolled"] > 0.0
    for rep in (e, r):
        assert rep["actions"] == 80 and rep["periods"] == 4 and rep["backend"] == "cpu"
        assert np.isclose(
            rep["reduction"], 1.0 - rep["eta_mean_controlled"] / rep["eta_mean_uncontrolled"]
        )
    lines = ev.table.splitlines()
    assert lines[0] == "evaluation on py_quick (80 actions, eta_mean over the last 4 periods):"
    assert lines[2].startswith("expert ") and lines[3].startswith("random ")
    assert f"{1e3 * e['eta_mean_controlled']:.3f}" in lines[2]
    # The deterministic runs are read from the cache the second time.
    again = slosh.evaluate(
        {"expert": "expert"}, case_toml=quick, actions=80, periods=4, cache_dir=cache_dir,
        progress=False,
    )
    x = again.reports["expert"]
    assert x["cached_controlled"] and x["cached_uncontrolled"]
    assert x["eta_mean_controlled"] == e["eta_mean_controlled"]


def test_bench_env_reports_the_rust_throughput(quick, cache_dir):
    r = slosh.bench_env(case_toml=quick, num_envs=2, steps=2, cache_dir=cache_dir)
    assert r["tanks"] == 2 and r["steps"] == 2 and r["backend"] == "cpu"
    assert r["env_steps_per_s"] > 0.0
