"""Checking a `.gis` file needs the action kinds, never the planners: their modules (seven
backends, the unified-planning reader) stay unimported until a command asks for a planner."""

import json
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).parents[2] / "examples" / "product_a.gis"

PROBE = """
import json, sys
from gisdsl.cli import cli
try:
    cli.main(["check", sys.argv[1]], standalone_mode=False)
except SystemExit:
    pass
from gisdsl import plugins
kinds = sorted(plugins.action_kinds())
print(json.dumps({"kinds": kinds,
                  "planners": sorted(m for m in sys.modules if m.startswith("gisdsl.planners"))}))
"""


def _probe() -> dict:
    done = subprocess.run([sys.executable, "-c", PROBE, str(EXAMPLE)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_checking_a_site_imports_no_planner_module():
    found = _probe()
    assert "manipulate" in found["kinds"]
    assert found["planners"] == []


def test_asking_for_the_backends_loads_the_built_in_planners_through_the_same_plugin():
    from gisdsl import plugins
    from gisdsl.planners import backends

    assert {"kairos", "lpg", "aries"} <= set(backends())
    from gisdsl.planners.registry import planner_registry

    by_name = {p.name: p for p in plugins.plugins(planner_registry())}
    assert by_name["gisdsl.planners.builtin"].builtin
    assert "kairos" in by_name["gisdsl.planners.builtin"].backends


def test_reading_a_results_file_imports_no_planner_module():
    """`gisdsl results` reads the store: the campaign package must not pull the planners in."""
    probe = ("import sys, gisdsl.campaign.store, gisdsl.campaign.run\n"
             "print(sorted(m for m in sys.modules if m.startswith('gisdsl.planners')))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_the_built_in_plugins_are_entry_points_of_gisdsls_own_distribution():
    import importlib.metadata

    found = {(ep.group, ep.name, ep.value)
             for ep in importlib.metadata.distribution("gisdsl").entry_points
             if ep.group.startswith("gisdsl")}
    assert found == {("gisdsl", "gisdsl.actions", "gisdsl.actions"),
                     ("gisdsl.planners", "gisdsl.planners.builtin", "gisdsl.planners.builtin")}


def test_gisdsl_run_without_being_installed_says_that_its_own_plugins_are_missing(monkeypatch):
    from gisdsl import plugins

    monkeypatch.setattr(plugins, "_plugin_distributions", lambda group: [])
    plugins.reset()
    try:
        [problem] = plugins.load_problems()
        assert problem.code == "plugin-broken" and "gisdsl's own plugins" in problem.message
        assert "pip install -e ." in problem.hint and plugins.action_kinds() == {}
    finally:
        monkeypatch.undo()
        plugins.reset()
