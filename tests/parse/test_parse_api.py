"""What `parse_text` and `parse_file` build: ranges, parents, positions, and the model."""

from __future__ import annotations

import pytest

from gisdsl.diagnostics import GisError
from gisdsl.model import PoseRef
from gisdsl.parse import parse_file, parse_text, parser

from parse_support import FIXTURES

LANGUAGE_PAGE = FIXTURES / "good" / "language_page.gis"


def site(body: str) -> str:
    return 'scenario s "a site"\n' + body


def parents(scenario, item, step):
    return [str(p) for p in scenario.step[(item, step)].parents]


def test_every_construct_of_the_language_page_parses():
    sc = parse_file(LANGUAGE_PAGE)
    assert (sc.name, sc.title) == ("custom_grippers",
                                   "Custom grippers assembled by a robot and a human")
    assert [(a.name, a.kind, a.hands, a.starts) for a in sc.agents] == [
        ("robot1", "robot", 1, ()), ("human1", "human", 1, ("pallet1", "workbench1"))]
    assert [r.name for r in sc.rooms] == ["assembly_hall"]
    assert [(b.name, b.kind, b.agentposes, b.itemposes, b.toolposes) for b in sc.benches] == [
        ("pallet1", "itemsbench", 1, 6, 0), ("pallet2", "itemsbench", 1, 2, 0),
        ("toolsbench1", "toolbench", 1, 0, 2), ("workbench1", "workbench", 2, 2, 1),
        ("workbench2", "workbench", 1, 1, 0)]
    assert [t.name for t in sc.things] == [
        "tool_for_human", "tool_for_robot", "base", "profile_big1", "profile_big2",
        "corner1", "corner2", "corner3", "corner4"]
    base = sc.thing["base"]
    assert (base.for_agents, base.stored, base.at) == (("robot1",), ("pallet2",),
                                                      PoseRef("pallet2", "itempose", 1))
    assert [(n, v) for n, v, _ in sc.durations] == [
        ("navigate", 10), ("grasp", 1), ("release", 1), ("connect", 2), ("screw", 3)]
    assert (sc.travel.within_room, sc.travel.between_rooms) == (5, 15)
    assert [(a.name, a.family, a.duration, a.source) for a in sc.actions] == [
        ("drill", "manipulate", 4, "file")]
    assert len(sc.steps) == 12


def test_the_language_page_resolves_parents_as_it_says():
    sc = parse_file(LANGUAGE_PAGE)
    assert parents(sc, "base", "step1") == []
    assert parents(sc, "profile_big2", "step1") == ["base.step1"]
    assert parents(sc, "corner3", "step1") == ["profile_big1.step1", "profile_big2.step1"]
    assert parents(sc, "corner3", "step2") == ["corner3.step1"]  # the previous step of the block
    assert parents(sc, "base", "step2") == [f"corner{k}.step2" for k in range(1, 5)]
    step = sc.step[("corner2", "step2")]
    assert (step.action, step.with_, step.by, step.at) == (
        "screw", ("tool_for_human",), ("human1",), (PoseRef("workbench2"),))
    assert step.explicit_after is False and sc.step[("base", "step2")].explicit_after is True
    assert [str(s) for s in sc.start_steps] == ["base.step1"]


def test_a_range_expands_wherever_a_name_list_stands():
    sc = parse_text(site(
        "robot r[1..3] starts w[1..2]\n"
        "room hall { workbench w1 { agentposes 3 itemposes 2 } workbench w2 { agentposes 1 } }\n"
        "item a[1..2], b for r[2..3] stored w[1..2]\n"
        "process { a[1..2], b { s1 connect at w[1..1].itempose1 } }\n"))
    assert [a.name for a in sc.agents] == ["r1", "r2", "r3"]
    assert sc.agent["r1"].starts == ("w1", "w2")
    assert sc.thing["b"].for_agents == ("r2", "r3") and sc.thing["a1"].stored == ("w1", "w2")
    assert [s.item for s in sc.steps] == ["a1", "a2", "b"]
    assert sc.steps[0].at == (PoseRef("w1", "itempose", 1),)


def test_each_item_of_a_block_gets_its_own_copy_of_the_steps():
    sc = parse_text(site("process { x[1..2] { s1 connect at w.itempose1\n s2 manipulate at w } }"))
    assert [str(s) for s in sc.steps] == ["x1.s1", "x2.s1", "x1.s2", "x2.s2"]  # line by line
    assert parents(sc, "x2", "s2") == ["x2.s1"]


def test_after_without_an_item_means_the_same_item():
    sc = parse_text(site("process { x[1..2] { s1 connect at w.itempose1\n"
                         " s2 manipulate at w\n s3 manipulate at w after s1 } }"))
    assert parents(sc, "x1", "s3") == ["x1.s1"] and parents(sc, "x2", "s3") == ["x2.s1"]


def test_after_a_range_joins_every_item_of_the_range():
    sc = parse_text(site("process { a[1..3] { s1 connect at w.itempose1 }\n"
                         " b { s1 connect at w.itempose1 after a[1..3].s1, a2.s1 } }"))
    assert parents(sc, "b", "s1") == ["a1.s1", "a2.s1", "a3.s1", "a2.s1"]


def test_a_step_in_a_later_block_follows_the_last_step_of_its_item_so_far():
    sc = parse_text(site("process { a { s1 connect at w.itempose1 }\n b { s1 connect at w.itempose1 }\n"
                         " a { s2 manipulate at w }\n a { s3 manipulate at w after b.s1 } }"))
    assert parents(sc, "a", "s2") == ["a.s1"]
    assert parents(sc, "a", "s3") == ["b.s1"]
    assert sc.step[("a", "s2")].explicit_after is False


def test_every_node_knows_where_it_was_written():
    text = site("robot r1\nroom hall {\n  workbench w { agentposes 1 itemposes 1 }\n}\n"
                "item plate stored w\nprocess {\n  plate { s1 connect at w.itempose1 }\n}\n")
    sc = parse_text(text, uri="site.gis")
    assert str(sc.agents[0].pos) == "site.gis:2:7"
    assert str(sc.benches[0].pos) == "site.gis:4:13"
    assert str(sc.thing["plate"].pos) == "site.gis:6:6"
    step = sc.steps[0]
    assert str(step.pos) == "site.gis:8:11"
    assert (step.at[0].pos.line, step.at[0].pos.column, step.at[0].pos.end_column) == (8, 25, 36)
    assert [(c, n, str(p)) for c, n, p in sc.thing["plate"].ref_pos] == [
        ("stored", "w", "site.gis:6:19")]


def test_keywords_can_still_name_things_where_no_keyword_fits():
    sc = parse_text(site("robot hands, stored hands 2\nitem room for stored\n"
                         "durations { at 1 }\nprocess { room { process connect at fixed.itempose1 } }"))
    assert [a.name for a in sc.agents] == ["hands", "stored"]
    assert sc.agent["stored"].hands == 2
    assert sc.thing["room"].for_agents == ("stored",)
    assert sc.steps[0].name == "process" and sc.steps[0].at[0].bench == "fixed"


def test_numbers_and_titles_read_as_written():
    sc = parse_text('scenario s "a \\"quoted\\" title"\naction slow from manipulate duration 0.5\n'
                    "action plain from collaborate\n")
    assert sc.title == 'a "quoted" title'
    assert sc.actions[0].duration == 0.5
    assert sc.actions[1].duration == 1.0  # the family's default
    assert parse_text("scenario bare").title == ""


def test_the_parser_is_built_once():
    assert parser() is parser()


def test_parse_file_reads_utf8_with_a_byte_order_mark(tmp_path):
    path = tmp_path / "bom.gis"
    path.write_bytes(b"\xef\xbb\xbfscenario s\nrobot r\n")
    assert parse_file(path).agents[0].name == "r"
    assert parse_text("\ufeffscenario s").name == "s"


@pytest.mark.parametrize("make, code", [
    (lambda p: p / "missing.gis", "io"),
    (lambda p: p, "io"),
])
def test_a_missing_file_or_a_directory_is_an_io_error(tmp_path, make, code):
    with pytest.raises(GisError) as info:
        parse_file(make(tmp_path))
    (d,) = info.value.diagnostics
    assert d.code == code and str(tmp_path) in d.message and d.hint
    assert isinstance(info.value.sources, dict)


def test_an_unreadable_file_is_an_io_error(tmp_path, monkeypatch):
    path = tmp_path / "locked.gis"
    path.write_text("scenario s\n")

    def refuse(self):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(type(path), "read_bytes", refuse)
    with pytest.raises(GisError) as info:
        parse_file(path)
    assert info.value.diagnostics[0].code == "io"
    assert "permission denied" in info.value.diagnostics[0].message
