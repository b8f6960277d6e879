"""The packages in rooms: no import cycle between modules (lazy imports inside functions count), no room imports
a room above it, no module imports a ``_private`` name of another room, and no class of ours shadows one of
stable-baselines3's by name."""

import ast
from pathlib import Path

from stable_baselines3.common import callbacks as sb3_callbacks

from agents.training import ManifestCheckpointCallback

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("aarb_env", "baselines", "agents")
ROOMS = ("aarb_env.base", "aarb_env.kernel", "aarb_env.physics", "aarb_env.episode", "aarb_env.optimal",
         "aarb_env.envs", "aarb_env.analysis", "aarb_env", "baselines",
         "agents.base", "agents.protocol", "agents.config", "agents.training", "agents.evaluation", "agents.bench",
         "agents.scale_out", "agents.reproduce", "agents.cli")
"""The rooms from the bottom up: a module may import its own room and the rooms below it. ``aarb_env.base`` and
``agents.base`` are the modules at a package's top level (registration, plotting, faces; io, errors, pool, ...),
``aarb_env`` is that package's face."""


def _module(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module(p): p for package in PACKAGES for p in (ROOT / package).rglob("*.py")}


PICKLE_PATHS = {"agents.features"}
"""Modules kept at an old import path for the pickles of earlier runs: they re-export and are no room's."""


def room(module: str) -> str:
    """The room a module lives in (``ROOMS``)."""
    if module == "agents.cli" or module.startswith("agents.cli."):
        return "agents.cli"
    parts = module.split(".")
    if len(parts) >= 2 and ".".join(parts[:2]) in ROOMS:
        return ".".join(parts[:2])
    if module in ("aarb_env", "baselines", "agents"):
        return {"aarb_env": "aarb_env", "baselines": "baselines", "agents": "agents.base"}[module]
    return {"aarb_env": "aarb_env.base", "baselines": "baselines", "agents": "agents.base"}[parts[0]]


def imports(path: Path) -> list[tuple[str, str]]:
    """(module, name) of every import of ours in a file, anywhere in it; name is "" for a plain import."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found += [(a.name, "") for a in node.names if a.name.split(".")[0] in PACKAGES]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] in PACKAGES:
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    found.append((full, "") if full in MODULES else (node.module, alias.name))
    return found


def _graph() -> dict[str, set[str]]:
    return {module: {m for m, _ in imports(path) if m in MODULES} - {module} for module, path in MODULES.items()}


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


def test_the_modules_import_each_other_without_a_cycle():
    graph = _graph()
    assert graph["agents.training.train"] >= {"agents.training.callbacks", "agents.io"}
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_no_room_imports_a_room_above_it():
    order = {name: i for i, name in enumerate(ROOMS)}
    upward = sorted(f"{module} -> {target}" for module, targets in _graph().items() for target in targets
                    if order[room(target)] > order[room(module)] and module not in PICKLE_PATHS)
    assert not upward, upward


def test_no_module_imports_a_private_name_of_another_room():
    private = sorted(f"{module}: {target}.{name}" for module, path in MODULES.items() for target, name in imports(path)
                     if (name.startswith("_") and not name.startswith("__") and room(target) != room(module))
                     or any(part.startswith("_") and part != "__init__" for part in target.split(".")))
    assert not private, private


def test_the_tests_import_public_names_only():
    private = sorted(f"{p.name}: {target}.{name}" for p in (ROOT / "tests").glob("*.py") for target, name in imports(p)
                     if name.startswith("_") and not name.startswith("__"))
    assert not private, private


def test_every_room_says_what_it_exports():
    for module, path in MODULES.items():
        if path.name == "__init__.py" and module.count(".") == 1 and module in ROOMS:
            tree = ast.parse(path.read_text())
            names = {n.id for node in tree.body if isinstance(node, ast.Assign) for t in node.targets
                     for n in ([t] if isinstance(t, ast.Name) else getattr(t, "elts", [])) if isinstance(n, ast.Name)}
            assert ast.get_docstring(tree) and "__all__" in names, module


def test_no_class_of_ours_shadows_a_stable_baselines3_callback():
    ours = {node.name for p in (ROOT / "agents").rglob("*.py") for node in ast.walk(ast.parse(p.read_text()))
            if isinstance(node, ast.ClassDef)}
    theirs = {name for name in dir(sb3_callbacks) if isinstance(getattr(sb3_callbacks, name), type)}
    assert not ours & theirs, sorted(ours & theirs)
    # not SB3's CheckpointCallback: it saves inside a collection of experience, before the update that uses it
    assert issubclass(ManifestCheckpointCallback, sb3_callbacks.BaseCallback)


def test_no_face_exports_a_name_that_is_also_a_module_of_its_room():
    """``from room import x`` must mean one thing: the room's module x or the exported name x, never both."""
    import importlib
    import pkgutil

    for module, path in MODULES.items():
        if path.name == "__init__.py":
            face = importlib.import_module(module)
            clash = set(getattr(face, "__all__", ())) & {m.name for m in pkgutil.iter_modules(face.__path__)}
            assert not clash, (module, sorted(clash))


def test_every_exported_name_resolves():
    import importlib

    for module, path in MODULES.items():
        if path.name == "__init__.py":
            face = importlib.import_module(module)
            missing = [name for name in getattr(face, "__all__", ()) if not hasattr(face, name)]
            assert not missing, (module, missing)
