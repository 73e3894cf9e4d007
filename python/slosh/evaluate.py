"""Evaluating policies from Python as ``slosh eval`` does, and the Rust env's benchmark."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Union

import numpy as np

from . import _slosh
from .env import _path

#: A policy: ``"none"``, ``"expert"``, or a callable ``act(obs, ctx) -> action`` with ``obs``
#: the observation (float32 array) and ``ctx`` a dict of ``time`` (s, on the excitation's
#: clock), ``control_time`` (s since control started) and ``command`` (the current command).
PolicyArg = Union[str, Callable[[np.ndarray, dict], Any]]


@dataclass
class Evaluation:
    """The reports of one evaluation, by label (each as ``slosh eval`` writes its summary), and
    the table ``slosh train`` prints."""

    reports: dict[str, dict[str, Any]]
    table: str

    def __str__(self) -> str:
        return self.table


def _action_of(act: Callable[[np.ndarray, dict], Any]) -> Callable[[np.ndarray, dict], float]:
    def call(obs: np.ndarray, ctx: dict) -> float:
        a = np.asarray(act(obs, ctx), dtype=np.float64).reshape(-1)
        if a.shape != (1,):
            raise ValueError(f"a policy returns one action, got shape {a.shape}")
        return float(a[0])

    return call


def evaluate(
    policies: Mapping[str, PolicyArg],
    case: str | os.PathLike[str] | None = None,
    *,
    case_toml: str | None = None,
    actions: int = 400,
    periods: int = 10,
    backend: str = "cpu",
    adapter: str | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
    progress: bool = True,
) -> Evaluation:
    """Runs each policy and one uncontrolled run from the case's warm start, ``actions``
    actions each (400 = 20 s), and compares them by η_mean of the left gauge over the last
    ``periods`` excitation periods, as ``slosh eval`` does; the deterministic ``none`` and
    ``expert`` runs are read from the cache when stored there. A Python policy's exception
    stops the evaluation and is raised."""
    listed = [
        (str(label), p if isinstance(p, str) else _action_of(p)) for label, p in policies.items()
    ]
    reports, table = _slosh.evaluate(
        listed,
        case=_path(case),
        case_toml=case_toml,
        actions=int(actions),
        periods=int(periods),
        backend=backend,
        adapter=adapter,
        cache_dir=_path(cache_dir),
        progress=progress,
    )
    return Evaluation({label: json.loads(r) for label, r in reports}, table)


def bench_env(
    case: str | os.PathLike[str] | None = None,
    num_envs: int = 1,
    steps: int = 20,
    *,
    case_toml: str | None = None,
    backend: str = "cpu",
    adapter: str | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """The Rust vector env's throughput on these tanks, timed exactly as
    ``slosh bench --env`` times it: ``steps`` vector steps with actions 0 after one untimed
    step; the report's ``env_steps_per_s`` is tanks · steps / wall time."""
    return json.loads(
        _slosh.bench_env(
            case=_path(case),
            case_toml=case_toml,
            num_envs=int(num_envs),
            steps=int(steps),
            backend=backend,
            adapter=adapter,
            cache_dir=_path(cache_dir),
        )
    )
