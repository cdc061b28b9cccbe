"""Parsing again only the statements an edit touched gives exactly what parsing the whole
text gives: the same site with the same positions, or the same syntax errors."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings, strategies as st

from gisdsl.diagnostics import GisError
from gisdsl.lsp.reparse import StatementParser, pieces
from gisdsl.parse import parse_text

ROOT = Path(__file__).resolve().parents[2]
TEXTS = [p.read_text(errors="replace") for p in sorted((ROOT / "examples").rglob("*.gis"))
         + sorted((ROOT / "tests" / "parse" / "fixtures").glob("*/*.gis"))]


def reading(parse, text: str):
    """What a parse says of a text, positions included (they are not part of model equality)."""
    try:
        site = parse(text, "site.gis")
    except GisError as exc:
        return "errors", [(d.code, d.message, d.pos, d.hint, d.related) for d in exc.diagnostics]
    placed = [(o, o.pos, getattr(o, "ref_pos", None), getattr(o, "at", None),
               [p.pos for p in getattr(o, "parents", ())]) for o in site.walk()]
    return site, placed, site.pos, [a.pos for a in site.actions], site.durations


def test_every_shipped_site_and_fixture_reads_the_same_parsed_in_pieces():
    for text in TEXTS:
        assert reading(StatementParser().parse, text) == reading(parse_text, text)


def test_an_edit_inside_one_statement_parses_only_that_statement_again():
    text = (ROOT / "examples" / "custom_grippers.gis").read_text()
    parser = StatementParser()
    parser.parse(text, "site.gis")
    parser.parse(text.replace("stored pallet1", "stored pallet2"), "site.gis")
    assert parser.reused == len(pieces(text)) - 1
    moved = "\n\n" + text.replace("stored pallet1", "stored pallet2")  # every line moves
    assert reading(parser.parse, moved) == reading(parse_text, moved)
    assert parser.reused == len(pieces(text)) - 1


edits = st.lists(st.tuples(st.floats(0, 1), st.integers(0, 3),
                           st.sampled_from(["\n", " ", "x", "}", "{", ",", "robot r9\n", "item ",
                                            "#", ".", "1", "process {"])),
                 min_size=1, max_size=6)


@settings(max_examples=80, deadline=None)
@given(start=st.sampled_from(TEXTS[:4]), changes=edits)
def test_a_run_of_edits_reads_as_the_whole_parse_reads_each_text(start, changes):
    parser = StatementParser()
    text = start
    parser.parse(text, "site.gis") if text else None
    for where, cut, insert in changes:
        at = int(where * len(text))
        text = text[:at] + insert + text[at + cut:]
        assert reading(parser.parse, text) == reading(parse_text, text)
