"""The canonical layout, rule by rule: each test writes a site carelessly and says exactly
what `gisdsl fmt` makes of it."""

from __future__ import annotations

import textwrap

import pytest

from gisdsl.diagnostics import GisError
from gisdsl.format import format_text
from gisdsl.parse import parse_text


def fmt(text: str) -> str:
    return format_text(textwrap.dedent(text).lstrip("\n"))


def layout(text: str) -> str:
    return textwrap.dedent(text).lstrip("\n")


def test_words_get_one_space_lists_a_comma_and_a_space_and_ranges_and_poses_none():
    assert fmt("""
        scenario   s   "a title"
        robot  r1 ,r2,  r[1 .. 3]   hands   2
        item a stored p  at  p . itempose1
    """) == layout("""
        scenario s "a title"
        robot r1, r2, r[1..3] hands 2
        item a stored p at p.itempose1
    """)


def test_the_benches_of_a_room_are_aligned_as_a_table():
    assert fmt("""
        scenario s
        room hall { itemsbench pallet1 {agentposes 1 itemposes 3} workbench w {agentposes 2}
        toolbench tb { } }
    """) == layout("""
        scenario s
        room hall {
            itemsbench pallet1 { agentposes 1  itemposes 3 }
            workbench  w       { agentposes 2 }
            toolbench  tb      { }
        }
    """)


def test_the_step_lines_of_an_item_block_are_aligned_by_name_and_action():
    assert fmt("""
        scenario s
        process { a[1..2] { s1 connect at w.itempose1
           second screw with t by r1 after s1 , b . s3 } }
    """) == layout("""
        scenario s
        process {
            a[1..2] {
                s1     connect at w.itempose1
                second screw   with t by r1 after s1, b.s3
            }
        }
    """)



def test_an_execution_block_is_open_with_its_noise_and_fail_lines_aligned_apart():
    assert fmt("""
        scenario s
        execution { noise human lognormal 0.3   # every human
        noise robot1,arm[1..2] normal 0.05 fail grasp 0.05
          fail connect by robot1 , human1 0.1 fail screw by human1 0.2 }
    """) == layout("""
        scenario s
        execution {
            noise human             lognormal 0.3  # every human
            noise robot1, arm[1..2] normal    0.05
            fail grasp                     0.05
            fail connect by robot1, human1 0.1
            fail screw   by human1         0.2
        }
    """)


def test_an_execution_block_without_by_has_no_by_column_and_an_empty_one_is_one_line():
    assert fmt("""
        scenario s
        execution {fail grasp 0.05 fail release 0.1}
    """) == layout("""
        scenario s
        execution {
            fail grasp   0.05
            fail release 0.1
        }
    """)
    assert fmt("scenario s\nexecution {\n}\n") == "scenario s\nexecution { }\n"

def test_short_blocks_stand_on_one_line_and_long_ones_are_opened():
    long_entries = " ".join(f"action_kind_{k} {k}" for k in range(8))
    assert fmt(f"""
        scenario s
        durations {{
            navigate 10
            grasp 1 }}
        travel {{ between rooms 15 within room 5 }}
        process {{ a {{
            s1 connect at w }} }}
        durations {{ {long_entries} }}
    """) == layout("""
        scenario s
        durations { navigate 10  grasp 1 }
        travel { between rooms 15  within room 5 }
        process {
            a { s1 connect at w }
        }
        durations {
            action_kind_0 0
            action_kind_1 1
            action_kind_2 2
            action_kind_3 3
            action_kind_4 4
            action_kind_5 5
            action_kind_6 6
            action_kind_7 7
        }
    """)


def test_blank_lines_are_kept_once_and_never_at_the_edges_of_a_block():
    assert fmt("""


        scenario s



        robot r
        room hall {

            itemsbench p { }

        }
        human h
    """) == layout("""
        scenario s

        robot r
        room hall {
            itemsbench p { }
        }
        human h
    """)


def test_comments_stay_on_their_lines_and_end_of_line_comments_of_adjacent_lines_align():
    assert fmt("""
        # the head of the file

        scenario s # the scenario
        room hall {   # a room
          # the pallets
          itemsbench pallet1 { agentposes 1 }  # one
          itemsbench p2 { agentposes 1 }        # two
        }
        # at the end
    """) == layout("""
        # the head of the file

        scenario s   # the scenario
        room hall {  # a room
            # the pallets
            itemsbench pallet1 { agentposes 1 }  # one
            itemsbench p2      { agentposes 1 }  # two
        }
        # at the end
    """)


def test_a_comment_inside_a_one_line_construct_moves_above_it_unchanged():
    assert fmt("""
        scenario s
        process {
          c { s1 manipulate with nothing at w,   #   between the poses
              w.agentpose1 }
        }
    """) == layout("""
        scenario s
        process {
            c {
                #   between the poses
                s1 manipulate with nothing at w, w.agentpose1
            }
        }
    """)


def test_a_comment_in_a_short_block_keeps_the_block_open():
    assert fmt("""
        scenario s
        durations { navigate 10  # walking
          grasp 1 }
    """) == layout("""
        scenario s
        durations {
            navigate 10  # walking
            grasp    1
        }
    """)


def test_a_hash_in_a_title_is_not_a_comment():
    assert fmt('scenario s   "no # comment"\n') == 'scenario s "no # comment"\n'


def test_crlf_line_ends_a_byte_order_mark_and_trailing_spaces_go():
    assert format_text(b"\xef\xbb\xbfscenario s   \r\nrobot r  # x  \r\n") == (
        "scenario s\nrobot r  # x\n")


def test_keywords_used_as_names_are_written_back_as_names():
    text = "scenario s\nrobot hands hands 1\nitem stored stored hands\n"
    assert format_text(text) == text
    assert parse_text(text).agents[0].name == "hands"


@pytest.mark.parametrize("text", ["scenario s\nrobot a,\nhuman b\n", "scenario s\nroom r {\n",
                                  "robot r\n", "scenario s\nrobot r[3..1]\n"])
def test_a_text_that_does_not_parse_raises_the_parsers_located_error(text):
    with pytest.raises(GisError) as formatted:
        format_text(text, "x.gis")
    with pytest.raises(GisError) as parsed:
        parse_text(text, "x.gis")
    assert formatted.value.diagnostics == parsed.value.diagnostics


def test_a_layout_rule_that_loses_a_word_is_an_internal_error_not_a_shorter_file(monkeypatch):
    import gisdsl.format as layout_module

    real = layout_module._inline
    monkeypatch.setattr(layout_module, "_inline",
                        lambda nodes: real(nodes).replace(", r2", ""))  # a bug that drops r2
    with pytest.raises(GisError) as caught:
        format_text("scenario s\nrobot r1, r2\n", "x.gis")
    [problem] = caught.value.diagnostics
    assert problem.code == "internal" and "the file is left as it was" in problem.message


def test_a_statement_without_a_layout_rule_is_written_on_one_line(monkeypatch):
    from gisdsl.format import _Printer

    monkeypatch.delattr(_Printer, "action_line")  # as a statement a newer grammar adds
    assert fmt("""
        scenario s
        action   drill from
           manipulate
    """) == "scenario s\naction drill from manipulate\n"
