"""Test-wide set-up: paths in the tests such as "configs/ppo_bump.yaml" are relative to the repository root,
so the suite runs from any working directory (pytest /path/to/aarb-gym/tests); one thread for BLAS and OpenMP;
under mutmut the caches are emptied where ``tests/mutation.py`` says why."""

import os
from pathlib import Path

import pytest
from mutation import (
    clear_caches,
    collecting_statistics,
    forking_for_mutmut,
    keeps_designs,
    mutating,
    warm_designs,
    warm_kernels,
)
from threadpoolctl import threadpool_limits

REPO_ROOT = Path(__file__).resolve().parents[1]


def pytest_sessionstart(session) -> None:
    os.chdir(REPO_ROOT)
    if mutating():
        clear_caches(designs=not keeps_designs())


@pytest.fixture(scope="session", autouse=True)
def _one_thread():
    """One thread for every BLAS and OpenMP pool loaded when the tests start (threadpoolctl; collecting the suite
    loads numpy's, scipy's and slycot's OpenBLAS and torch's OpenMP, its intra-op pool), as aarb's own runs limit
    theirs (training, ``aarb eval``'s cells, tuning, reproduce, the H-infinity synthesis): the tests' matrices are
    small, and a second thread only contends with what else runs on the machine (CI's wheel check beside the tests).
    On two cores with one busy, test_hinf's direct hinfsyn call took 9-13 s with two BLAS threads, 1.6-1.8 s with
    one."""
    with threadpool_limits(limits=1):
        yield


def pytest_collection_finish(session) -> None:
    if forking_for_mutmut(session.config):
        warm_kernels()
        warm_designs()


@pytest.fixture(autouse=True)
def _fresh_caches_for_mutmuts_statistics():
    if collecting_statistics():
        clear_caches()
    yield
