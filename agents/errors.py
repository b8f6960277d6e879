"""The agents layer's error for an input file that does not validate (configs, suites, benchmarks)."""


class ConfigError(ValueError):
    """A config that does not validate; the message names the file and the key path."""
