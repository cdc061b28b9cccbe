"""A name is at most 100 characters: every PDDL name and file name made from it stays within
the 255 bytes of a file name and of an FF-based planner's name buffer (issue 21: a scenario
named with 1,700 letters passed `check`, then `compile` could not create build/NAME/)."""

from __future__ import annotations

from click.testing import CliRunner

from gisdsl.check import load_text
from gisdsl.cli import cli
from gisdsl.diagnostics import GisError
from gisdsl.emit.pddl import compile_domain, compile_problem
from gisdsl.parse.limits import MAX_NAME_LENGTH


def site(scenario: str = "s", item: str = "plate", robot: str = "robot1") -> str:
    """One robot with the most hands, one bench with the most agent poses (the longest
    generated names), and `item` (a name, or a range) connected there."""
    return (f'scenario {scenario} "t"\nrobot {robot} hands 10000\n'
            "room hall { workbench w { agentposes 10000 itemposes 10 } }\n"
            f"item {item} stored w\nprocess {{ {item} {{ step1 connect at w.itempose1 }} }}\n")


def errors(text: str) -> list:
    try:
        load_text(text, "site.gis")
    except GisError as exc:
        return [d for d in exc.diagnostics if d.severity == "error"]
    return []


def test_a_scenario_named_with_1700_letters_is_refused_at_its_line():
    found = errors(site(scenario="a" * 1700))
    assert [(d.code, d.pos.line) for d in found] == [("long-name", 1)]
    assert "1,700 characters long" in found[0].message and "at most 100" in found[0].message


def test_a_range_whose_names_grow_past_the_limit_is_refused_once_at_the_range():
    base = "p" * (MAX_NAME_LENGTH - 1)  # p...p1 fits, p...p10 does not
    found = errors(site(item=f"{base}[1..10]"))
    assert [(d.code, d.pos.line) for d in found] == [("long-name", 4)]


def test_names_at_the_limit_compile_and_every_name_made_from_them_fits_255_bytes(tmp_path,
                                                                                monkeypatch):
    longest = {"scenario": "s" * 100, "robot": "r" * 100, "item": "i" * 100}
    text = site(**longest)
    site_ = load_text(text, "site.gis")
    pddl = compile_domain(site_) + compile_problem(site_)
    symbols = set(pddl.replace("(", " ").replace(")", " ").split())
    assert max(len(s) for s in symbols) <= 255
    assert "r" * 100 + "_thingpose10000" in symbols
    monkeypatch.chdir(tmp_path)
    (tmp_path / "site.gis").write_text(text)
    result = CliRunner().invoke(cli, ["compile", "site.gis"])  # into build/<scenario>/
    assert result.exit_code == 0, result.output
    assert (tmp_path / "build" / ("s" * 100) / "problem.pddl").is_file()
