"""Test isolation under mutmut (``make mutate``; it names the mutant under test in ``MUTANT_UNDER_TEST``).

mutmut runs a mutant against the tests that called the mutated function in its statistics run
(``MUTANT_UNDER_TEST=stats``). A cache that an earlier test filled (a car model, an H-infinity design, a passive
lane, a split's scenarios, a test module's ``_CACHE``, a module-scoped fixture) hides that call from every later
test, whose checks then never see the mutant. So in the statistics run every test starts with empty caches and
the shared fixtures are built per test (``scope=shared_scope``). A mutant's own run starts with empty caches
once (``tests/conftest.py``), then shares them: what its tests cache was built with the mutant.
"""

import os
import sys


def mutating() -> bool:
    """Whether mutmut runs this process (its statistics run or a mutant's run)."""
    return bool(os.environ.get("MUTANT_UNDER_TEST"))


def collecting_statistics() -> bool:
    """Whether this is mutmut's statistics run (which tests call which function)."""
    return os.environ.get("MUTANT_UNDER_TEST") == "stats"


def shared_scope(fixture_name: str, config) -> str:
    """The scope of a fixture shared by a module's tests: "module"; "function" in mutmut's statistics run."""
    return "function" if collecting_statistics() else "module"


def clear_caches() -> None:
    """Empty the process's caches of car models, designs, lanes and scenarios, and the test modules' ``_CACHE``."""
    from aarb_env import car_model, simulator
    from agents import splits
    from baselines import hinf

    car_model.car_model.cache_clear()
    simulator._UNIT_LANES.clear()
    hinf._DESIGNS.clear()
    splits._CACHE.clear()
    for name, module in list(sys.modules.items()):
        if name.startswith("test_") and isinstance(getattr(module, "_CACHE", None), dict):
            module._CACHE.clear()
