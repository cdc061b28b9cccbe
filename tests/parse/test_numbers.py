"""Every number of the grammar has a range, checked on its digits: a number out of range is
a located error at the number (exit 2), never an `internal` error, and is echoed as written."""

from __future__ import annotations

from click.testing import CliRunner
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from gisdsl.check import load_text
from gisdsl.cli import cli
from gisdsl.diagnostics import GisError, render
from gisdsl.parse import MAX_BOUND, MAX_DURATION, MAX_NAMES, parse_text

from parse_support import KINDS

# A valid site with a placeholder (`@NAME@`) at every numeric position of the grammar.
TEMPLATE = """scenario numbers
robot r1 hands @HANDS@
human h[@AGENT_LO@..2]
room hall {
    itemsbench pallet { agentposes @AGENTPOSES@ itemposes @ITEMPOSES@ }
    toolbench rack { agentposes 1 toolposes @TOOLPOSES@ }
    workbench w { agentposes 2 itemposes 2 toolposes 1 }
}
tool driver stored rack
item part[1..@ITEM_HI@] stored pallet
item jig at w.itempose@THING_INDEX@
durations { connect @DURATION@ }
travel { within room @WITHIN@ between rooms @BETWEEN@ }
action weld from manipulate duration @ACTION_DURATION@
process {
    part[@BLOCK_LO@..2] {
        step1 connect at w.itempose@STEP_INDEX@
        step2 weld with driver at w after part[1..@AFTER_HI@].step1
    }
}
"""
VALID = {"HANDS": "1", "AGENT_LO": "1", "AGENTPOSES": "1", "ITEMPOSES": "2", "TOOLPOSES": "1",
         "ITEM_HI": "2", "THING_INDEX": "2", "DURATION": "2", "WITHIN": "5", "BETWEEN": "15",
         "ACTION_DURATION": "3", "BLOCK_LO": "1", "STEP_INDEX": "1", "AFTER_HI": "2"}
# The pose indices are digits inside a name (`itempose2`): only whole numbers fit there.
IN_A_NAME = {"THING_INDEX", "STEP_INDEX"}


def site(**numbers: str) -> str:
    text = TEMPLATE
    for key, value in {**VALID, **numbers}.items():
        text = text.replace(f"@{key}@", value)
    return text


def where(key: str, value: str) -> tuple[int, int]:
    """The line and column of the number put at `key` (of its pose name, for an index)."""
    marked = site(**{key: "\x01"})
    before = marked[:marked.index("\x01")]
    line = before.count("\n") + 1
    column = len(before) - (before.rfind("\n") + 1) + 1
    if key in IN_A_NAME:
        column -= len("itempose")
    return line, column


def errors(text: str) -> list:
    try:
        load_text(text, "numbers.gis", kinds=KINDS)
    except GisError as exc:
        for d in exc.diagnostics:
            render(d, exc.sources)  # showing it must not fail either
        return exc.diagnostics
    return []


def test_the_template_is_a_valid_site():
    assert errors(site()) == []


# Out of range in every position: larger than every maximum (the largest is MAX_BOUND), with
# leading zeros, or with more decimals than any field takes.
# (digit strings, not ints: Python itself refuses to print an int of more than 4,300 digits)
HUGE = st.builds(lambda zeros, first, rest: "0" * zeros + first + rest, st.integers(0, 3),
                 st.sampled_from("123456789"),
                 st.text("0123456789", min_size=len(str(MAX_BOUND)), max_size=5000))
DECIMALS = st.builds(lambda whole, digits: f"{whole}.{digits}1",
                     st.integers(0, 10**6), st.text("0123456789", min_size=6, max_size=60))


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(VALID)), st.one_of(HUGE, DECIMALS, HUGE.map(lambda n: n + ".0")))
def test_a_number_out_of_range_anywhere_is_a_located_error_at_the_number(key, number):
    assume(key not in IN_A_NAME or "." not in number)
    found = errors(site(**{key: number}))
    assert found, f"{key} = {number[:40]} was accepted"
    assert all(d.code != "internal" for d in found), [d.message for d in found]
    at = [(d.pos.line, d.pos.column) for d in found if d.pos is not None]
    assert where(key, number) in at, ([d.message[:120] for d in found], where(key, number))


def test_a_400_digit_pose_count_exits_2_with_the_error_at_the_number(tmp_path):
    path = tmp_path / "huge.gis"
    path.write_text(site(AGENTPOSES="9" * 400))
    result = CliRunner().invoke(cli, ["check", str(path)])
    assert result.exit_code == 2
    line, column = where("AGENTPOSES", "")
    assert f"huge.gis:{line}:{column}: error: the number of agent poses" in result.output
    assert "is out of range: a bench has 0 to 10,000 agent poses" in result.output
    assert "internal" not in result.output


def test_a_huge_range_is_echoed_exactly_not_through_a_float():
    bound = "1" + "0" * 100  # 10**100: as a float it would print 1e+100 or 10000000000000000159...
    d = errors(f"scenario s\nitem part[1..{bound}]\n")[0]
    assert d.code == "out-of-range"
    assert f"`part[1..{bound}]`" in d.message and f"`{bound}`" in d.message
    assert (d.pos.line, d.pos.column) == (2, 14)
    assert f"0 to {MAX_BOUND:,}" in d.message


def test_a_number_longer_than_a_line_is_shortened_in_the_middle():
    d = errors(f"scenario s\nrobot r hands {'7' * 5000}\n")[0]
    assert "(5,000 characters)" in d.message and len(d.message) < 300


def test_a_range_of_too_many_names_says_how_many_it_names():
    d = errors(f"scenario s\nitem part[0..{MAX_NAMES}]\n")[0]
    assert d.code == "bad-range"
    assert d.message == (f"the range `part[0..{MAX_NAMES}]` names {MAX_NAMES + 1:,} things: "
                         f"a range names at most {MAX_NAMES:,}")


def test_the_largest_numbers_of_each_field_are_accepted():
    assert errors(site(DURATION=f"{MAX_DURATION}", ACTION_DURATION="0.000001",
                       WITHIN=f"{MAX_DURATION}.000000")) == []
    scenario = parse_text(f"scenario s\nitem part[{MAX_BOUND}..{MAX_BOUND}]\n")
    assert scenario.things[0].name == f"part{MAX_BOUND}"


def test_a_duration_just_above_the_maximum_or_too_fine_is_refused():
    for number in (f"{MAX_DURATION}.000001", "0.0000001"):
        d = errors(site(DURATION=number))[0]
        assert d.code == "out-of-range" and (d.pos.line, d.pos.column) == where("DURATION", "")
        assert "at most 6 digits after the point" in d.message


def test_a_whole_number_with_zero_decimals_is_still_whole():
    assert parse_text("scenario s\nrobot r hands 2.000\n").agents[0].hands == 2
