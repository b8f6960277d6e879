"""aarb-gym's classical controllers as the agents layer imports them: the top-level package ``baselines``, imported
here once its name is checked (``agents.check_baselines_package``). Every module of ``agents`` takes it from here:
``from agents.controllers import baselines``."""

from agents import check_baselines_package

check_baselines_package()  # before the import below: a foreign package of that name fails clearly
import baselines  # noqa: E402 - after the check above, which a foreign `baselines` must fail first

__all__ = ["baselines"]
