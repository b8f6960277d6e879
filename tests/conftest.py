"""Test-wide set-up: paths in the tests such as "configs/ppo_bump.yaml" are relative to the repository root,
so the suite runs from any working directory (pytest /path/to/aarb-gym/tests)."""

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def pytest_sessionstart(session) -> None:
    os.chdir(REPO_ROOT)
