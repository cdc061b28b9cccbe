"""The language server: diagnostics on open and on every change, the outline, formatting.

Every request is answered from what the text gives: a file that does not parse still gets
its syntax error and the outline of its last version that parsed; nothing a user types can
end the server (an unexpected failure is logged and the request answered empty).
"""

from __future__ import annotations

import asyncio
import logging
from pathlib import Path

from lsprotocol import types
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from gisdsl import __version__
from gisdsl.diagnostics import GisError
from gisdsl.lsp.convert import lsp_diagnostic
from gisdsl.lsp.symbols import document_symbols
from gisdsl.model import Scenario

log = logging.getLogger(__name__)


class GisLanguageServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__("gisdsl", __version__,
                         text_document_sync_kind=types.TextDocumentSyncKind.Full)
        self.last_parsed: dict[str, Scenario] = {}  # uri -> the site of its last version that parsed
        self.unchecked_outline: dict[str, str] = {}  # uri -> a newer text with errors, not parsed yet

    def path_of(self, uri: str) -> str:
        return to_fs_path(uri) or uri

    def uri_of(self, document_uri: str):
        """gisdsl names a file by its path; positions in the open document map back to it."""
        path = self.path_of(document_uri)

        def convert(name: str) -> str:
            if name == path or name in ("<string>", "<unknown>"):
                return document_uri
            return from_fs_path(str(Path(name).resolve())) or document_uri
        return convert

    def check_document(self, uri: str) -> None:
        """Parse and check the text as `gisdsl check` does, and publish what it says."""
        from gisdsl.check import load_text

        document = self.workspace.get_text_document(uri)
        path = self.path_of(uri)
        try:
            try:
                checked = load_text(document.source, path)
                found = list(checked.warnings)
                self.last_parsed[uri] = checked.scenario
                self.unchecked_outline.pop(uri, None)
            except GisError as exc:
                found = exc.diagnostics
                # a site that parses but does not check still has an outline: parsed when
                # it is asked for, not on every keystroke
                self.unchecked_outline[uri] = document.source
            convert = self.uri_of(uri)
            diagnostics = [lsp_diagnostic(d, convert) for d in found]
        except Exception as exc:  # a bug of gisdsl must not end the session
            log.exception("checking %s failed", uri)
            self.window_log_message(types.LogMessageParams(
                types.MessageType.Error, f"gisdsl: checking {path} failed: "
                f"{type(exc).__name__}: {exc} (a bug of gisdsl; please report it)"))
            return
        self.text_document_publish_diagnostics(types.PublishDiagnosticsParams(
            uri=uri, version=document.version, diagnostics=diagnostics))

    def outline_site(self, uri: str) -> Scenario | None:
        """The site of the newest text that parses: this one, or the last one that did."""
        from gisdsl.parse import parse_text

        text = self.unchecked_outline.pop(uri, None)
        if text is not None:
            try:
                self.last_parsed[uri] = parse_text(text, self.path_of(uri))
            except GisError:
                pass
        return self.last_parsed.get(uri)


def build_server() -> GisLanguageServer:
    """A new server with its features (tests and `gisdsl lsp` each build their own)."""
    server = GisLanguageServer()

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: GisLanguageServer, params: types.DidOpenTextDocumentParams) -> None:
        ls.check_document(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    async def did_change(ls: GisLanguageServer, params: types.DidChangeTextDocumentParams) -> None:
        await asyncio.sleep(0)  # let the changes that are already queued land first
        uri = params.text_document.uri
        if ls.workspace.get_text_document(uri).version != params.text_document.version:
            return  # typing went on: the handler of the newest change checks it
        ls.check_document(uri)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: GisLanguageServer, params: types.DidSaveTextDocumentParams) -> None:
        ls.check_document(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: GisLanguageServer, params: types.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        ls.last_parsed.pop(uri, None)
        ls.unchecked_outline.pop(uri, None)
        ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def symbols(ls: GisLanguageServer, params: types.DocumentSymbolParams):
        try:
            site = ls.outline_site(params.text_document.uri)
            return document_symbols(site) if site is not None else []
        except Exception:
            log.exception("the outline of %s failed", params.text_document.uri)
            return []

    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: GisLanguageServer, params: types.DocumentFormattingParams):
        """The whole text in the layout of `gisdsl fmt`; nothing for a file that does not
        parse (its diagnostics say why)."""
        from gisdsl.format import format_text

        document = ls.workspace.get_text_document(params.text_document.uri)
        try:
            formatted = format_text(document.source, ls.path_of(document.uri))
        except GisError:
            return None
        except Exception:
            log.exception("formatting %s failed", document.uri)
            return None
        if formatted == document.source:
            return []
        lines = document.source.split("\n")
        end = types.Position(len(lines) - 1, len(lines[-1]))
        return [types.TextEdit(types.Range(types.Position(0, 0), end), formatted)]

    return server


