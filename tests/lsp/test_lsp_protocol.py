"""Every request gets an answer: `gisdsl lsp` started as an editor starts it, sent raw
JSON-RPC frames (what a client library would refuse to write: a position of -1, params of
the wrong type, a body that is not JSON), each answered with its JSON-RPC error, and the
server answering the next request as before.

Each answer is read with a bounded wait, so a request the server drops fails its test
instead of hanging it; the waits never decide anything else (the messages are checked once
the answer to a later request, sent after them, has come)."""

from __future__ import annotations

import json
import queue
import subprocess
import threading

import pytest

from lsp_support import EXAMPLES, GISDSL

HANG = 60  # seconds: only a server that never answers waits this long
URI = (EXAMPLES / "product_a.gis").as_uri()
TEXT = (EXAMPLES / "product_a.gis").read_text()
NOT_OPEN = (EXAMPLES / "never_opened.gis").as_uri()


class RawServer:
    """`gisdsl lsp` over pipes, with a thread that reads its frames into a queue."""

    def __init__(self, log_path):
        self.log = open(log_path, "wb")
        self.process = subprocess.Popen([GISDSL, "lsp"], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, stderr=self.log)
        self.frames: queue.Queue = queue.Queue()
        self.seen: list[dict] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        out = self.process.stdout
        while True:
            length = None
            while (line := out.readline()) not in (b"\r\n", b""):
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":")[1])
            if not line or length is None:
                self.frames.put(None)
                return
            self.frames.put(json.loads(out.read(length)))

    def send(self, body: bytes | dict) -> None:
        data = body if isinstance(body, bytes) else json.dumps(body).encode()
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(data) + data)
        self.process.stdin.flush()

    def answer(self, msg_id) -> dict:
        """Read until the answer to `msg_id` (everything read on the way is kept)."""
        while True:
            try:
                frame = self.frames.get(timeout=HANG)
            except queue.Empty:
                pytest.fail(f"no answer to request {msg_id!r} within {HANG} s")
            assert frame is not None, "the server closed its output"
            self.seen.append(frame)
            if "method" not in frame and frame.get("id") == msg_id:
                return frame

    def errors(self) -> dict:
        """The error codes of the answers read so far, by id (`None`: id null)."""
        out: dict = {}
        for frame in self.seen:
            if "error" in frame:
                out.setdefault(frame["id"], []).append(frame["error"]["code"])
        return out

    def logged(self, kind: int) -> list[str]:
        return [f["params"]["message"] for f in self.seen
                if f.get("method") == "window/logMessage" and f["params"]["type"] == kind]

    def close(self) -> int:
        self.send({"jsonrpc": "2.0", "id": "bye", "method": "shutdown"})
        self.answer("bye")
        self.send({"jsonrpc": "2.0", "method": "exit"})
        try:
            return self.process.wait(timeout=HANG)
        finally:
            self.log.close()


def request(msg_id, method: str, params=None, **envelope) -> dict:
    body = {"jsonrpc": "2.0", "id": msg_id, "method": method, **envelope}
    if params is not None:
        body["params"] = params
    return body


def at(line, character, uri: str = URI) -> dict:
    return {"textDocument": {"uri": uri}, "position": {"line": line, "character": character}}


def hover_of_robot1(server: RawServer, msg_id) -> dict:
    line = TEXT.split("\n").index("robot robot1")
    server.send(request(msg_id, "textDocument/hover", at(line, 8)))
    return server.answer(msg_id)


@pytest.fixture
def server(tmp_path):
    """A server after initialize, with product_a.gis open."""
    raw = RawServer(tmp_path / "server.log")
    raw.send(request(0, "initialize", {"processId": None, "rootUri": None, "capabilities": {}}))
    assert "result" in raw.answer(0)
    raw.send({"jsonrpc": "2.0", "method": "initialized", "params": {}})
    raw.send({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument": {
        "uri": URI, "languageId": "gis", "version": 1, "text": TEXT}}})
    yield raw
    if raw.process.poll() is None:
        assert raw.close() == 0
    assert b"a bug of gisdsl" not in (tmp_path / "server.log").read_bytes()


def test_every_request_with_invalid_params_is_answered_with_invalid_params(server):
    bad = {
        1: at(-1, 0),                                   # a negative line
        2: at(0, 2 ** 40),                              # past what LSP's uinteger holds
        3: "robot1",                                    # params that are a string
        4: at("3", 0),                                  # a line given as a string
        5: {"textDocument": {"uri": 7}, "position": {"line": 0, "character": 0}},
        6: {"textDocument": {"uri": URI}},              # no position
        7: None,                                        # no params at all
    }
    for msg_id, params in bad.items():
        server.send(request(msg_id, "textDocument/hover", params))
    server.send(request(8, "textDocument/hover", at(0, 0), jsonrpc="1.0"))
    assert "result" in hover_of_robot1(server, 9)  # still answering, after all of them
    assert server.errors() == {**{k: [-32602] for k in bad}, 8: [-32600]}
    [message] = [f["error"]["message"] for f in server.seen if f.get("id") == 1]
    assert "position" in message  # it says what was wrong


def test_a_body_that_is_not_json_is_answered_with_a_parse_error(server):
    server.send(b'{"jsonrpc": "2.0", "id": 1, "method": ')
    server.send(b'\xff\xfe not utf-8')
    server.send(b"[" * 100_000)
    assert "result" in hover_of_robot1(server, 2)
    assert server.errors() == {None: [-32700, -32700, -32700]}


def test_what_is_no_request_of_json_rpc_is_answered_with_invalid_request(server):
    server.send(b"[]")  # a batch: LSP has none
    server.send(b"42")
    server.send({"jsonrpc": "2.0", "id": [1], "method": "textDocument/hover", "params": at(0, 0)})
    server.send({"jsonrpc": "2.0", "id": 3, "method": 17})
    server.send(request(4, "gisdsl/noSuchMethod"))
    server.send({"jsonrpc": "2.0", "method": "gisdsl/noSuchNotification"})  # no answer
    assert "result" in hover_of_robot1(server, 5)
    assert server.errors() == {None: [-32600, -32600, -32600], 3: [-32600], 4: [-32601]}
    assert server.logged(2) == []  # an unknown notification is no one's mistake


def test_a_request_about_a_document_never_opened_gets_an_empty_answer(server):
    asked = {"textDocument/completion": [], "textDocument/hover": None,
             "textDocument/definition": [], "textDocument/references": [],
             "textDocument/documentSymbol": [], "textDocument/formatting": None,
             "textDocument/prepareRename": None}
    for k, method in enumerate(asked, start=1):
        params = at(0, 0, NOT_OPEN)
        if method == "textDocument/references":
            params["context"] = {"includeDeclaration": True}
        if method in ("textDocument/documentSymbol", "textDocument/formatting"):
            params = {"textDocument": {"uri": NOT_OPEN},
                      "options": {"tabSize": 4, "insertSpaces": True}}
            if method == "textDocument/documentSymbol":
                del params["options"]
        server.send(request(k, method, params))
        answer = server.answer(k)
        assert answer.get("result", "no result") in (asked[method], {"isIncomplete": False,
                                                                     "items": []}), method
    assert server.logged(1) == []  # no error: nothing went wrong in gisdsl


def test_a_notification_that_does_not_read_is_logged_and_the_document_kept(server):
    server.send({"jsonrpc": "2.0", "method": "textDocument/didChange",
                 "params": {"textDocument": {"uri": URI}, "contentChanges": "all of it"}})
    assert hover_of_robot1(server, 1)["result"]["contents"]["value"].startswith("**robot**")
    assert any("didChange" in m for m in server.logged(2))  # a warning


def test_requests_before_initialize_and_after_shutdown_are_answered_with_errors(tmp_path):
    raw = RawServer(tmp_path / "server.log")
    raw.send(request(1, "textDocument/hover", at(0, 0)))
    raw.answer(1)
    raw.send(request(2, "initialize", {"processId": None, "rootUri": None, "capabilities": {}}))
    raw.answer(2)
    raw.send(request(3, "shutdown"))
    raw.answer(3)
    raw.send(request(4, "textDocument/hover", at(0, 0)))
    raw.answer(4)
    assert raw.errors() == {1: [-32002], 4: [-32600]}
    raw.send({"jsonrpc": "2.0", "method": "exit"})
    assert raw.process.wait(timeout=HANG) == 0
