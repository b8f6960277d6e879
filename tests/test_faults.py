"""Each long command killed with SIGKILL, then run again: it finishes, redoes none of the units of work it had
finished, and its outputs equal an uninterrupted run's (``tests/faults.py``; the README's matrix, with random kill
times too, is ``python tests/faults.py --seeds 3``)."""

import pytest
from faults import CASES, killed, reference

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.faults]


@pytest.mark.parametrize("name", list(CASES))
def test_a_killed_command_finishes_when_run_again_and_loses_nothing(tmp_path, name):
    """Killed as its first unit of work is written: a training resumes from that checkpoint (the same steps and
    files; other numbers), everything else gives the uninterrupted run's outputs bit for bit."""
    case = CASES[name]
    expected, _ = reference(case, tmp_path / "uninterrupted")
    result = killed(case, tmp_path / "killed", kill_after_s=None)
    assert result["lost"] == 0, result
    got = result.pop("outputs")
    assert got["shape"] == expected["shape"], result
    resumed_training = name.startswith(("aarb train", "aarb bench", "aarb sweep"))
    if not resumed_training:
        assert got == expected, result
