"""Test-wide set-up: paths in the tests such as "configs/ppo_bump.yaml" are relative to the repository root,
so the suite runs from any working directory (pytest /path/to/aarb-gym/tests); under mutmut every test starts
with empty caches (``tests/mutation.py`` says why)."""

import os
from pathlib import Path

import pytest

from mutation import MUTATING, clear_caches

REPO_ROOT = Path(__file__).resolve().parents[1]


def pytest_sessionstart(session) -> None:
    os.chdir(REPO_ROOT)


@pytest.fixture(autouse=True)
def _fresh_caches_under_mutmut():
    if MUTATING:
        clear_caches()
    yield
