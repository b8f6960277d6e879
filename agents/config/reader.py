"""Reading one mapping of an input file (a config, a suite, a benchmark, a search space) with every error naming
the file, the key path and what is allowed (``ConfigError``)."""

from __future__ import annotations

import math

from agents.errors import ConfigError


class Reader:
    """Reads one mapping of the config, naming the file and key path in every error."""

    def __init__(self, source: str, data, path: str = ""):
        self.source, self.path = source, path
        if not isinstance(data, dict):
            self.fail(path or "<top level>", f"must be a mapping, got {type(data).__name__}")
        self.data = data

    def fail(self, key: str, message: str):
        raise ConfigError(f"{self.source}: {key}: {message}")

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def known(self, allowed) -> None:
        unknown = sorted(set(self.data) - set(allowed))
        if unknown:
            self.fail(self.key(unknown[0]), f"unknown key; allowed: {sorted(allowed)}")

    def get(self, name, kind, default=None, low=None, high=None, choices=None, required=False):
        if name not in self.data:
            if required:
                self.fail(self.key(name), "missing (required)")
            return default
        return self.check(self.key(name), self.data[name], kind, low, high, choices)

    def check(self, key, value, kind, low=None, high=None, choices=None):
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if isinstance(value, str) and float in kinds and str not in kinds:
            try:  # YAML 1.1 reads 1e-4 (no dot) as a string
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, bool) and bool not in kinds:
            self.fail(key, f"must be {' or '.join(k.__name__ for k in kinds)}, got a boolean")
        if not isinstance(value, kinds):
            if float in kinds and isinstance(value, int):
                value = float(value)
            else:
                self.fail(key, f"must be {' or '.join(k.__name__ for k in kinds)}, "
                               f"got {type(value).__name__} {value!r}")
        if isinstance(value, (int, float)) and not isinstance(value, bool) and low is not None:
            if not (math.isfinite(value) and low <= value <= high):
                self.fail(key, f"{value!r} is out of range; allowed [{low}, {high}]")
        if choices is not None and value not in choices:
            self.fail(key, f"{value!r} is not allowed; allowed: {list(choices)}")
        return value

    def sub(self, name) -> Reader:
        return Reader(self.source, self.data.get(name, {}), self.key(name))
