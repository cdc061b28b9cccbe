"""The server's handlers in-process, where the work they do can be counted: formatting reads
the text the check has just parsed, so gisdsl's parser is not run again to find the text's
errors (issue 21: formatting parsed twice, 1.2 s at 2,000 lines); a request that comes right
behind an edit, before the edit's own check, has the edit checked first."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from lsprotocol import types

from gisdsl.format import _parser as layout_parser, format_text
from gisdsl.lsp.server import build_server
from gisdsl.parse import parser

ROOT = Path(__file__).resolve().parents[2]
SITE = (ROOT / "examples" / "custom_grippers.gis").read_text()
URI = "file:///site/custom_grippers.gis"


class Sink:
    """Where the server writes its messages (none is read here)."""

    def write(self, data: bytes) -> None:
        pass


def finished(generator):
    """The value a pygls generator handler returns, run to its end."""
    try:
        while True:
            next(generator)
    except StopIteration as stop:
        return stop.value


@pytest.fixture
def server():
    server = build_server()
    server.protocol.set_writer(Sink())
    finished(server.protocol.lsp_initialize(types.InitializeParams(
        capabilities=types.ClientCapabilities())))
    return server


def counted(monkeypatch, lark) -> list:
    calls = []
    parse = lark.parse

    def counting(*args, **kwargs):
        calls.append(args[0] if args else "")
        return parse(*args, **kwargs)
    monkeypatch.setattr(lark, "parse", counting)
    return calls


def format_request(server) -> list[types.TextEdit] | None:
    handler = server.protocol.fm.features[types.TEXT_DOCUMENT_FORMATTING]
    return handler(types.DocumentFormattingParams(types.TextDocumentIdentifier(URI),
                                                  types.FormattingOptions(4, True)))


def test_formatting_a_checked_document_runs_only_the_layout_s_own_parse(server, monkeypatch):
    text = SITE.replace("robot robot1", "robot   robot1")
    server.protocol.workspace.put_text_document(types.TextDocumentItem(URI, "gis", 1, text))
    server.check_document(URI)
    formatted = format_text(text)
    gisdsl_parses = counted(monkeypatch, parser())
    layout_parses = counted(monkeypatch, layout_parser()[0])
    [edit] = format_request(server)
    assert edit.new_text == formatted
    assert gisdsl_parses == []
    assert len(layout_parses) == 1  # the layout needs every token and comment: its own tree


def test_a_document_formatted_before_its_edit_was_checked_is_checked_once(server, monkeypatch):
    """A format on save comes right behind the edit: the edit is checked (and published)
    first, then formatted from what that check parsed."""
    text = SITE
    server.protocol.workspace.put_text_document(types.TextDocumentItem(URI, "gis", 1, text))
    server.check_document(URI)
    edited = text.replace("robot robot1", "robot   robot1")
    server.protocol.workspace.update_text_document(
        types.VersionedTextDocumentIdentifier(version=2, uri=URI),
        types.TextDocumentContentChangeWholeDocument(edited))
    formatted = format_text(edited)
    gisdsl_parses = counted(monkeypatch, parser())
    [edit] = format_request(server)
    assert edit.new_text == formatted
    assert len(gisdsl_parses) == 1  # the one statement the edit touched, by the check
    assert (URI, edited) in server.checked


def test_a_document_that_does_not_parse_is_not_formatted_nor_parsed_again(server, monkeypatch):
    text = "scenario s\nrobot a,\n"
    server.protocol.workspace.put_text_document(types.TextDocumentItem(URI, "gis", 1, text))
    server.check_document(URI)
    gisdsl_parses = counted(monkeypatch, parser())
    assert format_request(server) is None
    assert gisdsl_parses == []


def test_a_rename_right_behind_an_edit_renames_in_the_edited_text(server):
    text = SITE
    server.protocol.workspace.put_text_document(types.TextDocumentItem(URI, "gis", 1, text))
    server.check_document(URI)
    edited = "# a comment above everything\n" + text
    server.protocol.workspace.update_text_document(
        types.VersionedTextDocumentIdentifier(version=2, uri=URI),
        types.TextDocumentContentChangeWholeDocument(edited))
    line = next(k for k, row in enumerate(edited.split("\n")) if row.startswith("robot robot1"))
    rename = server.protocol.fm.features[types.TEXT_DOCUMENT_RENAME]
    found = rename(types.RenameParams(types.TextDocumentIdentifier(URI),
                                      types.Position(line, 7), "arm1"))
    assert found is not None  # not "the file does not parse"
    assert {e.range.start.line for e in found.changes[URI]} == {
        k for k, row in enumerate(edited.split("\n"))
        if re.search(r"\brobot1\b", row.partition("#")[0])}
