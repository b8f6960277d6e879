"""Learning, evaluation and the ``aarb`` command line (torch and stable-baselines3 live here).

Rooms, from the bottom up: the shared plumbing at the top level (``io``, ``errors``, ``pool``, ``envspec``,
``algorithms``, ``controllers``), ``protocol`` (splits, scores, statistics, tables, figures, reports), ``config``
(experiment configs and the shipped files), ``training``, ``evaluation``, ``bench``, ``scale_out`` (Optuna sweeps
and the distributed benchmark), ``reproduce`` (the thesis's claims) and ``cli``."""

from importlib.util import find_spec
from pathlib import Path


def check_baselines_package() -> None:
    """aarb-gym's controllers are the top-level package ``baselines``, the name OpenAI Baselines also installs:
    installed into one environment, the two overwrite each other's files. Fail clearly, without importing it."""
    spec = find_spec("baselines")
    init = Path(spec.origin) if spec is not None and spec.origin else None
    if init is None or not (init.parent / "passive.py").is_file() or "def make(" not in init.read_text():
        where = init.parent if init is not None else "nowhere"
        raise ImportError(f"the 'baselines' package found at {where} is not aarb-gym's controllers (OpenAI Baselines "
                          "installs a package of the same name, and each overwrites the other's files): install "
                          "aarb-gym in a virtual environment of its own (python -m venv ...), or 'pip uninstall "
                          "baselines aarb-gym' there and reinstall aarb-gym")


__all__ = ["check_baselines_package"]
