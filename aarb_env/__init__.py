"""aarb-gym: the physics of a car steered by its active anti-roll bars, and its Gymnasium environments.

Importing the package registers the environment IDs (``ENV_IDS``) and nothing heavier: the names below are
imported from their rooms at first use (``aarb_env.faces``), so ``import aarb_env`` loads neither numba nor
python-control nor matplotlib.

Rooms, from the bottom up: ``kernel`` (the compiled step), ``physics`` (vehicle -> plant -> simulator),
``episode`` (config, observation, reward, termination, the fleet), ``optimal`` (the clairvoyant floor),
``envs`` (the Gymnasium envs), ``analysis`` (the plant and K&C analysis); beside them ``registration`` (the IDs),
``plotting`` (the one figure recipe) and ``faces``."""

from aarb_env.faces import lazy_exports
from aarb_env.registration import ENV_IDS, register_envs

__version__ = "0.4.0"

register_envs()

__getattr__, __dir__, _lazy = lazy_exports(__name__, {
    "envs": ["AARBEnv", "AARBVectorEnv", "DesignSpec", "run_episode", "run_episodes"],
    "episode": ["EnvConfig", "make_config"],
    "physics": ["FIDELITIES", "KINEMATIC_SETUPS", "SCENARIOS", "VEHICLES", "Scenario", "VehicleParams", "full_model",
                "make_scenario", "preset", "reduced_model"],
    "optimal": ["Oracle"],
})
__all__ = ["ENV_IDS", "__version__", "register_envs", *_lazy]
