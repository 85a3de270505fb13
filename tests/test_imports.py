"""The package's import graph: no circle among module-level imports, addon/ never reaches cli/.

Read from the source with ``ast`` (nothing is imported, so Blender's bpy is not
needed): every relative ``from . import x`` / ``from .x import y`` at module
level is an edge; imports inside functions are left out, as they run later.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("core", "cli", "addon")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    found = {"": ROOT / "__init__.py"} if (ROOT / "__init__.py").exists() else {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            found[_module_name(path)] = path
    return found


MODULES = _modules()


def _resolve(importer: str, is_package: bool, level: int, name: str | None) -> str:
    base = importer.split(".") if importer else []
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (level - 1)] if level > 1 else base
    return ".".join([*base, *([name] if name else [])])


def _top_level_statements(tree: ast.Module):
    """Module-level statements, looking into if/try blocks but not functions or classes;
    ``if TYPE_CHECKING:`` blocks are left out (they never run)."""
    todo = list(tree.body)
    while todo:
        node = todo.pop(0)
        if isinstance(node, ast.If):
            test = node.test
            if isinstance(test, ast.Name) and test.id == "TYPE_CHECKING":
                todo.extend(node.orelse)
                continue
            todo.extend(node.body + node.orelse)
        elif isinstance(node, ast.Try):
            todo.extend(node.body + node.orelse + node.finalbody)
            for handler in node.handlers:
                todo.extend(handler.body)
        else:
            yield node


def _edges(module: str, path: Path, every_level: bool) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    is_package = path.name == "__init__.py"
    nodes = ast.walk(tree) if every_level else _top_level_statements(tree)
    out = set()
    for node in nodes:
        if not isinstance(node, ast.ImportFrom) or not node.level:
            continue
        target = _resolve(module, is_package, node.level, node.module)
        candidates = [f"{target}.{alias.name}" if target else alias.name
                      for alias in node.names]
        hits = [c for c in candidates if c in MODULES]
        out.update(hits or ([target] if target in MODULES else []))
        if target in MODULES and target != module and hits != candidates:
            out.add(target)
        # importing a submodule runs its package's __init__ first (the importer's own
        # packages are already running: no edge back to them)
        parts, own = target.split("."), module.split(".")
        out.update(".".join(parts[:k]) for k in range(1, len(parts))
                   if ".".join(parts[:k]) in MODULES and parts[:k] != own[:k])
    out.discard(module)
    return out


def _graph(every_level: bool = False) -> dict[str, set[str]]:
    return {m: _edges(m, p, every_level) for m, p in MODULES.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle of ``graph`` as a list of modules, or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for child in sorted(graph.get(node, ())):
            if state.get(child) == 1:
                return stack[stack.index(child):] + [child]
            if child not in state and (found := visit(child)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_walk_sees_the_package():
    graph = _graph()
    assert "core.marker_sets" in graph["core.fit"]
    assert "core.joint_centres" in graph["core.rules"]
    assert len(MODULES) > 40


def test_the_cycle_finder_finds_a_circle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_circle_among_module_level_imports():
    circle = _cycle(_graph())
    assert circle is None, "import circle: " + " -> ".join(circle)


def test_the_joint_centre_rules_are_a_leaf():
    """The rules' maths imports nothing of ours but the vector helpers."""
    assert _graph(every_level=True)["core.joint_centres"] <= {"core", "core.vectors"}


# addon/headless.py still holds a command line (argparse, exit codes) and borrows cli's
# ``hint``; it is to move into cli/render.py. Listed so that nothing new joins it, and so
# that this test fails (and the entry must go) once it has moved.
@pytest.mark.parametrize("module", sorted(m for m in MODULES if m.startswith("addon")))
def test_no_addon_module_imports_the_command_line(module):
    reached = {m for m in _graph(every_level=True)[module] if m == "cli" or m.startswith("cli.")}
    assert not reached, f"{module} imports {', '.join(sorted(reached))}"
