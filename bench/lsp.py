"""How fast `gisdsl lsp` answers, on generated sites of about 325 to 2,000 lines.

Two tables. The first is the time from a `didChange` to its diagnostics, against issue 12's
budget of 200 ms, for two servers started side by side as an editor starts them (`gisdsl
lsp` over stdio) and sent the same edits in turn, so that the load of the machine weighs on
both alike:
- `whole`: every change parses the whole text (GISDSL_LSP_WHOLE_PARSE=1, the server as it
  was before it kept the trees of unchanged statements);
- `reuse`: the server as it is, which parses again only the statements an edit touched.
Each edit is a new typo (a text never checked before, so no cached answer is reused); an
`undo` (back to a text checked before) is measured on its own. Figures are medians.

The second is every answer of the `reuse` server once, against issue 21's goal of under 1 s
at 2,000 lines: `initialize` (sent once the new process waits for input), hover (the first
request after a change builds the symbol index), definition, references, completion, the
outline, prepareRename, a rename of 381 places, formatting, and formatting sent right behind
an edit (format on save: the edit is checked first). Each is given as the server's CPU time
(read from /proc through psutil, which the load of the machine does not inflate) and the wall
time the client waited; `cpu/goal` is the largest CPU time over the goal.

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

import psutil
from lsprotocol import types
from pygls.lsp.client import LanguageClient

sys.path.insert(0, str(Path(__file__).parent))

from sites import generated_site  # noqa: E402

BUDGET = 0.200  # seconds from an edit to its diagnostics (issue 12)
GOAL = 1.0  # seconds for any answer at 2,000 lines (issue 21)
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
        self.initialize: tuple[float, float] = (0.0, 0.0)
        self.startup: tuple[float, float] = (0.0, 0.0)  # to waiting for input: imports

        @self.client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def diagnostics(params: types.PublishDiagnosticsParams) -> None:
            self.arrived.put_nowait(time.perf_counter())

    def cpu(self) -> float:
        times = self.process.cpu_times()
        return times.user + times.system

    async def start(self) -> None:
        start = time.perf_counter()
        await self.client.start_io(GISDSL, "lsp", env={**os.environ, **self.env})
        self.process = psutil.Process(self.client._server.pid)
        await self.idle()
        self.startup = (self.cpu(), time.perf_counter() - start)
        self.initialize = await self.timed(self.client.initialize_async(types.InitializeParams(
            capabilities=types.ClientCapabilities())))
        self.client.initialized(types.InitializedParams())

    async def idle(self) -> None:
        """Wait until the new process has imported everything and waits for input."""
        last = -1.0
        while (now := self.cpu()) != last:
            last = now
            await asyncio.sleep(0.3)

    async def open(self, uri: str, text: str) -> float:
        start = time.perf_counter()
        self.client.text_document_did_open(types.DidOpenTextDocumentParams(
            types.TextDocumentItem(uri, "gis", 1, text)))
        return await self.arrived.get() - start

    def send_change(self, uri: str, text: str) -> None:
        self.version += 1
        self.client.text_document_did_change(types.DidChangeTextDocumentParams(
            types.VersionedTextDocumentIdentifier(version=self.version, uri=uri),
            [types.TextDocumentContentChangeWholeDocument(text)]))

    async def change(self, uri: str, text: str) -> float:
        start = time.perf_counter()
        self.send_change(uri, text)
        return await self.arrived.get() - start

    async def timed(self, request) -> tuple[float, float]:
        """(server CPU, wall) seconds of one request."""
        cpu, start = self.cpu(), time.perf_counter()
        await request
        return self.cpu() - cpu, time.perf_counter() - start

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


ANSWERS = ("hover", "definition", "references", "completion", "outline", "prepare", "rename",
           "format", "edit+format")


async def requests(server: Server, uri: str, text: str) -> dict[str, tuple[float, float]]:
    """Each request once after the text was checked; hover first (it builds the index)."""
    c = server.client
    doc = types.TextDocumentIdentifier(uri)
    where = position(text, "tools1", 2)  # `stored tools1`: a bench with many references
    driver = position(text, "driver[")  # the range `driver[1..N]`: 381 places renamed
    end = position(text, "step1 connect at ", text.count("step1 connect at "))
    formatting = types.DocumentFormattingParams(doc, types.FormattingOptions(4, True))
    out = {}
    out["hover"] = await server.timed(c.text_document_hover_async(types.HoverParams(doc, where)))
    out["definition"] = await server.timed(c.text_document_definition_async(
        types.DefinitionParams(doc, where)))
    out["references"] = await server.timed(c.text_document_references_async(
        types.ReferenceParams(text_document=doc, position=where,
                              context=types.ReferenceContext(include_declaration=True))))
    out["completion"] = await server.timed(c.text_document_completion_async(
        types.CompletionParams(doc, types.Position(end.line, end.character + 16))))
    out["outline"] = await server.timed(c.text_document_document_symbol_async(
        types.DocumentSymbolParams(doc)))
    out["prepare"] = await server.timed(c.text_document_prepare_rename_async(
        types.PrepareRenameParams(doc, driver)))
    out["rename"] = await server.timed(c.text_document_rename_async(
        types.RenameParams(doc, driver, "screwdriver")))
    out["format"] = await server.timed(c.text_document_formatting_async(formatting))
    server.send_change(uri, text.replace("stored tools1", "stored  tools1", 1))
    out["edit+format"] = await server.timed(c.text_document_formatting_async(formatting))
    await server.arrived.get()
    await server.change(uri, text)
    return out


async def main() -> None:
    servers = [Server("whole", {"GISDSL_LSP_WHOLE_PARSE": "1"}), Server("reuse", {})]
    for s in servers:
        await s.start()
    print(f"{'lines':>6} {'steps':>6} {'server':>7} {'open':>7} {'edit':>7} {'undo':>7} "
          f"{'edit/budget':>11}")
    answers = {}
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
        answers[lines] = await requests(servers[1], uri, text)
        medians = {name: statistics.median(times) for name, times in edits.items()}
        for s in servers:
            print(f"{lines:>6} {items * 2:>6} {s.name:>7} {opened[s.name] * 1000:>5.0f}ms "
                  f"{medians[s.name] * 1000:>5.0f}ms "
                  f"{statistics.median(undos[s.name]) * 1000:>5.0f}ms "
                  f"{medians[s.name] / BUDGET:>10.2f}x")
        print(f"{'':>6} {'':>6} {'ratio':>7} {'':>7} {medians['whole'] / medians['reuse']:>6.2f}x"
              "  (edit, whole / reuse)")
    print()
    (cpu, wall), (imports, _) = servers[1].initialize, servers[1].startup
    print(f"initialize: {cpu * 1000:.0f} ms CPU, {wall * 1000:.0f} ms wall; the process took "
          f"{imports * 1000:.0f} ms CPU to start (imports) before it (the same at every size)")
    print(f"{'lines':>6} {'':>4} " + " ".join(f"{k:>11}" for k in ANSWERS) + f" {'cpu/goal':>8}")
    for lines, found in answers.items():
        for k, label in ((0, "cpu"), (1, "wall")):
            print(f"{lines:>6} {label:>4} " + " ".join(
                f"{found[a][k] * 1000:>9.0f}ms" for a in ANSWERS)
                + (f" {max(v[0] for v in found.values()) / GOAL:>8.2f}" if k == 0 else ""))
    for s in servers:
        await s.stop()


if __name__ == "__main__":
    asyncio.run(main())
