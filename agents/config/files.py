"""Config files: YAML read, ``base:`` inheritance and ``key.path=value`` overrides, before validation.

``base: FILE`` (top level) names a config whose mapping this file's is deep-merged over: mappings merge key
by key, anything else (lists, numbers, strings, null) replaces. FILE is a path relative to the file that
names it or, when no such file exists, a shipped config's name (``agents.config.shipped``); bases may have bases.
A missing base or a cycle raises ConfigError naming the file.
"""

from __future__ import annotations

import copy
from pathlib import Path

import yaml

from agents.config.shipped import shipped_file, shipped_names
from agents.errors import ConfigError

BASE_KEY = "base"


def read_yaml(path: str | Path, what: str = "config"):
    """A YAML file's content (an empty file reads {}); a missing file or bad YAML raises ConfigError."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such {what} file")
    try:
        return yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as error:
        raise ConfigError(f"{path}: not valid YAML ({error})") from None


def deep_merge(base: dict, over: dict) -> dict:
    """A new mapping: ``over`` on ``base``, mappings merged recursively, other values replaced."""
    merged = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _base_path(path: Path, base) -> Path:
    if not isinstance(base, str) or not base.strip():
        raise ConfigError(f"{path}: {BASE_KEY}: {base!r}; allowed: a config file's path (relative to this file) "
                          f"or a shipped config's name")
    beside = path.parent / base
    if beside.is_file():
        return beside
    shipped = shipped_file(base)
    if shipped is not None:
        return shipped
    raise ConfigError(f"{path}: {BASE_KEY}: {base!r}: no such file ({beside}) and no shipped config of that name; "
                      f"shipped: {shipped_names()}")


def read_config(path: str | Path, what: str = "config", _chain: tuple = ()) -> dict:
    """A config file's mapping with its ``base:`` chain merged in (the ``base`` key removed)."""
    path = Path(path)
    data = read_yaml(path, what)
    if not isinstance(data, dict) or BASE_KEY not in data:
        return data
    chain = _chain + (path.resolve(),)
    base = _base_path(path, data[BASE_KEY])
    if base.resolve() in chain:
        loop = " -> ".join(str(p) for p in chain + (base.resolve(),))
        raise ConfigError(f"{path}: {BASE_KEY}: {data[BASE_KEY]!r} makes a cycle ({loop})")
    parent = read_config(base, what, chain)
    if not isinstance(parent, dict):
        raise ConfigError(f"{base}: must be a mapping to serve as the base of {path}, got {type(parent).__name__}")
    return deep_merge(parent, {k: v for k, v in data.items() if k != BASE_KEY})


def set_key_path(data: dict, path: str, value, source: str) -> None:
    """``data[a][b][c] = value`` for ``path`` 'a.b.c' (in place; missing mappings are created)."""
    keys = path.strip().split(".")
    node = data
    for key in keys[:-1]:
        node = node.setdefault(key, {})
        if not isinstance(node, dict):
            raise ConfigError(f"{source}: set {path}: {key!r} is not a mapping")
    node[keys[-1]] = value


def apply_overrides(data: dict, overrides: list[str], source: str) -> dict:
    """``key.path=value`` overrides (value parsed by yaml.safe_load) applied to a copy of the mapping."""
    data = copy.deepcopy(data)
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"{source}: --set {item!r}: expected key.path=value")
        path, raw = item.split("=", 1)
        try:
            value = yaml.safe_load(raw)
        except yaml.YAMLError as error:
            raise ConfigError(f"{source}: --set {path}: value {raw!r} is not valid YAML ({error})") from None
        set_key_path(data, path, value, source)
    return data
