"""Formatting is idempotent, keeps every comment in order and never changes the site a file
describes: on generated sites of every construct, on the examples and on the fixtures."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from gisdsl.format import format_text

from format_support import EXAMPLES, FIXTURES, comments, parses, site_model
from gis_text import site_texts

# one test for the three properties, so that each generated site is parsed as few times as
# possible (Lark's pure-Python parser is the cost here)
PROPERTY = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def assert_formatted_well(text: str, uri: str = "<string>") -> None:
    once = format_text(text, uri)
    assert format_text(once, uri) == once, "formatting twice changed the text again"
    assert site_model(once) == site_model(text), "the formatted text is another site"
    assert comments(once) == comments(text), "a comment was lost, changed or moved out of order"


@PROPERTY
@given(site_texts())
def test_a_formatted_site_is_a_fixed_point_with_the_same_model_and_comments(text):
    assert_formatted_well(text)


@PROPERTY
@given(site_texts(execution=True))
def test_a_formatted_execution_block_is_a_fixed_point_with_the_same_model_and_comments(text):
    assert "execution" in text
    assert_formatted_well(text)


PARSING = [p for p in EXAMPLES + FIXTURES if parses(p.read_text(errors="replace"))]


def test_the_fixtures_that_parse_are_most_of_them():
    assert len(PARSING) >= len(EXAMPLES) + 40  # the syntax-error fixtures are the only ones out


@pytest.mark.parametrize("path", PARSING, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_formatting_a_shipped_file_is_idempotent_and_keeps_its_model_and_comments(path):
    assert_formatted_well(path.read_text(), str(path))
