"""The mutation score of ``make mutate``: mutmut's results, the mutants listed as equivalent (with their reasons)
left out, the survivors written to ``mutants/survivors.txt`` with why each is left.

    python tools/mutation_report.py     # after `mutmut run` (make mutate runs both)

Equivalent mutants are listed in ``tools/equivalent_mutants.txt``, one per line: the mutant's name, then
`` # `` and why no test can tell it from the original (e.g. a change to a default argument every caller sets).
Survivors that are not equivalent stay in the score; ``tools/surviving_mutants.txt`` gives, per glob pattern of
names (fnmatch), why no test of the unit tier kills them (e.g. only the slow tier reaches the code).
"""

from __future__ import annotations

import fnmatch
import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EQUIVALENT = ROOT / "tools" / "equivalent_mutants.txt"
SURVIVING = ROOT / "tools" / "surviving_mutants.txt"


def _listing(path: Path) -> dict[str, str]:
    """{name or pattern: reason} of a list file: ``name # reason`` per line, ``#`` lines are comments."""
    if not path.is_file():
        return {}
    out = {}
    for line in path.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, reason = line.partition(" # ")
            out[name.strip()] = reason.strip()
    return out


def equivalents() -> dict[str, str]:
    """{mutant name: reason} of the listed equivalent mutants."""
    return _listing(EQUIVALENT)


def why_left(name: str, patterns: dict[str, str]) -> str:
    """The reason a surviving mutant is left, from the first matching pattern of surviving_mutants.txt."""
    return next((reason for pattern, reason in patterns.items() if fnmatch.fnmatchcase(name, pattern)),
                "no reason given yet")


def main() -> int:
    mutmut = Path(sys.executable).with_name("mutmut")
    results = subprocess.run([str(mutmut), "results", "--all", "true"], cwd=ROOT, capture_output=True, text=True)
    status = {}
    for line in results.stdout.splitlines():
        name, sep, state = line.strip().rpartition(": ")
        if sep:
            status[name] = state
    if not status:
        print("no mutmut results: run `mutmut run` first (make mutate)", file=sys.stderr)
        return 2
    listed = equivalents()
    counts: dict[str, int] = {}
    for state in status.values():
        counts[state] = counts.get(state, 0) + 1
    alive = ("survived", "no tests")  # a mutant no test reaches survives too
    survivors = sorted(n for n, s in status.items() if s in alive and n not in listed)
    equivalent = sorted(n for n, s in status.items() if s in alive and n in listed)
    killed = counts.get("killed", 0) + counts.get("timeout", 0)
    tested = killed + sum(counts.get(s, 0) for s in alive)
    score = killed / max(tested - len(equivalent), 1)
    (ROOT / "mutants").mkdir(exist_ok=True)
    patterns = _listing(SURVIVING)
    reasons = {name: why_left(name, patterns) for name in survivors}
    (ROOT / "mutants" / "survivors.txt").write_text("".join(f"{n} # {reasons[n]}\n" for n in survivors))
    summary = {"mutants": len(status), "by_state": counts, "equivalent": len(equivalent),
               "score": score, "raw_score": killed / max(tested, 1)}
    (ROOT / "mutants" / "score.json").write_text(json.dumps(summary, indent=1))
    print(f"mutants: {len(status)} {counts}; equivalent (tools/equivalent_mutants.txt): {len(equivalent)}")
    print(f"mutation score: {score:.1%} (killed / (killed + survived + not reached - equivalent)); raw "
          f"{summary['raw_score']:.1%}; not checked: {counts.get('not checked', 0)}")
    print(f"{len(survivors)} survivors: mutants/survivors.txt (`mutmut show NAME` shows one), why they are left:")
    for reason, count in Counter(reasons.values()).most_common():
        print(f"  {count:4d}  {reason}")
    print("\n| module | mutants | killed | survived | equivalent | not checked | score |\n"
          "|---|---|---|---|---|---|---|")
    for module in sorted({name.split(".x")[0] for name in status}):
        names = [n for n in status if n.split(".x")[0] == module]
        dead = sum(status[n] in ("killed", "timeout") for n in names)
        alive_here = sum(status[n] in alive and n not in listed for n in names)
        same = sum(status[n] in alive and n in listed for n in names)
        unchecked = sum(status[n] == "not checked" for n in names)
        score_here = f"{dead / (dead + alive_here):.1%}" if dead + alive_here else "-"
        print(f"| `{module}` | {len(names)} | {dead} | {alive_here} | {same} | {unchecked} | {score_here} |")
    stale = sorted(set(listed) - set(status))
    if stale:
        print(f"listed as equivalent but not found (the code changed?): {stale[:5]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
