"""The one coverage line of ``make test``: lines and branches of aarb_env, baselines and agents run in the test
process, from the ``.coverage`` data pytest-cov wrote (``coverage json``)."""

import json
import subprocess
import sys
import tempfile
from pathlib import Path


def main() -> int:
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "coverage.json"
        subprocess.run([sys.executable, "-m", "coverage", "json", "-q", "-o", str(out)], check=True)
        totals = json.loads(out.read_text())["totals"]
    lines = totals["covered_lines"] / max(totals["num_statements"], 1)
    branches = totals["covered_branches"] / max(totals["num_branches"], 1)
    print(f"coverage of aarb_env, baselines, agents in the test process: lines {lines:.1%} "
          f"({totals['covered_lines']}/{totals['num_statements']}), branches {branches:.1%} "
          f"({totals['covered_branches']}/{totals['num_branches']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
