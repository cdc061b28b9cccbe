"""Whatever the input, parsing and checking end in a Scenario or in located GisErrors:
mutated example text, random text and random bytes never raise anything else."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gisdsl.check import load_text
from gisdsl.diagnostics import GisError, render
from gisdsl.parse import parse_text

from parse_support import FIXTURES, KINDS

SEEDS = [(FIXTURES / "good" / name).read_text()
         for name in ("small_site.gis", "language_page.gis")]
TOKENS = ["{", "}", ",", ".", "..", "[", "]", "1", "0", "2.5", '"t"', "#", "\n", " ", "at",
          "with", "by", "after", "robot", "item", "tool", "room", "process", "step1",
          "workbench1", "itempose1", "pallet1", "nothing", "hands", "stored", "for", "fixed",
          "action", "from", "collaborate", "connect", "screw", "\x00", "\xff", "é", "A"]

FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def mutated(draw) -> str:
    """An example with a few edits: characters deleted, tokens inserted, lines repeated."""
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(text)))
        action = draw(st.sampled_from(["delete", "insert", "replace", "repeat-line", "cut"]))
        if action == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 12)):]
        elif action == "insert":
            text = text[:at] + draw(st.sampled_from(TOKENS)) + text[at:]
        elif action == "replace":
            text = text[:at] + draw(st.sampled_from(TOKENS)) + text[at + 1:]
        elif action == "repeat-line":
            lines = text.split("\n")
            k = draw(st.integers(0, len(lines) - 1))
            text = "\n".join(lines[:k + 1] + lines[k:])
        else:
            text = text[:at]  # a half-written file
    return text


def assert_located(exc: GisError) -> None:
    assert exc.diagnostics
    assert isinstance(exc.sources, dict)
    for d in exc.diagnostics:
        assert d.code != "internal", d.message
        assert d.pos is not None and d.pos.line >= 1 and d.pos.column >= 1, d
        render(d, exc.sources)  # showing it must not fail either


@FUZZ
@given(mutated())
def test_mutated_examples_parse_and_check_or_give_located_errors(text):
    try:
        load_text(text, "fuzz.gis", kinds=KINDS)
    except GisError as exc:
        assert_located(exc)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from(TOKENS + list("abz_09 \t\n{}[],.#\"")), max_size=60)
       .map(lambda parts: "scenario s\n" + " ".join(parts)))
def test_random_token_soup_gives_located_errors(text):
    try:
        load_text(text, "soup.gis", kinds=KINDS)
    except GisError as exc:
        assert_located(exc)


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=300))
def test_random_text_gives_a_located_error(text):
    try:
        parse_text(text, "text.gis")
    except GisError as exc:
        assert_located(exc)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_give_a_located_error(data):
    try:
        parse_text(data, "bytes.gis")
    except GisError as exc:
        assert_located(exc)
