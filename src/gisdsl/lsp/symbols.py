"""The outline of a site: agents, rooms with their benches, things, action kinds defined by
the file, the process with each item's steps, and the execution block, as LSP document
symbols. Every range is converted by the `Positions` of the text the site was parsed from."""

from __future__ import annotations

import functools

from lsprotocol import types

from gisdsl.lsp.convert import Positions
from gisdsl.model import Scenario

K = types.SymbolKind


def _symbol(positions: Positions, name: str, detail: str, kind: K, pos,
            children=None) -> types.DocumentSymbol:
    rng = positions.source_range(pos)
    children = children or []
    whole = rng
    for child in children:  # a parent's range holds its children (VS Code's outline wants it)
        whole = types.Range(min(whole.start, child.range.start, key=_key),
                            max(whole.end, child.range.end, key=_key))
    return types.DocumentSymbol(name=name, detail=detail, kind=kind, range=whole,
                                selection_range=rng, children=children or None)


def _key(p: types.Position) -> tuple[int, int]:
    return (p.line, p.character)


def document_symbols(site: Scenario, positions: Positions) -> list[types.DocumentSymbol]:
    out = []
    symbol = functools.partial(_symbol, positions)
    for a in site.agents:
        out.append(symbol(a.name, f"{a.kind}, {a.hands} hand{'s' * (a.hands != 1)}",
                           K.Object, a.pos))
    benches = {b.name: b for b in site.benches}
    for room in site.rooms:
        children = [symbol(b.name, f"{b.kind}: {b.agentposes} agent, {b.itemposes} item, "
                            f"{b.toolposes} tool poses", K.Struct, b.pos)
                    for b in (benches[n] for n in room.benches if n in benches)]
        out.append(symbol(room.name, "room", K.Namespace, room.pos, children))
    for t in site.things:
        where = f" at {t.at}" if t.at else (f", stored {', '.join(t.stored)}" if t.stored else "")
        out.append(symbol(t.name, t.kind + where, K.Variable if t.kind == "item" else K.Property,
                           t.pos))
    for action in site.actions:
        out.append(symbol(action.name, f"action from {action.family}, {action.duration:g}",
                           K.Function, action.pos))
    items: dict[str, list] = {}
    for step in site.steps:
        items.setdefault(step.item, []).append(step)
    process = []
    for item, steps in items.items():
        children = [symbol(s.name, s.action + (f" after {', '.join(map(str, s.parents))}"
                                                if s.parents else ""), K.Event, s.pos)
                    for s in steps]
        item_pos = next((p for clause, _, p in steps[0].ref_pos if clause == "item"), steps[0].pos)
        process.append(symbol(item, f"{len(steps)} step{'s' * (len(steps) != 1)}", K.Module,
                               item_pos, children))
    if process:
        first = process[0]
        out.append(types.DocumentSymbol(
            name="process", detail=f"{len(site.steps)} steps", kind=K.Namespace,
            range=types.Range(min((p.range.start for p in process), key=_key),
                              max((p.range.end for p in process), key=_key)),
            selection_range=first.selection_range, children=process))
    if site.execution is not None:  # the execution model: one child per line
        ex = site.execution
        lines = [symbol(n.who, f"noise {n.distribution} {n.spread:g}", K.Event, n.pos)
                 for n in ex.noise]
        lines += [symbol(f.action, "fail" + (f" by {', '.join(f.agents)}" if f.agents else "")
                          + f" {f.probability:g}", K.Event, f.pos) for f in ex.failures]
        out.append(symbol("execution", f"{len(ex.noise)} noise, {len(ex.failures)} fail",
                           K.Namespace, ex.pos, lines))
    return out
