"""The JSON-RPC side of the server: every request gets an answer, every edit lands where the
editor made it.

pygls reads a message in one loop (`pygls.io_.run_async`): `json.loads` with the protocol's
`structure_message` as its object hook, then `handle_message`. A message that did not read
raised out of that loop, which only logs: the request was never answered and the client
waited for ever. So here:

- `structure_message` leaves every JSON object a dict, and `handle_message` reads the whole
  message: its envelope first (an object, `"jsonrpc": "2.0"`, a method that is a string, an
  id that is a number or a string), then its params, with pygls's converter made strict about
  JSON's types (`strict_converter`: a line is an integer, not `"3"` or `2.5`). What does not
  read is answered with its JSON-RPC error: -32600 invalid request (also for a request after
  `shutdown`), -32602 invalid params, -32601 an unknown method, -32002 a request before
  `initialize`. A notification has no answer: one that does not read is logged to the client;
- a body that is not JSON (or not UTF-8) fails inside `json.loads`, before any hook, and
  pygls's loop hands that error to the server's `report_server_error`, which answers it here
  with -32700, id null (`unreadable`);
- `textDocument/didChange` applies each change itself (`changed_text`), its range converted by
  `lsp.convert` from the negotiated encoding (pygls's own edit counts lines as
  `str.splitlines` does, at a form feed or U+2028 too, which the editor does not).
"""

from __future__ import annotations

import logging
from typing import Any
from urllib.parse import unquote

from cattrs import Converter
from lsprotocol import types
from pygls.protocol import LanguageServerProtocol, default_converter, lsp_method

from gisdsl.lsp.convert import UTF16, positions_of

log = logging.getLogger(__name__)

PARSE_ERROR, INVALID_REQUEST, METHOD_NOT_FOUND, INVALID_PARAMS = -32700, -32600, -32601, -32602
INTERNAL_ERROR, NOT_INITIALIZED = -32603, -32002


class Refused(Exception):
    """A message that cannot be handled: the error to answer it with (when it is a request)."""

    def __init__(self, code: int, message: str, msg_id: Any = None, request: bool = True):
        super().__init__(message)
        self.code, self.msg_id, self.request = code, msg_id, request


def _strict(kind, also=()):
    def structure(value, _type):
        if type(value) is kind or type(value) in also:
            return kind(value)
        raise TypeError(f"expected {'a number' if kind is float else f'a JSON {kind.__name__}'}"
                        f", not {value!r}"[:120])
    return structure


def strict_converter() -> Converter:
    """pygls's converter, but a JSON value must have the type the protocol says (cattrs would
    make `"3"` or `2.5` a line, and `7` a uri)."""
    converter = default_converter()
    converter.register_structure_hook(int, _strict(int))
    converter.register_structure_hook(float, _strict(float, (int,)))
    converter.register_structure_hook(str, _strict(str))
    converter.register_structure_hook(bool, _strict(bool))
    return converter


def _why(exc: Exception) -> str:
    """What was wrong with the params, in cattrs' words (`... @ $.params.position.line`)."""
    try:
        from cattrs.v import transform_error

        return "; ".join(transform_error(exc, path="$"))[:500]
    except Exception:
        return f"{type(exc).__name__}: {exc}"[:500]


def _request_id(message: dict) -> Any:
    msg_id = message.get("id")
    if isinstance(msg_id, str) or (type(msg_id) is int):
        return msg_id
    return None


def changed_text(text: str, changes, encoding: str) -> str:
    """The text after the changes of one didChange, in order; a change with a range replaces
    that range (its positions in the encoding of the session), one without all of the text."""
    for change in changes:
        if isinstance(change, types.TextDocumentContentChangePartial):
            positions = positions_of(text, encoding)
            start, end = positions.offset(change.range.start), positions.offset(change.range.end)
            start, end = min(start, end), max(start, end)
            text = text[:start] + change.text + text[end:]
        else:
            text = change.text
    return text


class GisProtocol(LanguageServerProtocol):
    """pygls's protocol, answering every request (see the module's docstring)."""

    def structure_message(self, data: dict) -> dict:
        return data  # read whole, by handle_message

    def handle_message(self, message: Any) -> None:
        try:
            structured = self._read(message)
        except Refused as refused:
            self._refuse(refused, message)
            return
        if structured is None:
            return
        try:
            super().handle_message(structured)
        except Exception as exc:  # pygls answers what its handlers raise: this is a bug
            log.exception("handling a message failed")
            if hasattr(structured, "id") and hasattr(structured, "method"):
                self._refuse(Refused(INTERNAL_ERROR, f"{type(exc).__name__}: {exc}",
                                     structured.id), message)

    def _read(self, message: Any):
        """The message structured as pygls handles it, or `Refused`."""
        if not isinstance(message, dict):
            raise Refused(INVALID_REQUEST, "a message is a JSON object (LSP has no batches)")
        msg_id = _request_id(message)
        method = message.get("method")
        is_request = "id" in message and "method" in message
        if message.get("jsonrpc") != "2.0":
            raise Refused(INVALID_REQUEST, 'the message must say "jsonrpc": "2.0"', msg_id,
                          "method" in message)
        if "method" in message and not isinstance(method, str):
            raise Refused(INVALID_REQUEST, "the method must be a string", msg_id, is_request)
        if "id" in message and msg_id is None:
            raise Refused(INVALID_REQUEST, "the id must be a number or a string", None,
                          "method" in message)
        if "method" not in message:
            if "id" not in message or ("result" in message) == ("error" in message):
                raise Refused(INVALID_REQUEST, "neither a request, a notification nor a response")
            return self._structured(message, False)
        if self._workspace is None and method not in (types.INITIALIZE, types.EXIT):
            raise Refused(NOT_INITIALIZED, f"{method} before initialize", msg_id, is_request)
        if is_request and self._shutdown:
            raise Refused(INVALID_REQUEST, f"{method} after shutdown", msg_id)
        if self.get_message_type(method) is None and not self._known(method):
            if is_request:
                raise Refused(METHOD_NOT_FOUND, f"no method {method!r}", msg_id)
            log.info("ignored the notification %r (no such method)", method)
            return None
        if "params" in message and not isinstance(message["params"], (dict, list)) \
                and message["params"] is not None:
            raise Refused(INVALID_PARAMS, f"the params of {method} must be an object", msg_id,
                          is_request)
        return self._structured(message, is_request)

    def _known(self, method: str) -> bool:
        return method in self.fm.features or method in self.fm.builtin_features

    def _structured(self, message: dict, is_request: bool):
        try:
            return super().structure_message(message)
        except Exception as exc:
            cause = exc.__cause__ or exc
            raise Refused(INVALID_PARAMS, f"invalid params of {message.get('method', 'a response')}"
                          f": {_why(cause)}", _request_id(message), is_request) from None

    def _refuse(self, refused: Refused, message: Any) -> None:
        if refused.request:
            log.warning("answered with error %s: %s", refused.code, refused)
            self._send_data({"jsonrpc": "2.0", "id": refused.msg_id,
                             "error": {"code": refused.code, "message": str(refused)}})
            return
        log.warning("dropped a message: %s", refused)
        if self._workspace is not None:  # the client can show it (it did not ask for an answer)
            self._server.window_log_message(types.LogMessageParams(
                types.MessageType.Warning, f"gisdsl: ignored a message: {refused}"))

    def unreadable(self, error: Exception) -> None:
        """Answer a body that is not JSON: -32700, with id null (none could be read)."""
        self._refuse(Refused(PARSE_ERROR, f"the message is not JSON: {error}"[:300]), None)

    @lsp_method(types.TEXT_DOCUMENT_DID_CHANGE)
    def lsp_text_document__did_change(self, params: types.DidChangeTextDocumentParams):
        """The document's text after the edits, converted here (not by pygls)."""
        uri = params.text_document.uri
        document = self.workspace.text_documents.get(unquote(uri))
        if document is None:
            log.warning("didChange of %s, which is not open: ignored", uri)
            return
        encoding = self.workspace.position_encoding or UTF16
        text = changed_text(document.source, params.content_changes, encoding)
        self.workspace.update_text_document(params.text_document,
                                            types.TextDocumentContentChangeWholeDocument(text))
        if (handler := self.fm.features.get(types.TEXT_DOCUMENT_DID_CHANGE)) is not None:
            yield handler, (params,), None
