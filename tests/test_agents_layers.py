"""The agents package in layers: no import cycle between its modules (lazy imports inside functions count), and
no class of ours shadows one of stable-baselines3's by name."""

import ast
from pathlib import Path

from stable_baselines3.common import callbacks as sb3_callbacks

from agents.callbacks import ManifestCheckpointCallback

AGENTS = Path(__file__).resolve().parents[1] / "agents"


def _imports(path: Path) -> set[str]:
    """The agents modules a file imports, anywhere in it."""
    modules = {p.stem for p in AGENTS.glob("*.py")}
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "agents" and len(parts) > 1 and parts[1] in modules:
                found.add(parts[1])
    return found - {path.stem}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}

    def visit(node, trail):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return trail + [node, nxt]
            if nxt not in state:
                found = visit(nxt, trail + [node])
                if found:
                    return found
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state:
            found = visit(start, [])
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) is not None
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_the_agents_modules_import_each_other_without_a_cycle():
    graph = {p.stem: _imports(p) for p in AGENTS.glob("*.py") if p.stem != "__init__"}
    assert graph["train"] >= {"callbacks", "io"} and "train" not in graph["callbacks"]
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_no_class_of_ours_shadows_a_stable_baselines3_callback():
    ours = {node.name for p in AGENTS.glob("*.py") for node in ast.walk(ast.parse(p.read_text()))
            if isinstance(node, ast.ClassDef)}
    theirs = {name for name in dir(sb3_callbacks) if isinstance(getattr(sb3_callbacks, name), type)}
    assert not ours & theirs, sorted(ours & theirs)
    assert issubclass(ManifestCheckpointCallback, sb3_callbacks.CheckpointCallback)
