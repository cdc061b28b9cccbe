"""`gisdsl lsp` end to end (pytest-lsp): a client starts the server over stdio, opens the
examples and the fixtures, edits a file into errors and back, and asks for the outline and
for formatting. The diagnostics must be what `gisdsl check --json` says of the same file."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from lsprotocol import types
from pytest_lsp import LanguageClient

from gisdsl.cli import cli
from gisdsl.format import format_text
from lsp_support import EXAMPLES, FIXTURES, change_text, client, open_text  # noqa: F401

pytestmark = pytest.mark.asyncio(loop_scope="module")

def as_check_prints(diagnostics: list[types.Diagnostic]) -> list[tuple]:
    """An LSP diagnostic in the terms of `gisdsl check --json`."""
    out = []
    for d in diagnostics:
        message, _, hint = d.message.partition("\nhint: ")
        severity = {types.DiagnosticSeverity.Error: "error",
                    types.DiagnosticSeverity.Warning: "warning"}[d.severity]
        related = sorted((r.message, r.location.range.start.line + 1,
                          r.location.range.start.character + 1)
                         for r in d.related_information or [])
        out.append((severity, d.code, message, hint or None, d.range.start.line + 1,
                    d.range.start.character + 1, related))
    return sorted(out)


def check_json(path: Path) -> list[tuple]:
    result = CliRunner().invoke(cli, ["check", "--json", str(path)])
    out = []
    for d in json.loads(result.stdout)["diagnostics"]:
        related = sorted((r["note"], r["line"], r["column"]) for r in d.get("related", []))
        out.append((d["severity"], d["code"], d["message"], d.get("hint"), max(d["line"], 1),
                    max(d["column"], 1), related))
    return sorted(out)


async def test_the_diagnostics_of_every_fixture_are_those_of_gisdsl_check(client):
    paths = sorted(FIXTURES.glob("*/*.gis")) + sorted(EXAMPLES.glob("*.gis"))
    for path in paths:
        found = await open_text(client, path, path.read_text(errors="replace"))
        assert as_check_prints(found) == check_json(path), path.name
        assert all(d.source == "gisdsl" for d in found)


async def test_editing_into_an_error_and_back_updates_the_diagnostics(client):
    path = EXAMPLES / "product_a.gis"
    text = path.read_text()
    clean = await open_text(client, path, text)
    assert [d for d in clean if d.severity == types.DiagnosticSeverity.Error] == []

    typo = await change_text(client, path, text.replace("stored pallet1", "stored palet1"))
    [error] = [d for d in typo if d.code == "unknown-name"]
    line = text.replace("stored pallet1", "stored palet1").splitlines().index(
        "item item[1..3] stored palet1")
    assert error.range == types.Range(types.Position(line, 23), types.Position(line, 29))
    assert error.message.startswith("unknown bench `palet1`; did you mean `pallet1`?")

    broken = await change_text(client, path, text.replace("room hall {", "room hall"))
    assert [d.code for d in broken] == ["syntax"]
    assert broken[0].message.startswith("missing `{` after the room name")

    assert await change_text(client, path, text) == clean


async def test_a_half_typed_or_binary_file_gets_a_diagnostic_and_the_server_keeps_answering(client):
    path = EXAMPLES / "half.gis"
    for text in ["", "scenario", "scenario s\nrobot r1,", "scenario s\x00\xff", "}{" * 500]:
        found = await open_text(client, path, text)
        assert found and all(d.severity == types.DiagnosticSeverity.Error for d in found), text
    symbols = await client.text_document_document_symbol_async(types.DocumentSymbolParams(
        types.TextDocumentIdentifier(path.as_uri())))
    assert symbols == []


def outline(symbols) -> list:
    return [(s.name, outline(s.children or [])) if s.children else s.name for s in symbols]


async def test_the_outline_lists_agents_rooms_benches_things_and_steps_by_item(client):
    path = EXAMPLES / "product_a.gis"
    await open_text(client, path, path.read_text())
    symbols = await client.text_document_document_symbol_async(types.DocumentSymbolParams(
        types.TextDocumentIdentifier(path.as_uri())))
    assert outline(symbols) == [
        "robot1", "human1", ("hall", ["pallet1", "workbench1"]), "item1", "item2", "item3",
        ("process", [("item1", ["step1", "step2"]), ("item2", ["step1"]), ("item3", ["step1"])])]
    for s in symbols:  # every child lies inside its parent, as editors expect
        for child in s.children or []:
            assert (s.range.start.line, s.range.start.character) <= (
                child.range.start.line, child.range.start.character)
            assert (child.range.end.line, child.range.end.character) <= (
                s.range.end.line, s.range.end.character)


async def test_the_outline_of_a_file_that_stopped_parsing_is_its_last_one(client):
    path = EXAMPLES / "product_a.gis"
    text = path.read_text()
    await open_text(client, path, text)
    await change_text(client, path, text + "\nrobot ,\n")
    symbols = await client.text_document_document_symbol_async(types.DocumentSymbolParams(
        types.TextDocumentIdentifier(path.as_uri())))
    assert [s.name for s in symbols][:2] == ["robot1", "human1"]


async def format_request(client: LanguageClient, path: Path):
    return await client.text_document_formatting_async(types.DocumentFormattingParams(
        types.TextDocumentIdentifier(path.as_uri()), types.FormattingOptions(4, True)))


async def test_formatting_gives_the_layout_of_gisdsl_fmt(client):
    path = EXAMPLES / "messy.gis"
    messy = "scenario   s\nrobot  r1 ,r2   # two\nroom hall { itemsbench p { agentposes 1 } }\n"
    await open_text(client, path, messy)
    [edit] = await format_request(client, path)
    assert edit.new_text == format_text(messy)
    assert edit.range == types.Range(types.Position(0, 0), types.Position(3, 0))

    await change_text(client, path, format_text(messy))
    assert list(await format_request(client, path)) == []

    await change_text(client, path, "scenario s\nrobot a,\n")
    assert await format_request(client, path) is None


async def test_after_a_burst_of_changes_the_last_diagnostics_are_those_of_the_newest_text(client):
    path = EXAMPLES / "burst.gis"
    text = (EXAMPLES / "product_a.gis").read_text()
    await open_text(client, path, text)
    uri = path.as_uri()
    benches = ["pallet2", "pallet3", "pallet4", "pallet5", "pallet6"]
    for bench in benches:  # sent at once, as fast typing does
        client.versions[uri] += 1
        client.text_document_did_change(types.DidChangeTextDocumentParams(
            types.VersionedTextDocumentIdentifier(uri=uri, version=client.versions[uri]),
            [types.TextDocumentContentChangeWholeDocument(
                text.replace("stored pallet1", f"stored {bench}"))]))

    async def newest_published():
        # read what the client kept, not each notification: two that arrive together are
        # one wakeup of the test, and waiting for the second would wait for ever
        while not any(d.message.startswith("unknown bench `pallet6`")
                      for d in client.diagnostics.get(uri, [])):
            await asyncio.sleep(0.05)

    await asyncio.wait_for(newest_published(), 60)  # a lost last check fails here, not hangs
    [error] = [d for d in client.diagnostics[uri] if d.code == "unknown-name"]
    assert error.message.startswith("unknown bench `pallet6`")
