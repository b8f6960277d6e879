"""Fault injection: each long command killed with SIGKILL at a random moment, then run again until it finishes;
its outputs compared with an uninterrupted run's, and the units of work it had finished counted when the second run
did them again (lost).

``python tests/faults.py [--seeds N] [--only NAME ...]`` prints the matrix (command x kill point -> finished,
outputs, finished units redone) that the README shows; ``tests/test_faults.py`` kills each command once, as its
first unit of work is written.

Kill times: N drawn uniformly over 5-95 % of the uninterrupted run's wall time (seeded by command and seed), so
that they fall in the set-up, a unit of work, between two or in the report; and one as the first unit of work (a
checkpoint, a cell, a trial's checkpoint) appears. The kill point names what the killed run had written by then.
Outputs: "bit-identical" to the uninterrupted run's (results rows and results.csv, reproduction rows, a training's
final policy weights; timings left out), or "same rows, other numbers" when a training resumed from a checkpoint
(the episodes in flight start again on resume, so its numbers are not an uninterrupted run's).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import signal
import subprocess
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

from distributed import aarb, output, write_benchmark, write_sweep_files

from agents.io import SEAL

TINY_TRAIN = ["--set=total_timesteps=2048", "--set=num_envs=8", "--set=algo.n_steps=64", "--set=algo.batch_size=256",
              "--set=algo.n_epochs=2", "--set=checkpoint_every_steps=512", "--set=eval.every_steps=1024",
              "--set=eval.scenarios=[bump]", "--set=eval.baselines=[passive]", "--set=eval.figure_scenario=bump",
              "--set=eval.validation_episodes=2"]
TINY_SAC = ["--set=total_timesteps=768", "--set=num_envs=4", "--set=algo.learning_starts=256",
            "--set=algo.batch_size=64", "--set=checkpoint_every_steps=256", "--set=eval.every_steps=512",
            "--set=eval.scenarios=[bump]", "--set=eval.baselines=[passive]", "--set=eval.figure_scenario=bump",
            "--set=eval.validation_episodes=2"]
TINY_DAGGER = ["--set=total_timesteps=1200", "--set=num_envs=4", "--set=algo.rollout_steps=100", "--set=algo.epochs=2",
               "--set=algo.batch_size=256", "--set=eval.every_steps=400", "--set=eval.scenarios=[bump]",
               "--set=eval.baselines=[passive]", "--set=eval.figure_scenario=bump", "--set=eval.validation_episodes=2"]
EVAL = ["eval", "--scenarios", "bump", "bank", "--setups", "setup1", "--drivers", "hands_off", "in_loop",
        "--fidelities", "design", "--seeds", "2", "--heldout", "2", "--workers", "1", "--policies", "passive", "lqr",
        "lqi", "clairvoyant"]


def finish(args: list[str], cwd: Path) -> str:
    """The output of ``aarb ARGS`` run in ``cwd``, which must succeed."""
    process = aarb(*args, cwd=cwd)
    text = output(process, timeout=900)
    assert process.returncode == 0, f"aarb {' '.join(args)} failed:\n{text[-3000:]}"
    return text


def glob_any(folder: Path, pattern: str) -> bool:
    return any(folder.glob(pattern))


def mtimes(paths) -> dict:
    return {str(p): p.stat().st_mtime_ns for p in paths if p.is_file()}


@dataclass
class Case:
    """A command, how it is run again after a kill, what of its outputs must equal, and its finished units."""

    name: str
    prepare: object  # (work dir) -> the command's arguments
    again: object = None  # (work dir, arguments) -> the arguments of the run after the kill (default: the same)
    outputs: object = None  # (work dir) -> {name: comparable content}
    units: object = None  # (work dir) -> [paths of finished units of work]
    phase: object = None  # (work dir) -> what the run had written when it was killed
    first_unit: str = ""  # the glob of the first finished unit: the targeted kill comes as it appears


def _one(folder: Path, pattern: str) -> Path | None:
    found = sorted(folder.glob(pattern))
    return found[0] if found else None


def _rows(path: Path) -> list:
    return json.loads(path.read_text())["rows"]


def _sealed(folder: Path) -> list:
    """The cells of an evaluation that are finished: their checksum written after them (``agents.io.SEAL``)."""
    return sorted(p for p in folder.glob("*.pkl") if p.with_name(p.name + SEAL).is_file())


def _weights(model_zip: Path) -> str:
    """The sha256 of a stable-baselines3 model's policy weights (their values, in the state dict's order)."""
    import io

    import torch

    with zipfile.ZipFile(model_zip) as archive:
        state = torch.load(io.BytesIO(archive.read("policy.pth")), map_location="cpu", weights_only=True)
    digest = hashlib.sha256()
    for name, tensor in state.items():
        digest.update(name.encode() + tensor.numpy().tobytes())
    return digest.hexdigest()


def _keys(rows: list) -> list:
    """What identifies each row (policy, cell, seeds, status), not its numbers."""
    return [[row[k] for k in ("policy", "scenario", "setup", "driver", "fidelity", "seed", "train_seed", "status")]
            for row in rows]


# --- the commands --------------------------------------------------------------------------------------------

def _train_case(name: str, config: str, overrides: list[str]) -> Case:
    def prepare(work: Path) -> list[str]:
        return ["train", config, *overrides, f"--set=output_dir={work / 'runs'}", "--set=seed=3"]

    def again(work: Path, args: list[str]) -> list[str]:
        run = _one(work / "runs", "*/checkpoints/latest.json")
        return ["train", "--resume", str(run.parents[1])] if run else args  # killed before its first checkpoint

    def outputs(work: Path) -> dict:
        runs = [p.parent for p in (work / "runs").glob("*/summary.json")]
        assert len(runs) >= 1
        done = runs[0] if len(runs) == 1 else max(runs, key=lambda p: p.stat().st_mtime)
        files = sorted(str(p.relative_to(done)) for p in done.rglob("*") if p.is_file()
                       and not p.name.startswith(("events.", "train.log")) and "checkpoints" not in p.parts)
        weights = _weights(done / "final" / "model.zip")
        return {"exact": weights, "shape": {"steps": json.loads((done / "summary.json").read_text())["steps"],
                                            "files": files}}

    def phase(work: Path) -> str:
        run = _one(work / "runs", "*/checkpoints/latest.json")
        if run is None:
            return "before the first checkpoint"
        steps = json.loads(run.read_text())["steps"]
        return "after the last checkpoint" if _one(work / "runs", "*/summary.json") else f"after checkpoint {steps}"

    def units(work: Path) -> list:
        return sorted((work / "runs").glob("*/checkpoints/model_*_steps.zip"))

    return Case(name, prepare, again, outputs, units, phase, first_unit="runs/*/checkpoints/latest.json")


def _eval_case() -> Case:
    def prepare(work: Path) -> list[str]:
        return [*EVAL, "--out-dir", str(work / "eval")]

    def outputs(work: Path) -> dict:
        out = work / "eval"
        rows = _rows(out / "results.json")
        return {"exact": [(out / "results.csv").read_text(), rows], "shape": _keys(rows)}

    def units(work: Path) -> list:
        return _sealed(work / "eval" / "cells")

    def phase(work: Path) -> str:
        cells = len(units(work))
        return "report" if cells == 8 else f"{cells} of 8 cells"

    return Case("aarb eval", prepare, None, outputs, units, phase, first_unit="eval/cells/*.pkl.sha256")


def _bench_case() -> Case:
    def prepare(work: Path) -> list[str]:
        return ["bench", str(write_benchmark(work)), "--output-dir", str(work / "runs")]

    def again(work: Path, args: list[str]) -> list[str]:
        bench = _one(work / "runs", "bench-*/benchmark.yaml")
        return ["bench", "--resume", str(bench.parent)] if bench else args

    def outputs(work: Path) -> dict:
        bench = _one(work / "runs", "bench-*/results.json").parent
        rows = _rows(bench / "results.json")
        baselines = [row for row in rows if row["train_seed"] is None]
        return {"exact": [(bench / "results.csv").read_text(), rows], "shape": [_keys(rows), baselines]}

    def units(work: Path) -> list:
        bench = _one(work / "runs", "bench-*")
        if bench is None:
            return []
        return sorted([*bench.glob("train/*/summary.json"), *bench.glob("tuning.json"), *_sealed(bench / "cells")])

    def phase(work: Path) -> str:
        bench = _one(work / "runs", "bench-*")
        if bench is None:
            return "set-up"
        trained = len(list(bench.glob("train/*/summary.json")))
        if trained < 2:
            return f"training ({trained} of 2 done)"
        if not (bench / "tuning.json").is_file():
            return "tuning"
        cells = len(_sealed(bench / "cells"))
        return f"cells ({cells} of 2)" if cells < 2 else "report"

    return Case("aarb bench", prepare, again, outputs, units, phase,
                first_unit="runs/bench-*/train/*/checkpoints/latest.json")


def _sweep_case() -> Case:
    def prepare(work: Path) -> list[str]:
        config, space = write_sweep_files(work, steps=1024)
        return ["sweep", str(config), "--space", str(space), "--trials", "2", "--study", "faults",
                "--storage", f"journal:{work / 'optuna.journal'}"]

    def again(work: Path, args: list[str]) -> list[str]:
        return [a for a in args if a not in ("--trials", "2")] if (work / "optuna.journal").exists() else args

    def outputs(work: Path) -> dict:
        out = finish(["sweep", "--status", "--study", "faults", "--storage", f"journal:{work / 'optuna.journal'}"],
                     work)
        return {"exact": out.count("COMPLETE"), "shape": out.count("COMPLETE")}

    def units(work: Path) -> list:
        return sorted(work.glob("runs/sweep-*/trial-*/seed-*/summary.json"))

    def phase(work: Path) -> str:
        return f"{len(units(work))} of 2 trials done"

    return Case("aarb sweep", prepare, again, outputs, units, phase,
                first_unit="runs/sweep-*/trial-*/seed-*/checkpoints/latest.json")


def _reproduce_case() -> Case:
    def prepare(work: Path) -> list[str]:
        return ["reproduce", "--cases", "5.1.2", "--fidelity", "design", "--no-figures", "--out-dir",
                str(work / "reproduce")]

    def outputs(work: Path) -> dict:
        document = json.loads((work / "reproduce" / "reproduction.json").read_text())
        return {"exact": [document["rows"], document.get("checks")], "shape": len(document["rows"])}

    def phase(work: Path) -> str:
        return "report" if (work / "reproduce" / "reproduction.md").exists() else "computing"

    return Case("aarb reproduce", prepare, None, outputs, None, phase, first_unit="reproduce/.aarb.lock")


CASES = {case.name: case for case in [
    _train_case("aarb train (PPO)", "ppo_bump", TINY_TRAIN),
    _train_case("aarb train (SAC)", "sac_mixed_hands_off", TINY_SAC),
    _train_case("aarb train (DAgger)", "dagger_preview_hands_off", TINY_DAGGER),
    _eval_case(), _bench_case(), _sweep_case(), _reproduce_case()]}


# --- the experiment ------------------------------------------------------------------------------------------

def reference(case: Case, work: Path) -> tuple[dict, float]:
    """The uninterrupted run's outputs and wall time."""
    work.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    finish(case.prepare(work), work)
    return case.outputs(work), time.perf_counter() - start


def killed(case: Case, work: Path, kill_after_s: float | None = None) -> dict:
    """Run, SIGKILL after ``kill_after_s`` (None: as soon as the case's first unit of work is written), run again
    until done; what happened."""
    work.mkdir(parents=True, exist_ok=True)
    args = case.prepare(work)
    start = time.perf_counter()
    process = aarb(*args, cwd=work)
    ended = False
    if kill_after_s is None:
        while process.poll() is None and not glob_any(work, case.first_unit):
            time.sleep(0.02)
        kill_after_s = time.perf_counter() - start
    try:
        process.wait(timeout=max(0.0, kill_after_s - (time.perf_counter() - start)))
        ended = True  # finished before the kill
    except subprocess.TimeoutExpired:
        os.kill(process.pid, signal.SIGKILL)
    output(process, timeout=900)
    point = "ended before the kill" if ended else case.phase(work)
    before = mtimes(case.units(work)) if case.units else {}
    runs, text = 0, ""
    while runs < 3:  # a kill in the set-up can leave nothing to resume: the command is given again
        runs += 1
        process = aarb(*(case.again(work, args) if case.again else args), cwd=work)
        text = output(process, timeout=900)
        if process.returncode == 0:
            break
    else:
        raise AssertionError(f"{case.name}: not finished after 3 runs following a kill at {kill_after_s:.1f} s:\n"
                             f"{text[-3000:]}")
    after = mtimes(case.units(work)) if case.units else {}
    lost = sum(1 for path, stamp in before.items() if after.get(path) != stamp)
    return {"kill_s": round(kill_after_s, 2), "point": point, "runs_after": runs, "lost": lost,
            "outputs": case.outputs(work)}


def matrix(names: list[str], seeds: int, root: Path, log=print) -> list[dict]:
    rows = []
    for name in names:
        case = CASES[name]
        expected, wall_s = reference(case, root / f"{len(rows)}-ref")
        log(f"{name}: uninterrupted {wall_s:.1f} s")
        for seed in range(seeds + 1):  # the last: as the first unit of work is written
            kill = random.Random(f"{name}/{seed}").uniform(0.05, 0.95) * wall_s if seed < seeds else None
            result = killed(case, root / f"{len(rows)}-{seed}", kill)
            result.update(command=name, seed=seed if kill is not None else "first unit", wall_s=round(wall_s, 1),
                          outcome=outcome(expected, result.pop("outputs")))
            which = f"seed {seed}" if kill is not None else "first unit"
            log(f"  {which}: killed at {result['kill_s']} s ({result['point']}): finished after "
                f"{result['runs_after']} run(s); outputs {result['outcome']}; finished units redone {result['lost']}")
            rows.append(result)
    return rows


def outcome(expected: dict, got: dict) -> str:
    """How a resumed run's outputs compare with the uninterrupted run's."""
    if got == expected:
        return "bit-identical"
    if got["shape"] == expected["shape"]:
        return "same rows, other numbers (a training resumed from a checkpoint)"
    return "DIFFERENT"


def markdown(rows: list[dict]) -> str:
    """The matrix: one row per kill."""
    lines = ["| command | uninterrupted [s] | kill | killed at [s] | kill point | outputs | finished units redone |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        kill = f"random, seed {r['seed']}" if isinstance(r["seed"], int) else "as the first unit is written"
        lines.append(f"| {r['command']} | {r['wall_s']} | {kill} | {r['kill_s']} | {r['point']} | {r['outcome']} | "
                     f"{r['lost']} |")
    return "\n".join(lines)


def summary(rows: list[dict]) -> str:
    """The matrix per command: kills, where they fell, how the outputs compared, units redone."""
    lines = ["| command | kills | kill points | outputs bit-identical | other numbers (training resumed) | "
             "finished units redone |", "|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r["command"] for r in rows):
        mine = [r for r in rows if r["command"] == name]
        points = "; ".join(dict.fromkeys(r["point"] for r in mine))
        same = sum(r["outcome"] == "bit-identical" for r in mine)
        other = sum(r["outcome"].startswith("same rows") for r in mine)
        lines.append(f"| {name} | {len(mine)} | {points} | {same} | {other} | {sum(r['lost'] for r in mine)} |")
    return "\n".join(lines)


if __name__ == "__main__":
    import tempfile

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--only", nargs="+", choices=sorted(CASES), default=list(CASES))
    parser.add_argument("--json", help="write the rows here")
    parser.add_argument("--from-json", nargs="+", metavar="JSON", help="print the tables of earlier runs' rows")
    options = parser.parse_args()
    if options.from_json:
        found = [row for path in options.from_json for row in json.loads(Path(path).read_text())]
    else:
        with tempfile.TemporaryDirectory() as folder:
            found = matrix(options.only, options.seeds, Path(folder))
    print(summary(found), markdown(found), sep="\n\n")
    if options.json:
        Path(options.json).write_text(json.dumps(found, indent=1))
