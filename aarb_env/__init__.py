"""aarb-gym: the physics of a car steered by its active anti-roll bars, and its Gymnasium environments.

Importing the package registers the environment IDs (``aarb_env.registration.ENV_IDS``)."""

__version__ = "0.1.0"

from aarb_env.registration import ENV_IDS, register_envs  # noqa: E402

register_envs()

__all__ = ["ENV_IDS", "register_envs", "__version__"]
