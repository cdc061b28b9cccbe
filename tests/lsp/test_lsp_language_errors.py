"""Every error and warning of the language page (docs/language.md), in the editor: a client
opens the small site the fixtures are made from, edits it into each bad and warn fixture of
tests/parse/fixtures (each is that site with one mistake, and its first line names the
codes and places it must get), checks the diagnostics the server publishes (code and exact
range), and edits it back: the diagnostics clear."""

from __future__ import annotations

import sys

import pytest
from lsprotocol import types

from gisdsl.check import load_text
from gisdsl.codes import CODES
from gisdsl.diagnostics import GisError
from gisdsl.lsp.convert import Positions
from lsp_support import FIXTURES, change_text, client, open_text  # noqa: F401

sys.path.insert(0, str(FIXTURES.parent))
from parse_support import BAD, WARN, expectations  # noqa: E402

BASE = FIXTURES / "good" / "small_site.gis"
SEVERITY = {types.DiagnosticSeverity.Error: "error", types.DiagnosticSeverity.Warning: "warning"}


def gisdsl_says(text: str, path) -> list[tuple[str, str, types.Range]]:
    """What `gisdsl check` says of the text (the installed plugins' kinds, as the server)."""
    try:
        found = load_text(text, str(path)).warnings
    except GisError as exc:
        found = exc.diagnostics
    positions = Positions(text)
    return sorted((d.severity, d.code, _key(positions.source_range(d.pos))) for d in found)


def _key(r: types.Range) -> tuple:
    return (r.start.line, r.start.character, r.end.line, r.end.character)


def test_the_fixtures_cover_every_code_of_the_language_page_that_a_text_can_get():
    from_text = {c.code for c in CODES.values()
                 if {"parse", "check"} & set(c.stages) and c.no_fixture is None}
    assert from_text <= {code for path in BAD + WARN for code, _, _ in expectations(path)}


@pytest.mark.asyncio(loop_scope="module")
async def test_editing_the_site_into_each_error_of_the_language_page_and_back(client):
    text = BASE.read_text()
    assert await open_text(client, BASE, text) == []
    for path in BAD + WARN:
        severity = "error" if path in BAD else "warning"
        broken = path.read_text(errors="replace")
        found = await change_text(client, BASE, broken)
        located = {(d.code, d.range.start.line + 1, d.range.start.character + 1)
                   for d in found if SEVERITY[d.severity] == severity}
        assert located == expectations(path), path.name
        published = sorted((SEVERITY[d.severity], d.code, _key(d.range)) for d in found)
        assert published == gisdsl_says(broken, BASE), path.name
        for d in found:
            assert (d.range.end.line, d.range.end.character) > (
                d.range.start.line, d.range.start.character), (path.name, d.code)
        assert await change_text(client, BASE, text) == [], path.name
