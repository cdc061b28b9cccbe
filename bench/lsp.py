"""How fast `gisdsl lsp` answers an edit: the time from a `didChange` to its diagnostics, and
of a formatting request, on generated sites up to about 2,000 lines, against issue 12's
budget of 200 ms for diagnostics. The server runs as an editor starts it (`gisdsl lsp` over
stdio); each figure is the median of the edits (a typo put in and taken out again).

    .venv/bin/python bench/lsp.py
"""

from __future__ import annotations

import asyncio
import shutil
import statistics
import sys
import time
from pathlib import Path

from lsprotocol import types
from pygls.lsp.client import LanguageClient

sys.path.insert(0, str(Path(__file__).parent))

from sites import generated_site  # noqa: E402

BUDGET = 0.200  # seconds from an edit to its diagnostics (issue 12)
EDITS = 6
SIZES = [(60, 4, 10), (125, 6, 20), (250, 10, 40), (380, 16, 60)]
GISDSL = shutil.which("gisdsl", path=str(Path(sys.executable).parent)) or "gisdsl"


async def main() -> None:
    client = LanguageClient("gisdsl-bench", "1")
    arrived: asyncio.Queue = asyncio.Queue()

    @client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def diagnostics(params: types.PublishDiagnosticsParams) -> None:
        arrived.put_nowait(time.perf_counter())

    await client.start_io(GISDSL, "lsp")
    await client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities()))
    client.initialized(types.InitializedParams())
    print(f"{'lines':>6} {'steps':>6} {'open':>8} {'edit':>8} {'format':>8} {'edit/budget':>11}")
    for n, (items, agents, benches) in enumerate(SIZES):
        text = generated_site(items, agents, benches)
        lines = text.count("\n")
        uri = Path(f"/tmp/bench-{n}.gis").as_uri()
        start = time.perf_counter()
        client.text_document_did_open(types.DidOpenTextDocumentParams(
            types.TextDocumentItem(uri, "gis", 1, text)))
        opened = await arrived.get() - start
        typo = text.replace("stored tools1", "stored tols1", 1)
        times = []
        for k in range(EDITS):
            start = time.perf_counter()
            client.text_document_did_change(types.DidChangeTextDocumentParams(
                types.VersionedTextDocumentIdentifier(version=k + 2, uri=uri),
                [types.TextDocumentContentChangeWholeDocument(typo if k % 2 == 0 else text)]))
            times.append(await arrived.get() - start)
        start = time.perf_counter()
        await client.text_document_formatting_async(types.DocumentFormattingParams(
            types.TextDocumentIdentifier(uri), types.FormattingOptions(4, True)))
        formatted = time.perf_counter() - start
        edit = statistics.median(times)
        print(f"{lines:>6} {items * 2:>6} {opened * 1000:>6.0f}ms {edit * 1000:>6.0f}ms "
              f"{formatted * 1000:>6.0f}ms {edit / BUDGET:>10.2f}x")
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()


if __name__ == "__main__":
    asyncio.run(main())
