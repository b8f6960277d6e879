"""The kinds of value the ``aarb`` commands take, checked as they are parsed: counts, output directories, existing
run directories and storage URLs. A bad value ends the command with argparse's one-line error naming the argument,
the value and what is allowed (exit status 2); a URL is named without its password."""

from __future__ import annotations

import argparse
from pathlib import Path


def count(minimum: int = 1):
    """An argparse type: an integer >= ``minimum`` (a number of trials, seeds, workers, episodes)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: allowed: an integer >= {minimum}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value}: allowed: an integer >= {minimum}")
        return value
    parse.__name__ = f"integer >= {minimum}"
    return parse


def output_dir(text: str) -> str:
    """An argparse type: a directory to write into, created when missing - not an existing file, nor under one."""
    from agents.io import check_output_dir

    try:
        check_output_dir(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return text


def output_file(text: str) -> str:
    """An argparse type: a file to write, not a directory, in a folder that is not a file."""
    path = Path(text)
    if not text or path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a directory; allowed: a file path")
    output_dir(str(path.parent))
    return text


def run_dir(text: str) -> str:
    """An argparse type: an existing directory (a run or benchmark directory to resume)."""
    if not Path(text).is_dir():
        state = "is not a directory" if Path(text).exists() else "does not exist"
        raise argparse.ArgumentTypeError(f"{text!r} {state}; allowed: the directory of an earlier run")
    return text


def storage_url(text: str) -> str:
    """An argparse type: an Optuna storage (``agents.scale_out.studies.check_url``), named without its password."""
    from agents.errors import ConfigError
    from agents.scale_out.studies import check_url

    try:
        return check_url(text)
    except ConfigError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


storage_url.__name__ = "storage URL"

__all__ = ["count", "output_dir", "output_file", "run_dir", "storage_url"]
