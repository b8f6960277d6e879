"""The experiment configs and benchmark suites shipped with aarb-gym: the repository's ``configs/`` folder,
installed as the package ``aarb_configs`` (pyproject.toml) and found by name, so that ``aarb train
ppo_mixed_in_loop`` and ``aarb bench`` work from a wheel as from a clone. Files named ``base_*.yaml`` are
bases: partial configs that others inherit with ``base:`` (``agents.config.files``), not trained alone."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from agents.errors import ConfigError

SUFFIX = ".yaml"
BASE_PREFIX = "base_"


def shipped_dir() -> Path:
    """The folder of the shipped YAML files (a real directory: wheels install unpacked; an editable install
    maps the package onto the clone's configs/)."""
    return Path(str(files("aarb_configs")))


def shipped_names() -> list[str]:
    """The shipped files' names without the .yaml suffix, sorted."""
    return sorted(p.stem for p in shipped_dir().iterdir() if p.suffix == SUFFIX)


def is_base(name: str) -> bool:
    """Whether the shipped file ``name`` is a base (a partial config other configs inherit)."""
    return name.startswith(BASE_PREFIX)


def shipped_file(name: str | Path) -> Path | None:
    """The shipped file of that name (``ppo_bump`` or ``ppo_bump.yaml``; never a path with folders), or None."""
    path = Path(name)
    stem = path.name[:-len(SUFFIX)] if path.name.endswith(SUFFIX) else path.name
    if path.parent == Path(".") and stem in shipped_names():
        return shipped_dir() / f"{stem}{SUFFIX}"
    return None


def resolve(name_or_path: str | Path, what: str = "config") -> Path:
    """A file path that exists wins; otherwise a shipped file by name (``ppo_bump`` or ``ppo_bump.yaml``);
    otherwise ConfigError naming what was given and the shipped names."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = shipped_file(path)
    if shipped is not None:
        return shipped
    raise ConfigError(f"{name_or_path}: no such {what} file, and no shipped {what} of that name; "
                      f"shipped: {shipped_names()} (`aarb configs`)")


SWEEPS = "sweeps"


def resolve_space(name_or_path: str | Path) -> Path:
    """A search-space file: a path that exists, or a shipped one by name (``configs/sweeps/<name>.yaml``)."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    stem = path.name[:-len(SUFFIX)] if path.name.endswith(SUFFIX) else path.name
    folder = shipped_dir() / SWEEPS
    shipped = sorted(p.stem for p in folder.glob(f"*{SUFFIX}")) if folder.is_dir() else []
    if path.parent in (Path("."), Path(SWEEPS)) and stem in shipped:
        return folder / f"{stem}{SUFFIX}"
    raise ConfigError(f"{name_or_path}: no such search-space file, and no shipped one of that name; shipped: "
                      f"{shipped} (configs/sweeps/)")


def description(path: str | Path) -> str:
    """A shipped file's one-line description: the text of its first comment line."""
    for line in Path(path).read_text().splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").strip()
        if line.strip():
            break
    return ""


def default_benchmark() -> Path:
    """The shipped benchmark: what ``aarb bench`` and ``aarb eval`` use by default."""
    return shipped_dir() / f"benchmark{SUFFIX}"
