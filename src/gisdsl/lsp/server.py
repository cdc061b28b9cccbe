"""The language server: diagnostics on open and on every change, the outline, formatting,
hover, definition, references, completion and rename.

Every request is answered from what the text gives: a file that does not parse still gets
its syntax error, and the outline, hover, definitions, references and completion of its
last version that parsed; nothing a user types can end the server (an unexpected failure is
logged to the client and the request answered empty). Only rename waits for a text that
parses, since it must see every reference.

Every position that comes from the editor or goes to it is converted by `lsp.convert`, with
the text it is about and the encoding negotiated at `initialize` (`positions`); the server
itself counts offsets in code points. `lsp.protocol` answers the messages that do not read.
"""

from __future__ import annotations

import asyncio
import functools
import logging
import re
from collections import OrderedDict
from pathlib import Path
from urllib.parse import unquote

import attrs

from lsprotocol import types
from pygls.exceptions import JsonRpcException
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from gisdsl import __version__
from gisdsl.diagnostics import GisError
from gisdsl.lsp.convert import UTF16, Positions, lsp_diagnostic, positions_of
from gisdsl.lsp.completion import completions
from gisdsl.lsp.hover import hover_text
from gisdsl.lsp.index import Moved, SymbolIndex
from gisdsl.lsp.protocol import GisProtocol, strict_converter
from gisdsl.lsp.rename import RenameRefused, rename_edits, renameable
from gisdsl.lsp.reparse import StatementParser
from gisdsl.lsp.symbols import document_symbols
from gisdsl.model import Scenario

log = logging.getLogger(__name__)
CHECKED_TEXTS = 8  # the texts whose diagnostics are kept
REQUEST_FAILED = -32803  # LSP's ErrorCodes.RequestFailed
INDEX_WHEN_IDLE = 0.5  # seconds without a change before the symbol index is built


class NotOpen(Exception):
    """A request about a document the client has not opened (or has closed): answered empty."""


class GisLanguageServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__("gisdsl", __version__,
                         text_document_sync_kind=types.TextDocumentSyncKind.Incremental,
                         protocol_cls=GisProtocol, converter_factory=strict_converter)
        self.last_parsed: dict[str, Parsed] = {}  # uri -> its last version that parsed
        self.indexes: dict[str, SymbolIndex] = {}  # uri -> the index of its last parsed text
        self.parsers: dict[str, StatementParser] = {}  # uri -> its parser (the last trees)
        # the answers of `check` for the last few texts (an undo, a typo put in and taken
        # out again, a save of what was just checked: published again without a new check)
        self.checked: OrderedDict[tuple[str, str], tuple[Parsed | None, list]] = OrderedDict()

    def path_of(self, uri: str) -> str:
        return to_fs_path(uri) or uri

    def positions(self, text: str) -> Positions:
        """The converter between the offsets of `text` and the editor's positions."""
        return positions_of(text, self.workspace.position_encoding or UTF16)

    def document(self, uri: str):
        """The open document (pygls would read a file that is not open from the disk)."""
        document = self.workspace.text_documents.get(unquote(uri))
        if document is None:
            raise NotOpen(uri)
        return document

    def report_server_error(self, error: Exception, source) -> None:
        """pygls's reading loop hands over a body that `json.loads` could not read: it is
        answered with a parse error (every other error is reported as pygls does)."""
        if source is JsonRpcException and isinstance(error, (ValueError, RecursionError)):
            self.protocol.unreadable(error)
            return
        super().report_server_error(error, source)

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
        document = self.workspace.text_documents.get(unquote(uri))
        if document is None:
            log.warning("%s is not open: not checked", uri)
            return
        text = document.source
        try:
            cached = self.checked.get((uri, text))
            if cached is None:
                cached = self._check(uri, text)
                self.checked[(uri, text)] = cached
                while len(self.checked) > CHECKED_TEXTS:
                    self.checked.popitem(last=False)
            else:
                self.checked.move_to_end((uri, text))
            parsed, diagnostics = cached
            if parsed is not None:  # a site that parses but does not check has an outline too
                self.last_parsed[uri] = parsed
        except Exception as exc:  # a bug of gisdsl must not end the session
            log.exception("checking %s failed", uri)
            self.window_log_message(types.LogMessageParams(
                types.MessageType.Error, f"gisdsl: checking {self.path_of(uri)} failed: "
                f"{type(exc).__name__}: {exc} (a bug of gisdsl; please report it)"))
            return
        self.text_document_publish_diagnostics(types.PublishDiagnosticsParams(
            uri=uri, version=document.version, diagnostics=diagnostics))

    def _check(self, uri: str, text: str) -> tuple[Parsed | None, list]:
        """What `gisdsl check` says of the text (parsed again only where it changed), and
        the text with its site when it parses, checked or not."""
        from gisdsl.check import action_kinds_for, checked

        convert, positions = self.uri_of(uri), self.positions(text)
        try:
            scenario = self.parsers.setdefault(uri, StatementParser()).parse(
                text, self.path_of(uri))
        except GisError as exc:
            return None, [lsp_diagnostic(d, convert, positions) for d in exc.diagnostics]
        try:
            site = checked(scenario)
            found, kinds = list(site.warnings), dict(site.kinds)
        except GisError as exc:
            found, kinds = exc.diagnostics, action_kinds_for(scenario)[0]
        return Parsed(scenario, text, kinds), [lsp_diagnostic(d, convert, positions)
                                               for d in found]

    def parsed_now(self, uri: str) -> Parsed | None:
        """The text in the editor now with its site, or None when it does not parse. A
        request sent right behind an edit may come before the edit's check: the text is
        checked (and its diagnostics published) first, and never parsed twice."""
        text = self.document(uri).source
        if (uri, text) not in self.checked:
            self.check_document(uri)
        cached = self.checked.get((uri, text))
        return cached[0] if cached is not None else None

    def newest_parsed(self, uri: str) -> Parsed | None:
        """The newest text that parsed, with its site: this one, or the last one that did."""
        return self.last_parsed.get(uri)

    def outline(self, uri: str) -> list[types.DocumentSymbol]:
        self.document(uri)
        parsed = self.newest_parsed(uri)
        if parsed is None:
            return []
        return document_symbols(parsed.site, self.positions(parsed.text))

    def index_of(self, uri: str) -> tuple[SymbolIndex | None, bool]:
        """The symbol index of the newest text that parsed, and whether it is the index of
        the text in the editor now (False: the file stopped parsing since)."""
        parsed = self.newest_parsed(uri)
        if parsed is None:
            return None, False
        index = self.indexes.get(uri)
        if index is None or index.source != parsed.text:
            index = self.indexes[uri] = SymbolIndex(parsed.site, parsed.text, parsed.kinds)
        return index, index.source == self.document(uri).source

    def name_at(self, uri: str, position: types.Position):
        """(index, occurrence, moved, range) of the name at the cursor, or None. `moved` is
        None when the index is of the text in the editor; on a text that stopped parsing it
        maps the places of the index's text into it, and a name typed in the edit itself is
        looked up by its word."""
        index, fresh = self.index_of(uri)
        if index is None:
            return None
        if fresh:
            occurrence = index.at(self.positions(index.source).offset(position))
            if occurrence is None:
                return None
            return index, occurrence, None, self.range_of(index, occurrence.start, occurrence.end)
        moved = Moved(index.source, self.document(uri).source)
        text = moved.new
        offset = self.positions(text).offset(position)
        start = offset - len(re.search(r"[a-z0-9_]*\Z", text[:offset]).group())
        word = re.match(r"[a-z0-9_]*", text[start:]).group()
        old = moved.to_old(start) if word else None
        occurrence = index.at(old) if old is not None else None
        if occurrence is None or moved.to_new(occurrence.start, len(word)) != start \
                or occurrence.text != word:
            # a name typed in the edit, or one that moved: looked up by its word
            occurrence = next((o for o in index.occurrences if o.text == word), None)
            if occurrence is None:
                return None
        return index, occurrence, moved, self.positions(text).range(start, start + len(word))

    def range_of(self, index: SymbolIndex, start: int, end: int) -> types.Range:
        return self.positions(index.source).range(start, end)

    def places(self, params, pick) -> list[types.Location]:
        """The places `pick(index, occurrence)` gives for the name at the cursor; from the
        index of an older text, those that are still where they were (moved with the edit)."""
        uri = params.text_document.uri
        found = self.name_at(uri, params.position)
        if found is None:
            return []
        index, occurrence, moved, _ = found
        out = []
        for o in pick(index, occurrence):
            if moved is None:
                out.append(types.Location(uri, self.range_of(index, o.start, o.end)))
                continue
            start = moved.to_new(o.start, len(o.text))
            if start is not None and moved.new[start:start + len(o.text)] == o.text:
                out.append(types.Location(uri, self.positions(moved.new).range(
                    start, start + len(o.text))))
        return out

    def renaming(self, uri: str, position: types.Position):
        """The index of the text in the editor and the name to rename; a rename sent right
        behind an edit has the edit checked first (it is no text that stopped parsing)."""
        self.parsed_now(uri)
        index, fresh = self.index_of(uri)
        if index is None or not fresh:
            raise RenameRefused("the file does not parse: fix its syntax errors first (a "
                                "rename needs every reference)")
        occurrence = index.at(self.positions(index.source).offset(position))
        if occurrence is None:
            raise RenameRefused("no name of the site here")
        return index, occurrence

    def forget(self, uri: str) -> None:
        self.last_parsed.pop(uri, None)
        self.indexes.pop(uri, None)
        self.parsers.pop(uri, None)
        for key in [k for k in self.checked if k[0] == uri]:
            del self.checked[key]


@attrs.frozen
class Parsed:
    """A text that parsed, its site and the action kinds it may use."""

    site: Scenario
    text: str
    kinds: dict = attrs.field(eq=False)


def answering(default, refusals: bool = False):
    """A request handler that answers `default` when it fails (logged: a bug of gisdsl must
    not end the session); with `refusals`, a refused rename is an error the editor shows."""
    def wrap(handler):
        @functools.wraps(handler)
        def answer(ls, params):
            try:
                return handler(ls, params)
            except RenameRefused as exc:
                if refusals:
                    raise JsonRpcException(str(exc), code=REQUEST_FAILED) from None
                return default
            except NotOpen as exc:
                log.warning("%s of %s, which is not open: answered %r", handler.__name__,
                            exc, default)
                return default
            except Exception as exc:
                log.exception("%s failed", handler.__name__)
                ls.window_log_message(types.LogMessageParams(
                    types.MessageType.Error, f"gisdsl: {handler.__name__} failed: "
                    f"{type(exc).__name__}: {exc} (a bug of gisdsl; please report it)"))
                return default
        return answer
    return wrap


def build_server() -> GisLanguageServer:
    """A new server with its features (tests and `gisdsl lsp` each build their own)."""
    server = GisLanguageServer()
    register_documents(server)
    register_navigation(server)
    register_editing(server)
    return server


def register_documents(server: GisLanguageServer) -> None:
    """Open, change, save and close: each (but close) checks the text and publishes what
    `gisdsl check` says of it."""

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: GisLanguageServer, params: types.DidOpenTextDocumentParams) -> None:
        ls.check_document(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    async def did_change(ls: GisLanguageServer, params: types.DidChangeTextDocumentParams) -> None:
        await asyncio.sleep(0)  # let the changes that are already queued land first
        uri = params.text_document.uri
        if version_of(ls, uri) != params.text_document.version:
            return  # typing went on (or the file was closed): the newest change checks it
        ls.check_document(uri)
        # when typing pauses, the symbol index of the new text is built, so that the next
        # hover or definition is answered at once
        await asyncio.sleep(INDEX_WHEN_IDLE)
        if version_of(ls, uri) == params.text_document.version:
            try:
                ls.index_of(uri)
            except Exception:  # answered (and reported) by the request that needs it
                log.exception("indexing %s failed", uri)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: GisLanguageServer, params: types.DidSaveTextDocumentParams) -> None:
        ls.check_document(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: GisLanguageServer, params: types.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        ls.forget(uri)
        ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))


def version_of(ls: GisLanguageServer, uri: str) -> int | None:
    document = ls.workspace.text_documents.get(unquote(uri))
    return document.version if document is not None else None


def register_navigation(server: GisLanguageServer) -> None:
    """The outline, hover, definition and references: read from the newest text that parsed."""

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    @answering([])
    def outline(ls: GisLanguageServer, params: types.DocumentSymbolParams):
        return ls.outline(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    @answering(None)
    def hover(ls: GisLanguageServer, params: types.HoverParams):
        found = ls.name_at(params.text_document.uri, params.position)
        if found is None:
            return None
        index, occurrence, moved, rng = found
        text = hover_text(index, occurrence)
        if moved is not None:
            text += "\n\n*(from the last version of the file that parsed)*"
        return types.Hover(types.MarkupContent(types.MarkupKind.Markdown, text), range=rng)

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    @answering([])
    def definition(ls: GisLanguageServer, params: types.DefinitionParams):
        return ls.places(params, lambda index, o: index.definitions(o.keys))

    @server.feature(types.TEXT_DOCUMENT_REFERENCES)
    @answering([])
    def references(ls: GisLanguageServer, params: types.ReferenceParams):
        return ls.places(params, lambda index, o: index.references(
            o.keys, params.context.include_declaration))


def register_editing(server: GisLanguageServer) -> None:
    """Formatting, completion and rename: the features that change the text."""

    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    @answering(None)
    def formatting(ls: GisLanguageServer, params: types.DocumentFormattingParams):
        """The whole text in the layout of `gisdsl fmt`, from the text the check parsed;
        nothing for a file that does not parse (its diagnostics say why)."""
        from gisdsl.format import format_parsed_text

        uri = params.text_document.uri
        parsed = ls.parsed_now(uri)
        if parsed is None:
            return None
        text = parsed.text
        formatted = format_parsed_text(text, ls.path_of(uri))
        if formatted == text:
            return []
        return [types.TextEdit(ls.positions(text).range(0, len(text)), formatted)]

    @server.feature(types.TEXT_DOCUMENT_COMPLETION,
                    types.CompletionOptions(trigger_characters=["."]))
    @answering([])
    def completion(ls: GisLanguageServer, params: types.CompletionParams):
        uri = params.text_document.uri
        text = ls.document(uri).source
        index, _ = ls.index_of(uri)
        offset = ls.positions(text).offset(params.position)
        return types.CompletionList(is_incomplete=False, items=completions(index, text, offset))

    @server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
    @answering(None, refusals=True)
    def prepare_rename(ls: GisLanguageServer, params: types.PrepareRenameParams):
        index, occurrence = ls.renaming(params.text_document.uri, params.position)
        renameable(index, occurrence)
        return types.PrepareRenamePlaceholder(ls.range_of(index, occurrence.start, occurrence.end),
                                              occurrence.text)

    @server.feature(types.TEXT_DOCUMENT_RENAME)
    @answering(None, refusals=True)
    def rename(ls: GisLanguageServer, params: types.RenameParams):
        uri = params.text_document.uri
        index, occurrence = ls.renaming(uri, params.position)
        edits = rename_edits(index, occurrence.start, params.new_name)
        return types.WorkspaceEdit(changes={uri: [
            types.TextEdit(ls.range_of(index, a, b), new) for a, b, new in edits]})
