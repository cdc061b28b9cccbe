"""Positions in the encoding the client and the server agree on, end to end (pytest-lsp), for
every request that takes or gives one, on a site whose names stand after characters outside
the Basic Multilingual Plane (an emoji is one code point, two UTF-16 units, four UTF-8 bytes).

A client offers one encoding in `general.positionEncodings` (UTF-16, what VS Code counts in,
UTF-8, or UTF-32); the expected places are counted here in that encoding from the text
itself, never by the server's converter."""

from __future__ import annotations

import re

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

from gisdsl.format import format_text
from lsp_support import EXAMPLES, GISDSL, ROOT

pytestmark = pytest.mark.asyncio(loop_scope="module")

PATH = EXAMPLES / "emoji.gis"  # never written: the text lives in the editor only
URI = PATH.as_uri()
FIRST = ('scenario e "🤖🦾🤖🦾 é" robot r1 starts w1 human h1 room hall { itemsbench p1 '
         '{ agentposes 1 itemposes 2 } workbench w1 { agentposes 2 itemposes 2 } } '
         'item a stored p1 item b stored p1')
SITE = FIRST + """
process {
    a { step1 connect at w1.itempose1 }
    b { step1 connect at w1.itempose2 after a.step1 }
}
# end 🤖🤖"""  # no newline at the end: formatting must replace the emoji too


@pytest_lsp.fixture(scope="module", params=["utf-16", "utf-8", "utf-32"],
                    config=ClientServerConfig(server_command=[GISDSL, "lsp"]))
async def client(lsp_client: LanguageClient, request):
    capabilities = pytest_lsp.client_capabilities("visual-studio-code")
    capabilities.general.position_encodings = [request.param]
    result = await lsp_client.initialize_session(types.InitializeParams(
        capabilities=capabilities, root_uri=ROOT.as_uri()))
    lsp_client.encoding = request.param
    lsp_client.negotiated = result.capabilities.position_encoding
    lsp_client.version = 1
    lsp_client.text_document_did_open(types.DidOpenTextDocumentParams(
        types.TextDocumentItem(uri=URI, language_id="gis", version=1, text=SITE)))
    await lsp_client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    yield
    await lsp_client.shutdown_session()


def units(text: str, encoding: str) -> int:
    """The length of `text` in code units of the encoding."""
    if encoding == "utf-32":
        return len(text)
    if encoding == "utf-16":
        return len(text.encode("utf-16-le")) // 2
    return len(text.encode("utf-8"))


def spot(client, word: str, line: int = 0, nth: int = 1, text: str = SITE) -> types.Range:
    """The range of the `nth` whole `word` on `line` (from 0), in the client's units."""
    row = text.split("\n")[line]
    found = [m.start() for m in re.finditer(rf"(?<![a-z0-9_]){re.escape(word)}(?![a-z0-9_])",
                                            row)]
    column = found[nth - 1]
    start = units(row[:column], client.encoding)
    return types.Range(types.Position(line, start),
                       types.Position(line, start + units(word, client.encoding)))


def inside(r: types.Range) -> types.Position:
    return types.Position(r.start.line, r.start.character + 1)


def offset(text: str, position: types.Position, encoding: str) -> int:
    """The offset of a position in the client's units (as an editor reads it)."""
    lines = text.split("\n")
    start = sum(len(row) + 1 for row in lines[:position.line])
    row, k = lines[position.line], 0
    while k < len(row) and units(row[:k], encoding) < position.character:
        k += 1
    return start + k


def applied(text: str, edits, encoding: str) -> str:
    """The text after the edits, applied as an editor applies them (the last one first)."""
    places = [(offset(text, e.range.start, encoding), offset(text, e.range.end, encoding),
               e.new_text) for e in edits]
    for a, b, new in sorted(places, reverse=True):
        text = text[:a] + new + text[b:]
    return text


def doc() -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(URI)


async def change(client, edits: list[tuple[types.Range, str]]) -> list[types.Diagnostic]:
    """An incremental didChange, as VS Code sends it."""
    client.version += 1
    client.text_document_did_change(types.DidChangeTextDocumentParams(
        types.VersionedTextDocumentIdentifier(uri=URI, version=client.version),
        [types.TextDocumentContentChangePartial(range=r, text=t) for r, t in edits]))
    await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    return list(client.diagnostics[URI])


async def put_back(client) -> None:
    await change(client, [(types.Range(types.Position(0, 0), types.Position(99, 0)), SITE)])


async def test_the_server_counts_in_the_encoding_the_client_offers(client):
    assert client.negotiated == client.encoding


async def test_a_diagnostic_after_emoji_is_where_the_editor_counts_it(client):
    typo = SITE.replace("robot r1", "robbot r1")
    found = await change(client, [(spot(client, "robot"), "robbot")])
    [error] = [d for d in found if d.code == "syntax"]
    assert error.range == spot(client, "robbot", text=typo)
    await put_back(client)
    assert list(client.diagnostics[URI]) == []


async def test_hover_and_the_outline_give_the_places_of_names_after_emoji(client):
    r1 = spot(client, "r1")
    hover = await client.text_document_hover_async(types.HoverParams(doc(), inside(r1)))
    assert hover.range == r1 and hover.contents.value.startswith("**robot** `r1`")
    symbols = await client.text_document_document_symbol_async(types.DocumentSymbolParams(doc()))
    robot = next(s for s in symbols if s.name == "r1")
    assert robot.selection_range == r1
    hall = next(s for s in symbols if s.name == "hall")
    assert [c.selection_range for c in hall.children] == [spot(client, "p1"),
                                                          spot(client, "w1", nth=2)]


async def test_definition_and_references_land_on_names_after_emoji(client):
    found = await client.text_document_definition_async(types.DefinitionParams(
        doc(), inside(spot(client, "w1", line=2))))
    assert [loc.range for loc in found] == [spot(client, "w1", nth=2)]
    found = await client.text_document_references_async(types.ReferenceParams(
        text_document=doc(), position=inside(spot(client, "p1")),
        context=types.ReferenceContext(include_declaration=True)))
    assert [loc.range for loc in found] == [spot(client, "p1", nth=k) for k in (1, 2, 3)]


async def test_completion_reads_the_cursor_after_emoji(client):
    """At `stored |p1` a bench fits; four code points further on (`p1 i|tem`, where a cursor
    counted in code points would be) none does."""
    found = await client.text_document_completion_async(types.CompletionParams(
        doc(), spot(client, "p1", nth=2).start))
    assert [(i.label, i.kind) for i in found.items] == [
        ("p1", types.CompletionItemKind.Struct), ("w1", types.CompletionItemKind.Struct)]


async def test_rename_replaces_exactly_the_names_after_emoji(client):
    prepared = await client.text_document_prepare_rename_async(types.PrepareRenameParams(
        doc(), inside(spot(client, "p1"))))
    assert prepared.range == spot(client, "p1") and prepared.placeholder == "p1"
    edit = await client.text_document_rename_async(types.RenameParams(
        doc(), inside(spot(client, "p1", nth=2)), "pallet"))
    assert applied(SITE, edit.changes[URI], client.encoding) == SITE.replace(" p1", " pallet")


async def test_formatting_replaces_the_whole_text_up_to_its_last_emoji(client):
    [edit] = await client.text_document_formatting_async(types.DocumentFormattingParams(
        doc(), types.FormattingOptions(4, True)))
    last = SITE.split("\n")[-1]
    assert edit.range == types.Range(types.Position(0, 0), types.Position(
        SITE.count("\n"), units(last, client.encoding)))
    assert applied(SITE, [edit], client.encoding) == format_text(SITE)


async def test_incremental_edits_around_emoji_give_the_editor_s_text(client):
    """Each edit is a range in the client's units; the formatted text the server answers
    with shows the text it holds."""
    robot = SITE.index("🦾")
    arm = types.Range(types.Position(0, units(SITE[:robot], client.encoding)),
                      types.Position(0, units(SITE[:robot + 1], client.encoding)))
    end = SITE.count("\n")
    tail = types.Range(types.Position(end, units("# end 🤖", client.encoding)),
                       types.Position(end, units("# end 🤖🤖", client.encoding)))
    # in the order of an editor's undo stack: the last place first, so each range still
    # holds when the edit before it has been applied
    await change(client, [(tail, "!"), (spot(client, "h1"), "worker"), (arm, "arm")])
    edited = SITE.replace("🦾", "arm", 1).replace(" h1 ", " worker ").replace("🤖🤖", "🤖!")
    [edit] = await client.text_document_formatting_async(types.DocumentFormattingParams(
        doc(), types.FormattingOptions(4, True)))
    assert edit.new_text == format_text(edited)
    await put_back(client)
