"""The ``aarb`` command line run in the test's process: its exit status and what it printed."""

from agents.cli import main


def run_cli(capsys, *argv) -> tuple[int, str]:
    """(exit status, stdout + stderr) of ``aarb ARGV`` (argparse's exits included); ``capsys``: pytest's fixture."""
    try:
        status = main(list(argv))
    except SystemExit as exit_:
        status = exit_.code
    out = capsys.readouterr()
    return status, out.out + out.err
