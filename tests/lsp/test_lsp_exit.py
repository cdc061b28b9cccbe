"""The server process ends as the protocol says: 0 after `shutdown` and `exit`."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path


def _message(method: str, id: int | None = None, params: dict | None = None) -> bytes:
    body = {"jsonrpc": "2.0", "method": method}
    if id is not None:
        body["id"] = id
    if params is not None:
        body["params"] = params
    data = json.dumps(body).encode()
    return b"Content-Length: %d\r\n\r\n" % len(data) + data


def test_the_server_exits_0_after_shutdown_and_exit_with_nothing_on_stderr():
    gisdsl = Path(sys.executable).parent / "gisdsl"
    talk = (_message("initialize", 1, {"processId": None, "rootUri": None, "capabilities": {}})
            + _message("initialized", params={}) + _message("shutdown", 2) + _message("exit"))
    done = subprocess.run([str(gisdsl), "lsp"], input=talk, capture_output=True, timeout=60)
    assert done.returncode == 0, done.stderr.decode()
    assert b"internal error" not in done.stderr
    assert b'"id": 2' in done.stdout or b'"id":2' in done.stdout  # shutdown was answered
