"""How fast `gisdsl lsp` answers an edit: the time from a `didChange` to its diagnostics, on
generated sites up to about 2,000 lines, against issue 12's budget of 200 ms; and the time of
the requests that follow an edit (hover, definition, references, completion; the first one
after a change builds the symbol index), and of formatting.

Two servers run side by side, as an editor starts them (`gisdsl lsp` over stdio), on the
same edits in turn so that the load of the machine weighs on both alike:
- `whole`: every change parses the whole text (GISDSL_LSP_WHOLE_PARSE=1, the server as it
  was before it kept the trees of unchanged statements);
- `reuse`: the server as it is, which parses again only the statements an edit touched.
Each edit is a new typo (a text never checked before, so no cached answer is reused); an
`undo` (back to a text checked before) is measured on its own. Figures are medians.

    .venv/bin/python bench/lsp.py
"""

from __future__ import annotations

import asyncio
import os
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
EDITS = 8
SIZES = [(60, 4, 10), (125, 6, 20), (250, 10, 40), (380, 16, 60)]
GISDSL = shutil.which("gisdsl", path=str(Path(sys.executable).parent)) or "gisdsl"


class Server:
    def __init__(self, name: str, env: dict[str, str]):
        self.name = name
        self.env = env
        self.client = LanguageClient(f"gisdsl-bench-{name}", "1")
        self.arrived: asyncio.Queue = asyncio.Queue()
        self.version = 1

        @self.client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def diagnostics(params: types.PublishDiagnosticsParams) -> None:
            self.arrived.put_nowait(time.perf_counter())

    async def start(self) -> None:
        await self.client.start_io(GISDSL, "lsp", env={**os.environ, **self.env})
        await self.client.initialize_async(types.InitializeParams(
            capabilities=types.ClientCapabilities()))
        self.client.initialized(types.InitializedParams())

    async def open(self, uri: str, text: str) -> float:
        start = time.perf_counter()
        self.client.text_document_did_open(types.DidOpenTextDocumentParams(
            types.TextDocumentItem(uri, "gis", 1, text)))
        return await self.arrived.get() - start

    async def change(self, uri: str, text: str) -> float:
        self.version += 1
        start = time.perf_counter()
        self.client.text_document_did_change(types.DidChangeTextDocumentParams(
            types.VersionedTextDocumentIdentifier(version=self.version, uri=uri),
            [types.TextDocumentContentChangeWholeDocument(text)]))
        return await self.arrived.get() - start

    async def timed(self, request) -> float:
        start = time.perf_counter()
        await request
        return time.perf_counter() - start

    async def stop(self) -> None:
        await self.client.shutdown_async(None)
        self.client.exit(None)
        await self.client.stop()


def position(text: str, word: str, nth: int = 1) -> types.Position:
    at = -1
    for _ in range(nth):
        at = text.index(word, at + 1)
    line = text.count("\n", 0, at)
    return types.Position(line, at - (text.rfind("\n", 0, at) + 1) + 1)


async def requests(server: Server, uri: str, text: str) -> dict[str, float]:
    """Each request once after the text was checked; hover first (it builds the index)."""
    c = server.client
    doc = types.TextDocumentIdentifier(uri)
    where = position(text, "tools1", 2)  # `stored tools1`: a bench with many references
    out = {}
    out["hover"] = await server.timed(c.text_document_hover_async(types.HoverParams(doc, where)))
    out["definition"] = await server.timed(c.text_document_definition_async(
        types.DefinitionParams(doc, where)))
    out["references"] = await server.timed(c.text_document_references_async(
        types.ReferenceParams(text_document=doc, position=where,
                              context=types.ReferenceContext(include_declaration=True))))
    end = position(text, "step1 connect at ", text.count("step1 connect at "))
    out["completion"] = await server.timed(c.text_document_completion_async(
        types.CompletionParams(doc, types.Position(end.line, end.character + 16))))
    out["format"] = await server.timed(c.text_document_formatting_async(
        types.DocumentFormattingParams(doc, types.FormattingOptions(4, True))))
    return out


async def main() -> None:
    servers = [Server("whole", {"GISDSL_LSP_WHOLE_PARSE": "1"}), Server("reuse", {})]
    for s in servers:
        await s.start()
    print(f"{'lines':>6} {'steps':>6} {'server':>7} {'open':>7} {'edit':>7} {'undo':>7} "
          f"{'hover':>7} {'defn':>7} {'refs':>7} {'compl':>7} {'format':>7} {'edit/budget':>11}")
    for n, (items, agents, benches) in enumerate(SIZES):
        text = generated_site(items, agents, benches)
        lines = text.count("\n")
        uri = Path(f"/tmp/bench-{n}.gis").as_uri()
        opened = {s.name: await s.open(uri, text) for s in servers}
        edits: dict[str, list[float]] = {s.name: [] for s in servers}
        undos: dict[str, list[float]] = {s.name: [] for s in servers}
        for k in range(EDITS):  # a new typo each time, the servers in turn
            typo = text.replace("stored tools1", f"stored tols{k}", 1)
            for s in servers:
                edits[s.name].append(await s.change(uri, typo))
                undos[s.name].append(await s.change(uri, text))
        after = {s.name: await requests(s, uri, text) for s in servers}
        medians = {name: statistics.median(times) for name, times in edits.items()}
        for s in servers:
            r = after[s.name]
            print(f"{lines:>6} {items * 2:>6} {s.name:>7} {opened[s.name] * 1000:>5.0f}ms "
                  f"{medians[s.name] * 1000:>5.0f}ms "
                  f"{statistics.median(undos[s.name]) * 1000:>5.0f}ms "
                  + " ".join(f"{r[k] * 1000:>5.0f}ms" for k in
                             ("hover", "definition", "references", "completion", "format"))
                  + f" {medians[s.name] / BUDGET:>10.2f}x")
        print(f"{'':>6} {'':>6} {'ratio':>7} {'':>7} {medians['whole'] / medians['reuse']:>6.2f}x"
              "  (edit, whole / reuse)")
    for s in servers:
        await s.stop()


if __name__ == "__main__":
    asyncio.run(main())
