"""Each long command killed with SIGKILL at a seeded random moment, then run again: it finishes, redoes none of
the units of work it had finished, and its outputs equal an uninterrupted run's (``tests/faults.py``; the README's
matrix is ``python tests/faults.py --seeds 3``)."""

import pytest
from faults import CASES, killed, reference

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.faults]


@pytest.mark.parametrize("name", list(CASES))
def test_a_killed_command_finishes_when_run_again_and_loses_nothing(tmp_path, name):
    import random

    case = CASES[name]
    expected, wall_s = reference(case, tmp_path / "uninterrupted")
    kill_s = random.Random(f"{name}/ci").uniform(0.05, 0.95) * wall_s
    result = killed(case, tmp_path / "killed", kill_s)
    assert result["lost"] == 0, result
    if case.bit_equal or result["point"] in ("before the first checkpoint", "ended before the kill"):
        assert result.pop("outputs") == expected, result
    else:  # a training resumed from a checkpoint: the same steps and files, other numbers
        assert {k: result["outputs"][k] for k in ("steps", "files") if k in expected} == \
            {k: expected[k] for k in ("steps", "files") if k in expected}, result
