"""The one converter between the server's offsets (code points) and the editor's positions
(UTF-16 units, UTF-8 bytes or UTF-32 code points), in-process: both ways, at the edges, and
for the incremental edits an editor sends."""

from __future__ import annotations

from hypothesis import given, strategies as st
from lsprotocol import types

from gisdsl.diagnostics import GisError
from gisdsl.lsp.convert import UTF8, UTF16, UTF32, Positions
from gisdsl.lsp.protocol import changed_text
from gisdsl.parse import parse_text

ENCODINGS = [UTF8, UTF16, UTF32]
texts = st.lists(st.sampled_from(["a", " ", "é", "中", "🤖", "𝄞", "\n", "\r\n", "\t"]),
                 max_size=40).map("".join)


def units(text: str, encoding: str) -> int:
    """Counted the way an editor counts, not the way the converter does."""
    if encoding == UTF32:
        return len(text)
    if encoding == UTF16:
        return len(text.encode("utf-16-le")) // 2
    return len(text.encode("utf-8"))


def expected(text: str, offset: int, encoding: str) -> types.Position:
    before = text[:offset]
    line = before.count("\n")
    return types.Position(line, units(before[before.rfind("\n") + 1:], encoding))


@given(text=texts, where=st.floats(0, 1), encoding=st.sampled_from(ENCODINGS))
def test_an_offset_and_its_position_convert_both_ways_in_every_encoding(text, where, encoding):
    positions = Positions(text, encoding)
    offset = int(where * len(text))
    if text[offset - 1:offset + 1] == "\r\n":
        offset -= 1  # between `\r` and `\n` is no place of the editor's
    position = positions.position(offset)
    assert position == expected(text, offset, encoding)
    assert positions.offset(position) == offset


def test_a_position_inside_a_character_is_the_start_of_that_character():
    positions = Positions("a🤖b", UTF16)
    assert positions.offset(types.Position(0, 2)) == 1  # between the two halves of 🤖
    assert positions.offset(types.Position(0, 3)) == 2
    assert Positions("a🤖b", UTF8).offset(types.Position(0, 3)) == 1


def test_a_position_past_its_line_or_past_the_text_stands_for_their_end():
    text = "ab\r\ncd🤖\nlast"
    positions = Positions(text, UTF16)
    assert positions.offset(types.Position(0, 40)) == 2  # before the `\r\n`
    assert positions.offset(types.Position(1, 40)) == text.index("\nlast")
    assert positions.offset(types.Position(9, 0)) == len(text)
    assert positions.position(len(text) + 5) == types.Position(2, 4)


def test_a_place_gisdsl_reports_after_emoji_is_counted_in_the_editor_s_units():
    text = 'scenario e "🤖🤖🤖🤖" robbot r1\n'
    try:
        parse_text(text)
    except GisError as exc:
        [error] = exc.diagnostics
    column = text.index("robbot")
    for encoding in ENCODINGS:
        found = Positions(text, encoding).source_range(error.pos)
        start = units(text[:column], encoding)
        assert found == types.Range(types.Position(0, start),
                                    types.Position(0, start + len("robbot"))), encoding
    assert Positions(text, UTF16).source_range(error.pos).start.character == 22


def test_an_empty_place_covers_the_character_there_or_one_unit_at_the_end_of_a_line():
    from gisdsl.diagnostics import SourcePosition

    positions = Positions("🤖x\n", UTF16)
    assert positions.source_range(SourcePosition("f", 1, 1, 0, 0)) == types.Range(
        types.Position(0, 0), types.Position(0, 2))
    assert positions.source_range(SourcePosition("f", 1, 3, 0, 0)) == types.Range(
        types.Position(0, 3), types.Position(0, 4))
    assert positions.source_range(SourcePosition("f", 0, 0, 0, 0)) == types.Range(
        types.Position(0, 0), types.Position(0, 1))


@given(text=texts, where=st.floats(0, 1), cut=st.integers(0, 6), insert=texts,
       encoding=st.sampled_from(ENCODINGS))
def test_an_incremental_change_gives_the_text_the_editor_has(text, where, cut, insert, encoding):
    start = int(where * len(text))
    end = min(start + cut, len(text))
    if text[start - 1:start + 1] == "\r\n" or text[end - 1:end + 1] == "\r\n":
        return  # an editor does not cut a line break in two
    change = types.TextDocumentContentChangePartial(
        range=types.Range(expected(text, start, encoding), expected(text, end, encoding)),
        text=insert)
    edited = text[:start] + insert + text[end:]
    assert changed_text(text, [change], encoding) == edited
    whole = types.TextDocumentContentChangeWholeDocument(text="new")
    assert changed_text(text, [change, whole], encoding) == "new"
