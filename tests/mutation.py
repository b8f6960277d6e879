"""Test isolation under mutmut (``make mutate``; it names the mutant under test in ``MUTANT_UNDER_TEST``).

mutmut runs a mutant against the tests that called the mutated function in its statistics run
(``MUTANT_UNDER_TEST=stats``). A cache that an earlier test filled (a car model, an H-infinity design, a passive
lane, a split's scenarios, a test module's ``_CACHE``, a module-scoped fixture) hides that call from every later
test, whose checks then never see the mutant. So in the statistics run every test starts with empty caches and
the shared fixtures are built per test (``scope=shared_scope``). A mutant's own run starts with empty caches
once (``tests/conftest.py``), then shares them: what its tests cache was built with the mutant.

mutmut forks each mutant's run from a process that has collected the tests (``pytest --collect-only``). There
the compiled kernels (``aarb_env.kernel.linear``, not mutated) are loaded once (``warm_kernels``), so that no mutant's
run loads them from numba's disk cache again (0.7 s for the linear fidelities, 1.5 s for the nonlinear one), and the
H-infinity designs of the unit tier's plants are synthesised once, unmutated (``warm_designs``). They are kept by
the generalised plant's matrices (``baselines.hinf._DESIGNS``): a mutant that changes P (the weights, the design
model, the physics) misses them and synthesises its own P; a mutant of the synthesis itself
(``SYNTHESIS_FUNCTIONS``, what runs between the key and the design) starts with none.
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


SYNTHESIS_FUNCTIONS = ("_designed", "synthesise", "sb10ad_controller", "minimal_gamma", "robustness_checks")
"""The functions of ``baselines.hinf`` that make a design from its key, P's matrices
(``tests/test_hinf.py::test_the_synthesis_runs_no_other_project_function`` checks the list)."""


def warm_designs() -> None:
    """Synthesise the H-infinity designs of ``tests/test_hinf.py``'s tunings and of the bump env's default."""
    import gymnasium as gym
    from test_hinf import TUNINGS

    import aarb_env  # noqa: F401  (registers the env IDs)
    from aarb_env.envs.env import AARBEnv
    from baselines.hinf import HInf

    for driver, setup, weighting in TUNINGS:
        HInf(gym.make("AARB/Bank-v2", driver=driver, setup=setup), weighting=weighting)
    env = AARBEnv(scenario="bump", driver="in_loop", setup="setup1", preview_s=1.0)
    for scale in (1.0, 0.5):
        HInf(env, performance_weight_scale=scale)
    clear_caches(designs=False)


def keeps_designs() -> bool:
    """Whether a mutant's run may share the designs synthesised without it (the mutant is not in the synthesis)."""
    name = os.environ.get("MUTANT_UNDER_TEST", "")
    return not any(name.startswith(f"baselines.hinf.x_{f}__mutmut_") for f in SYNTHESIS_FUNCTIONS)


def collecting_statistics() -> bool:
    """Whether this is mutmut's statistics run (which tests call which function)."""
    return os.environ.get("MUTANT_UNDER_TEST") == "stats"


def shared_scope(fixture_name: str, config) -> str:
    """The scope of a fixture shared by a module's tests: "module"; "function" in mutmut's statistics run."""
    return "function" if collecting_statistics() else "module"


def clear_caches(designs: bool = True) -> None:
    """Empty the process's caches of car models, lanes and scenarios, the test modules' ``_CACHE`` and (with
    ``designs``) the H-infinity designs."""
    from aarb_env.physics import car_model, simulator
    from agents.protocol import splits
    from baselines import hinf

    car_model.car_model.cache_clear()
    simulator._UNIT_LANES.clear()
    if designs:
        hinf._DESIGNS.clear()
    splits._CACHE.clear()
    for name, module in list(sys.modules.items()):
        if name.startswith("test_") and isinstance(getattr(module, "_CACHE", None), dict):
            module._CACHE.clear()
