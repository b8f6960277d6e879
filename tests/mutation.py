"""Test isolation under mutmut (``make mutate``; it names the mutant under test in ``MUTANT_UNDER_TEST``).

mutmut runs a mutant against the tests that called the mutated function in its statistics run
(``MUTANT_UNDER_TEST=stats``). A cache that an earlier test filled (a car model, an H-infinity design, a passive
lane, a split's scenarios, a test module's ``_CACHE``, a module-scoped fixture) hides that call from every later
test, whose checks then never see the mutant. So in the statistics run every test starts with empty caches and
the shared fixtures are built per test (``scope=shared_scope``). A mutant's own run starts with empty caches
once (``tests/conftest.py``), then shares them: what its tests cache was built with the mutant.

mutmut forks each mutant's run from a process that has collected the tests (``pytest --collect-only``). There
the compiled kernels (``aarb_env.kernel.linear``, not mutated) are loaded once (``warm_kernels``), so that no mutant's
run loads them from numba's disk cache again (0.7 s for the linear fidelities, 1.5 s for the nonlinear one).
"""

import os
import sys


def mutating() -> bool:
    """Whether mutmut runs this process (its statistics run or a mutant's run)."""
    return bool(os.environ.get("MUTANT_UNDER_TEST"))


def forking_for_mutmut(config) -> bool:
    """Whether this is the collection mutmut's mutant runs are forked from."""
    return "mutmut" in sys.modules and bool(config.option.collectonly)


def warm_kernels() -> None:
    """Load the compiled kernels of every fidelity into this process (one step of a two-car fleet each)."""
    import numpy as np

    from aarb_env.envs.vector import AARBVectorEnv

    for fidelity in ("design", "full", "nonlinear"):
        venv = AARBVectorEnv(num_envs=2, fidelity=fidelity)
        venv.reset(seed=0)
        venv.step(np.zeros((2, 1), dtype=np.float32))
    clear_caches()


def collecting_statistics() -> bool:
    """Whether this is mutmut's statistics run (which tests call which function)."""
    return os.environ.get("MUTANT_UNDER_TEST") == "stats"


def shared_scope(fixture_name: str, config) -> str:
    """The scope of a fixture shared by a module's tests: "module"; "function" in mutmut's statistics run."""
    return "function" if collecting_statistics() else "module"


def clear_caches() -> None:
    """Empty the process's caches of car models, designs, lanes and scenarios, and the test modules' ``_CACHE``."""
    from aarb_env.physics import car_model, simulator
    from agents.protocol import splits
    from baselines import hinf

    car_model.car_model.cache_clear()
    simulator._UNIT_LANES.clear()
    hinf._DESIGNS.clear()
    splits._CACHE.clear()
    for name, module in list(sys.modules.items()):
        if name.startswith("test_") and isinstance(getattr(module, "_CACHE", None), dict):
            module._CACHE.clear()
