"""The add-on stands on the core alone: no module of addon/ imports the command line."""

import ast
from pathlib import Path

ADDON = Path(__file__).resolve().parents[1] / "addon"


def imported(path: Path) -> list[str]:
    """Every module a file imports, relative ones as written (``..cli``, ``.build``)."""
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            module = "." * node.level + (node.module or "")
            names += [module] + [f"{module}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
    return names


def test_no_addon_module_imports_the_command_line():
    found = [f"{path.name}: {name}" for path in sorted(ADDON.rglob("*.py"))
             for name in imported(path)
             if name in ("..cli", "arms_animation.cli") or name.startswith(("..cli.", "...cli",
                                                                            "arms_animation.cli."))]
    assert found == []
    assert imported(ADDON / "headless.py")  # the walk finds imports: this one has some
