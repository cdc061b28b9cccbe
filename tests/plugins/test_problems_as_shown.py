"""What `gisdsl check`, `plugins` and `planners` show about the installed plugins agrees with
the registry of codes, a registration that lost a clash of names is still listed (with who
won), and a built-in planner module that fails to import is reported without hiding the
other planners."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl import hooks, planners, plugins
from gisdsl.cli import cli
from gisdsl.codes import CODES
from gisdsl.planners import builtin
from gisdsl.planners.command import CommandBackend

EXAMPLE = Path(__file__).parents[2] / "examples" / "product_a.gis"


class _Backends:
    def __init__(self, *backends):
        self.backends = backends

    @hooks.hookimpl
    def gisdsl_planner_backends(self, register):
        for backend in self.backends:
            register(backend)


class _BrokenKinds:
    @hooks.hookimpl
    def gisdsl_action_kinds(self, register):
        raise RuntimeError("the glue pot is empty")


@pytest.fixture
def plugin():
    added = []

    def add(obj, name):
        if not added:  # a new manager, to which the plugins of this test are added
            plugins.reset()
        plugins.plugin_manager().register(obj, name=name)
        plugins.reset_registries()
        planners.reset()
        added.append(name)

    yield add
    for name in added:
        plugins.plugin_manager().unregister(name=name)
    plugins.reset()
    planners.reset()


def _json(*args: str) -> dict:
    result = CliRunner().invoke(cli, [*args, "--json"])
    return json.loads(result.stdout)


def test_a_broken_plugin_is_shown_with_the_severity_the_registry_gives_it(plugin):
    plugin(_BrokenKinds(), "glue-pot")
    checked = _json("check", str(EXAMPLE))
    [shown] = [d for d in checked["diagnostics"] if d["code"] == "plugin-broken"]
    listed = [d for d in _json("plugins")["problems"] if d["code"] == "plugin-broken"]
    assert checked["ok"] and "glue pot is empty" in shown["message"]
    assert shown["severity"] == CODES["plugin-broken"].severity == "warning"
    assert [d["severity"] for d in listed] == ["warning"]


def test_every_plugin_code_is_a_warning_in_the_registry():
    assert {c.code: c.severity for c in CODES.values() if c.code.startswith("plugin-")} == {
        "plugin-broken": "warning", "plugin-clash": "warning", "plugin-family": "warning"}


def test_a_planner_that_lost_a_name_clash_is_listed_with_the_plugin_that_won(plugin):
    plugin(_Backends(CommandBackend("twin", ["a"])), "plugin-one")
    plugin(_Backends(CommandBackend("twin", ["b"]), CommandBackend("single", ["c"])), "plugin-two")
    by_name = {p["name"]: p for p in _json("plugins")["plugins"]}
    assert by_name["plugin-one"]["planners"] == ["twin"] and by_name["plugin-one"]["lost_planners"] == []
    assert by_name["plugin-two"]["planners"] == ["single"]
    assert by_name["plugin-two"]["lost_planners"] == [{"name": "twin", "kept": "plugin-one"}]
    text = CliRunner().invoke(cli, ["plugins"], env={"COLUMNS": "200"}).stdout
    assert "single, twin (lost to plugin-one)" in text


@pytest.fixture
def broken_builtin(monkeypatch):
    """One more built-in planner module, which does not exist: as a broken install has it."""
    def ghost():
        import gisdsl.planners.no_such_module  # noqa: F401 - it does not exist

    monkeypatch.setattr(builtin, "INSTALLABLE", (*builtin.INSTALLABLE, builtin.Installable(
        "gisdsl.planners.no_such_module", ("Ghost",), ghost)))
    planners.reset()
    yield
    monkeypatch.undo()
    planners.reset()


def test_a_built_in_planner_module_that_fails_to_import_is_reported_and_the_others_stay(
        broken_builtin):
    assert {"kairos", "lpg", "aries", "popf", "optic", "tfd", "nextflap"} <= set(planners.backends())
    [broken] = [d for d in planners.planner_problems() if d.code == "planner-broken"]
    assert "gisdsl.planners.no_such_module (Ghost): ModuleNotFoundError" in broken.message
    assert "the built-in planners of gisdsl did not all load" in broken.message
    assert "reinstall gisdsl" in broken.hint
    shown = _json("planners")
    assert [d["code"] for d in shown["problems"]] == ["planner-broken"]
    assert "kairos" in [p["name"] for p in shown["planners"]]


def test_a_planner_missing_through_a_broken_built_in_module_says_so_when_asked_for(broken_builtin):
    result = CliRunner().invoke(cli, ["plan", str(EXAMPLE), "--planner", "ghost"])
    assert result.exit_code == 2
    assert "unknown planner `ghost`" in result.stderr
    assert "it may be missing because the built-in planners of gisdsl did not all load" in result.stderr


def test_checking_a_site_does_not_load_the_planners_so_a_broken_one_is_not_its_warning(
        broken_builtin):
    checked = _json("check", str(EXAMPLE))
    assert checked["ok"] and not [d for d in checked["diagnostics"]
                                  if d["code"].startswith("planner-")]
