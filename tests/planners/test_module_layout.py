"""The planners stage is a stack of modules, each importing only the ones below it: no
import cycle among them (backend.py and command.py formed one before issue 10)."""

import ast
import sys
import subprocess
import graphlib
from pathlib import Path

import gisdsl

PACKAGE = Path(gisdsl.__file__).parent


def _imports(path: Path, prefix: str) -> set[str]:
    """The modules under `prefix` that a file imports, lazily (inside functions) or not."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(prefix):
            found.add(node.module)
    return found


def test_the_planner_modules_import_one_another_without_a_cycle():
    graph = {f"gisdsl.planners.{p.stem}": _imports(p, "gisdsl.planners.")
             for p in (PACKAGE / "planners").glob("*.py") if p.stem != "__init__"}
    graph = {m: {d for d in deps if d != "gisdsl.planners.backend"} for m, deps in graph.items()}
    order = list(graphlib.TopologicalSorter(graph).static_order())  # CycleError on a cycle
    assert order.index("gisdsl.planners.results") < order.index("gisdsl.planners.interface") \
        < order.index("gisdsl.planners.registry") < order.index("gisdsl.planners.task")
    assert not any("gisdsl.planners.backend" in _imports(p, "gisdsl.planners.")
                   for p in (PACKAGE / "planners").glob("*.py") if p.stem != "backend")


def test_hooks_holds_the_hook_specifications_and_nothing_that_loads_plugins():
    tree = ast.parse((PACKAGE / "hooks.py").read_text())
    functions = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert functions == []
    assert _imports(PACKAGE / "hooks.py", "gisdsl") == set()
    loaded = subprocess.run(
        [sys.executable, "-c", "import sys, gisdsl.hooks; print(sorted(m for m in sys.modules "
                               "if m.startswith('gisdsl')))"],
        capture_output=True, text=True, check=True).stdout
    assert loaded.strip() == "['gisdsl', 'gisdsl.hooks']"


def test_the_plugin_manager_imports_no_plugin_the_built_ins_come_as_entry_points():
    """The circle actions -> hooks -> plugins -> actions is gone: the manager knows no plugin
    by name, gisdsl's own ones included (pyproject.toml declares them)."""
    imported = _imports(PACKAGE / "plugins.py", "gisdsl")
    assert imported == {"gisdsl", "gisdsl.diagnostics", "gisdsl.hooks", "gisdsl.model",
                        "gisdsl.vocabulary"}
    assert "importlib.import_module" not in (PACKAGE / "plugins.py").read_text()
