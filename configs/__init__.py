"""The shipped experiment configs and benchmark suites (YAML files beside this one). Installed as the package
``aarb_configs`` (see pyproject.toml), read with importlib.resources by ``agents.config.shipped``."""
