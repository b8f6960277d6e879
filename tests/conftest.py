"""Test-wide set-up: paths in the tests such as "configs/ppo_bump.yaml" are relative to the repository root,
so the suite runs from any working directory (pytest /path/to/aarb-gym/tests); under mutmut the caches are
emptied where ``tests/mutation.py`` says why."""

import os
from pathlib import Path

import pytest
from mutation import clear_caches, collecting_statistics, forking_for_mutmut, mutating, warm_kernels

REPO_ROOT = Path(__file__).resolve().parents[1]


def pytest_sessionstart(session) -> None:
    os.chdir(REPO_ROOT)
    if mutating():
        clear_caches()


def pytest_collection_finish(session) -> None:
    if forking_for_mutmut(session.config):
        warm_kernels()


@pytest.fixture(autouse=True)
def _fresh_caches_for_mutmuts_statistics():
    if collecting_statistics():
        clear_caches()
    yield
