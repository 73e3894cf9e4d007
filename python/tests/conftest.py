"""The binding's suite runs on a quick tiny tank (the shipped `test_tiny` at dp = 12 mm with a
2 s warm-up instead of 10 s), its warm start computed once per session into a shared cache."""

from __future__ import annotations

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TINY = (ROOT / "assets" / "cases" / "test_tiny.toml").read_text()


def quick_case(mode: str = "moving_rigid") -> str:
    """test_tiny as TOML text, with a 2 s warm-up and the baffle mode `mode`."""
    text = TINY.replace('name = "test_tiny"', 'name = "py_quick"')
    text = text.replace("warmup_time = 10.0", "warmup_time = 2.0")
    text = text.replace('mode = "moving_rigid"', f'mode = "{mode}"')
    assert "warmup_time = 2.0" in text and f'mode = "{mode}"' in text
    return text


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory: pytest.TempPathFactory) -> str:
    return os.environ.get("SLOSH_TEST_CACHE") or str(tmp_path_factory.mktemp("cache"))


@pytest.fixture(scope="session")
def quick() -> str:
    return quick_case()
