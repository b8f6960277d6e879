"""Test isolation under mutmut (``make mutate``, which sets ``MUTANT_UNDER_TEST``).

mutmut runs a mutant against the tests that called the mutated function in its statistics run. A cache that an
earlier test filled (a car model, an H-infinity design, a passive lane, a split's scenarios, a test module's
``_CACHE``, a module-scoped fixture) hides that call from every later test, whose checks then never see the
mutant. Under mutmut every test therefore starts with empty caches (``tests/conftest.py``) and the shared
fixtures are built per test (``scope=shared_scope``).
"""

import os
import sys

MUTATING = bool(os.environ.get("MUTANT_UNDER_TEST"))


def shared_scope(fixture_name: str, config) -> str:
    """The scope of a fixture shared by a module's tests: "module", and "function" under mutmut."""
    return "function" if MUTATING else "module"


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
