"""Syntax errors are located and said in words; no input makes the parser raise anything
but a `GisError`."""

from __future__ import annotations

import pytest

from gisdsl.diagnostics import GisError, render
from gisdsl.parse import MAX_BYTES, parse_file, parse_text


def syntax_error(text: str, uri: str = "f.gis"):
    with pytest.raises(GisError) as info:
        parse_text(text, uri)
    exc = info.value
    assert exc.sources == {uri: exc.sources[uri]}
    (d,) = exc.diagnostics
    return d, exc


def where(d) -> tuple[int, int]:
    return d.pos.line, d.pos.column


def test_a_missing_open_brace_after_a_room_name_is_named():
    d, _ = syntax_error("scenario s\nrobot r\nroom hall\n  itemsbench p { }\n}")
    assert d.code == "syntax" and where(d) == (4, 3)
    assert d.message == "missing `{` after the room name: found `itemsbench`"


def test_a_missing_open_brace_after_a_bench_name_is_named():
    d, _ = syntax_error("scenario s\nroom hall { workbench w agentposes 1 }")
    assert d.message.startswith("missing `{` after the bench name")


def test_a_missing_closing_brace_names_the_block_it_leaves_open():
    d, exc = syntax_error("scenario s\nroom hall {\n  workbench w { agentposes 1 }\nrobot r\n")
    assert where(d) == (4, 1)
    assert d.message == "missing `}` to close room `hall`: found `robot`"
    assert [str(p) for _, p in d.related] == ["f.gis:2:11"]


def test_a_file_that_ends_inside_a_block_says_so_at_its_end():
    d, _ = syntax_error("scenario s\nprocess {\n  a { s1 connect at w.itempose1 }\n")
    assert where(d) == (3, 34)
    assert "missing `}` to close `process`" in d.message


def test_a_stray_comma_at_the_end_of_a_list_is_shown_at_the_comma():
    d, _ = syntax_error("scenario s\nrobot a,\nhuman b\n")
    assert where(d) == (2, 8)
    assert d.message.startswith("a stray comma")


def test_a_doubled_comma_is_a_stray_comma():
    d, _ = syntax_error("scenario s\nrobot a,, b\n")
    assert where(d) == (2, 9) and "stray comma" in d.message


def test_a_number_where_a_name_belongs_is_named():
    d, _ = syntax_error("scenario s\nitem 42\n")
    assert where(d) == (2, 6)
    assert d.message == "expected a name, found the number `42`"


def test_an_unknown_keyword_is_reported_with_a_suggestion():
    d, _ = syntax_error("scenario s\nrobots r1\n")
    assert where(d) == (2, 1)
    assert d.message == "unknown keyword `robots`; did you mean `robot`?"


def test_a_misspelt_bench_kind_lists_the_bench_kinds_in_words():
    d, _ = syntax_error("scenario s\nroom hall { itembench p { } }")
    assert d.message == "unknown keyword `itembench`; did you mean `itemsbench`?"
    assert "expected a bench kind: itemsbench, toolbench or workbench" in d.hint


def test_an_unknown_word_without_a_close_keyword_lists_what_may_follow():
    d, _ = syntax_error("scenario s\nroom hall { zzz p { } }")
    assert d.message == ("unexpected `zzz`: expected a bench kind: itemsbench, toolbench or "
                         "workbench or `}`")


def test_a_missing_comma_between_names_is_suggested():
    d, _ = syntax_error("scenario s\nrobot a b\n")
    assert where(d) == (2, 9) and "missing comma" in d.hint


def test_an_empty_file_asks_for_the_scenario_line():
    for text in ("", "\n\n", "# only a comment\n"):
        d, _ = syntax_error(text)
        assert d.message.startswith("the file is empty") and d.pos.line >= 1


def test_a_file_must_start_with_its_scenario_line():
    d, _ = syntax_error("robot r\n")
    assert where(d) == (1, 1) and "scenario NAME" in d.message


def test_an_upper_case_name_is_shown_in_lower_case():
    d, _ = syntax_error("scenario s\nrobot Robot1\n")
    assert where(d) == (2, 7) and d.hint.startswith("write `robot1`")


def test_a_bad_pose_suffix_gets_a_suggestion():
    d, _ = syntax_error("scenario s\nitem a at w.itempse1\n")
    assert where(d) == (2, 13) and "did you mean `itempose1`?" in d.message


def test_a_range_that_counts_down_is_an_error():
    d, _ = syntax_error("scenario s\nitem a[3..1]\n")
    assert d.code == "bad-range" and d.hint == "write `a[1..3]`"


def test_a_huge_range_is_refused_before_it_expands():
    d, _ = syntax_error("scenario s\nitem a[1..100000000]\n")
    assert d.code == "bad-range"


def test_a_clause_given_twice_is_an_error():
    d, _ = syntax_error("scenario s\nrobot r hands 1 hands 2\n")
    assert d.code == "duplicate-clause" and where(d) == (2, 17)


def test_a_second_travel_block_is_an_error():
    with pytest.raises(GisError) as info:
        parse_text("scenario s\ntravel { within room 1 between rooms 2 }\n"
                   "travel { within room 1 between rooms 2 }\n")
    assert [d.code for d in info.value.diagnostics] == ["duplicate-block"]


def test_hands_must_be_a_whole_number():
    d, _ = syntax_error("scenario s\nrobot r hands 1.5\n")
    assert "whole number" in d.message


def test_a_half_written_file_gives_a_located_error():
    text = "scenario s\nroom hall { workbench w { agentposes 1 }"
    d, _ = syntax_error(text)
    assert d.pos.line == 2


def test_binary_junk_gives_a_located_encoding_error(tmp_path):
    path = tmp_path / "junk.gis"
    path.write_bytes(b"scenario s\nrobot r\n\xff\xfe\x00\x01junk")
    with pytest.raises(GisError) as info:
        parse_file(path)
    (d,) = info.value.diagnostics
    assert d.code == "encoding" and where(d) == (3, 1)
    assert "0xff" in d.message


def test_a_nul_byte_is_named_as_a_binary_file():
    d, _ = syntax_error("scenario s\nrobot r\x00\n")
    assert d.code == "encoding" and where(d) == (2, 8)


def test_a_control_character_is_named_by_its_code_point():
    d, _ = syntax_error("scenario s\nrobot r\x07\n")
    assert "U+0007" in d.message


def test_a_ten_megabyte_file_gives_a_located_error_at_once():
    d, exc = syntax_error("# x\n" * (10_000_000 // 4))
    assert d.code == "too-large" and where(d) == (1, 1)
    assert len(exc.sources["f.gis"]) <= 10_000  # not the whole file kept for the caret
    assert MAX_BYTES < 10_000_000


def test_a_syntax_error_renders_with_its_line_and_a_caret():
    d, exc = syntax_error("scenario s\nroom hall { itembench p { } }")
    shown = render(d, exc.sources).splitlines()
    assert shown[0] == "f.gis:2:13: error: unknown keyword `itembench`; did you mean `itemsbench`?"
    assert shown[1] == "    room hall { itembench p { } }"
    assert shown[2] == "                ^^^^^^^^^"
