"""The dependency graph of the process steps: who must be done before whom.

Vertices are `(item, step)` keys with the attributes `label` (`item_step`), `item`, `step` and
`action`; edges go from parent to child. The graph carries three sets in `graph.graph`:
`start` (the steps enabled at the start), `finish` (the steps the problem must finish) and
`done` (the steps already finished). For a model they are the start steps, every step and
nothing; for a problem file they are its `process_step_todo` init facts, its
`process_step_done` goal facts and its `process_step_done` init facts.

The same graph can be read back from any GPP problem file, so that users with hand-written
PDDL get the situations of their problems too.
"""

from __future__ import annotations

import heapq
import re
from pathlib import Path
from typing import Iterable, Iterator

import networkx as nx

from gisdsl.diagnostics import GisError
from gisdsl.emit.reader import pddl_error, read_sexpr
from gisdsl.model import Scenario

StepKey = tuple[str, str]

# predicate suffix -> action family, where the configuration predicate is not `process_step_<action>`
_PREDICATE_ACTIONS = {"fetch_item": "fetch", "collaboration": "collaborate"}
_STATUS = ("todo", "done")
_PRECEDENCE = re.compile(r"^process_step_precedence_type(\d+)$")

# How a `process_step_precedence_typeK` fact of 2K + 2 arguments reads (K = 1: both agree):
# gisdsl: K parents, then the child they activate together (an AND-join; what gisdsl emits);
# published: the parent, then its K children (the paper's Definition 4).
PRECEDENCE_READINGS = ("gisdsl", "published")


def step_text(key: StepKey) -> str:
    """A step as the user writes it: `item.step`."""
    return f"{key[0]}.{key[1]}"


def step_label(key: StepKey) -> str:
    return f"{key[0]}_{key[1]}"


def _new_graph(name: str) -> nx.DiGraph:
    graph = nx.DiGraph(name=name)
    graph.graph.update(start=frozenset(), finish=frozenset(), done=frozenset())
    return graph


def _add_step(graph: nx.DiGraph, key: StepKey, action: str | None) -> None:
    if key in graph:
        if action and not graph.nodes[key].get("action"):
            graph.nodes[key]["action"] = action
        return
    graph.add_node(key, label=step_label(key), item=key[0], step=key[1], action=action or "")


def process_graph(scenario: Scenario) -> nx.DiGraph:
    """The graph of the model's process: every step, an edge from each parent to its child."""
    graph = _new_graph(scenario.name)
    for s in scenario.steps:
        _add_step(graph, s.key, s.action)
    for s in scenario.steps:
        for parent in s.parent_keys:
            _add_step(graph, parent, None)
            graph.add_edge(parent, s.key)
    graph.graph.update(
        start=frozenset(v for v in graph if graph.in_degree(v) == 0),
        finish=frozenset(graph),
        done=frozenset(),
    )
    return graph


# ---- reading PDDL ---------------------------------------------------------------------


def _pddl_error(uri: str, line: int, message: str, hint: str | None = None) -> GisError:
    return pddl_error(uri, line, 1, message, hint)


def _section(problem: list, keyword: str) -> list | None:
    for part in problem[1:]:
        if isinstance(part, list) and part and part[0] == keyword:
            return part
    return None


def _facts(expr) -> Iterator[list]:
    """The atoms of an init list or a goal: through `and`, `at end`, `over all`; timed initial
    literals (`(at 10 (p))`), numeric assignments and negations are skipped."""
    if not isinstance(expr, list) or not expr:
        return
    head = expr[0]
    if head == "and":
        for sub in expr[1:]:
            yield from _facts(sub)
    elif head == "at" and len(expr) == 3 and expr[1] in ("end", "start"):
        yield from _facts(expr[2])
    elif head == "over" and len(expr) == 3 and isinstance(expr[2], list):
        yield from _facts(expr[2])
    elif head in ("not", "=", "or", "imply", "forall", "exists", "when"):
        return
    elif head == "at" and len(expr) == 3 and not isinstance(expr[1], list) and _is_number(expr[1]):
        return
    elif all(isinstance(x, str) for x in expr):
        yield expr


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def problem_graph(text: str, uri: str = "<string>", precedence: str = "gisdsl") -> nx.DiGraph:
    """The graph of a GPP problem file, from its configuration and precedence facts.

    Vertices: the first two arguments of every `process_step_*` fact of the init other than
    `todo`, `done` and `precedence_type*`; edges: `process_step_precedence_typeK` facts, read as
    `precedence` says (`PRECEDENCE_READINGS`): K parent pairs then the child pair (gisdsl's
    encoding, the default), or the parent pair then K child pairs (the published Definition 4,
    for hand-written files in that meaning). Start, finish and done sets as the module
    docstring says; `graph.graph["precedence"]` names the reading.
    """
    if precedence not in PRECEDENCE_READINGS:
        raise ValueError(f"unknown precedence reading {precedence!r}; use one of {', '.join(PRECEDENCE_READINGS)}")
    problem = _problem(read_sexpr(text, uri), uri)
    name = problem[1][1] if len(problem[1]) > 1 else Path(uri).stem
    init = _section(problem, ":init")
    if init is None:
        raise _pddl_error(uri, getattr(problem[0], "line", 1), "the problem has no `:init`")
    goal = _section(problem, ":goal")

    graph = _new_graph(str(name))
    todo, done, edges, wide = _read_init(graph, init, uri, precedence)
    for parent, child in edges:
        _add_step(graph, (str(parent[0]), str(parent[1])), None)
        _add_step(graph, (str(child[0]), str(child[1])), None)
        graph.add_edge((str(parent[0]), str(parent[1])), (str(child[0]), str(child[1])))
    for key in sorted(todo | done):
        _add_step(graph, key, None)
    finish = set()
    if goal is not None:
        for fact in _facts(["and", *goal[1:]]):
            if fact[0] == "process_step_done" and len(fact) >= 3:
                key = (str(fact[1]), str(fact[2]))
                finish.add(key)
                _add_step(graph, key, None)
    if not graph:
        raise _pddl_error(uri, 1, "no process steps in this problem: it has no `process_step_*` facts")
    other = PRECEDENCE_READINGS[1 - PRECEDENCE_READINGS.index(precedence)]
    _check_acyclic(graph, uri, hint=None if not wide else (
        f"read with --precedence {precedence}; if the file means "
        + ("the parent first, then its children (the published Definition 4)" if other == "published"
           else "the parents first, then the child they activate (gisdsl's encoding)")
        + f", use --precedence {other}"))
    graph.graph.update(start=frozenset(todo), finish=frozenset(finish), done=frozenset(done),
                       precedence=precedence)
    return graph


def _problem(forms: list, uri: str) -> list:
    """The `(define (problem ...) ...)` form of a file."""
    problem = next((f for f in forms if isinstance(f, list) and len(f) > 1 and f[0] == "define"
                    and isinstance(f[1], list) and f[1][:1] == ["problem"]), None)
    if problem is None:
        raise _pddl_error(uri, 1, "no `(define (problem ...) ...)` in this file",
                          hint="`gisdsl graph` reads a problem file; a domain file has no steps")
    return problem


def _read_init(graph: nx.DiGraph, init: list, uri: str, precedence: str):
    """The steps of the configuration facts (added to `graph`), the todo and done steps, the
    precedence edges as `precedence` reads them, and how many facts have K >= 2 (where the
    two readings differ)."""
    todo, done, edges, wide = set(), set(), [], 0
    for fact in _facts(["and", *init[1:]]):
        pred = fact[0]
        if not pred.startswith("process_step_"):
            continue
        suffix = pred[len("process_step_"):]
        arity = _PRECEDENCE.match(pred)
        if arity:
            k = int(arity.group(1))
            if len(fact) != 2 * k + 3:
                raise _pddl_error(uri, fact[0].line,
                                  f"`{pred}` needs {2 * k + 2} arguments, this one has {len(fact) - 1}")
            pairs = [(fact[i], fact[i + 1]) for i in range(1, 2 * k + 3, 2)]
            wide += k >= 2
            if precedence == "published":
                edges += [(pairs[0], child) for child in pairs[1:]]
            else:
                edges += [(parent, pairs[-1]) for parent in pairs[:-1]]
            continue
        if len(fact) < 3:
            raise _pddl_error(uri, fact[0].line,
                              f"`{pred}` needs at least an item and a step, this one has {len(fact) - 1} arguments")
        key = (str(fact[1]), str(fact[2]))
        if suffix in _STATUS:
            (todo if suffix == "todo" else done).add(key)
            continue
        if suffix.startswith("precedence_type"):
            raise _pddl_error(uri, fact[0].line, f"`{pred}`: the arity after `precedence_type` must be a number")
        _add_step(graph, key, _PREDICATE_ACTIONS.get(suffix, suffix))
    return todo, done, edges, wide


def read_problem_graph(path: str | Path, precedence: str = "gisdsl") -> nx.DiGraph:
    path = Path(path)
    return problem_graph(path.read_text(encoding="utf-8"), str(path), precedence)


def _check_acyclic(graph: nx.DiGraph, uri: str, hint: str | None = None) -> None:
    try:
        cycle = nx.find_cycle(graph)
    except nx.NetworkXNoCycle:
        return
    steps = " -> ".join(f"{u[0]}.{u[1]}" for u, _ in cycle) + f" -> {cycle[0][0][0]}.{cycle[0][0][1]}"
    raise _pddl_error(uri, 1, f"the precedence facts form a cycle: {steps}", hint=hint)


# ---- shape ------------------------------------------------------------------------------

def topological_order(graph: nx.DiGraph) -> list[StepKey]:
    """A topological order that keeps the order of the file wherever the edges allow it: of
    the steps whose parents are all placed, the first in the graph's order comes next (what
    networkx's lexicographical sort gives, on ints, without its key calls: 100,000 steps in
    a fraction of a second). A cycle is networkx's `NetworkXUnfeasible`, as before."""
    vertices = list(graph)
    index = {v: i for i, v in enumerate(vertices)}
    succ = graph.succ
    left = [graph.in_degree(v) for v in vertices]
    ready = [i for i, n in enumerate(left) if n == 0]
    heapq.heapify(ready)
    order = []
    while ready:
        i = heapq.heappop(ready)
        order.append(vertices[i])
        for w in succ[vertices[i]]:
            j = index[w]
            left[j] -= 1
            if not left[j]:
                heapq.heappush(ready, j)
    if len(order) < len(vertices):
        raise nx.NetworkXUnfeasible("Graph contains a cycle or graph changed during iteration")
    return order


def depths(graph: nx.DiGraph) -> dict[StepKey, int]:
    """The longest path from a start step (a step without parents) to each step."""
    depth: dict[StepKey, int] = {}
    for v in topological_order(graph):
        depth[v] = max((depth[p] + 1 for p in graph.predecessors(v)), default=0)
    return depth


def ancestors_closure(graph: nx.DiGraph, steps: Iterable[StepKey]) -> frozenset[StepKey]:
    """The steps with all their ancestors: the smallest parent-closed set holding them (one
    walk up from all of them, each step visited once)."""
    out = set(steps)
    todo = list(out)
    pred = graph.pred
    while todo:
        for p in pred[todo.pop()]:
            if p not in out:
                out.add(p)
                todo.append(p)
    return frozenset(out)


def is_closed(graph: nx.DiGraph, steps: Iterable[StepKey]) -> bool:
    """True when every step of the set comes with all its parents (an ideal of the DAG)."""
    steps = set(steps)
    return all(set(graph.predecessors(v)) <= steps for v in steps)


def missing_parents(graph: nx.DiGraph, steps: Iterable[StepKey]) -> dict[StepKey, tuple[StepKey, ...]]:
    """The steps of a set that lack some parent, with the parents they lack."""
    steps = set(steps)
    out = {}
    for v in topological_order(graph):
        if v in steps:
            lacking = tuple(p for p in graph.predecessors(v) if p not in steps)
            if lacking:
                out[v] = lacking
    return out


def frontier(graph: nx.DiGraph, done: Iterable[StepKey]) -> frozenset[StepKey]:
    """The steps not done whose parents are all done: the todo facts of a problem."""
    done = set(done)
    return frozenset(v for v in graph if v not in done and set(graph.predecessors(v)) <= done)


def free_graph(graph: nx.DiGraph) -> nx.DiGraph:
    """The part of a graph that situations may still choose from: the steps the problem has to
    finish (with their ancestors) that are not done yet. For a model this is the whole graph."""
    keep = ancestors_closure(graph, graph.graph.get("finish") or graph) - set(graph.graph.get("done", ()))
    if len(keep) == graph.number_of_nodes():
        return graph  # a model's: nothing to cut (a copy of 100,000 steps took seconds)
    sub = graph.subgraph([v for v in graph if v in keep]).copy()
    sub.graph.update(graph.graph)
    return sub


def same_graph(a: nx.DiGraph, b: nx.DiGraph) -> bool:
    """Same steps, same edges, same labels and actions (node order does not matter)."""
    if set(a) != set(b) or set(a.edges) != set(b.edges):
        return False
    return all(a.nodes[v].get(k) == b.nodes[v].get(k) for v in a for k in ("label", "item", "step", "action"))


# ---- DOT --------------------------------------------------------------------------------

def item_colours(graph: nx.DiGraph) -> dict[str, str]:
    """One colour per item, in order of first appearance (matplotlib's tab20, then tab20b)."""
    palette = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94",
        "#f7b6d2", "#c7c7c7", "#dbdb8d", "#9edae5", "#393b79", "#637939", "#8c6d31", "#843c39",
    ]
    items = list(dict.fromkeys(graph.nodes[v].get("item", v[0]) for v in graph))
    return {item: palette[i % len(palette)] for i, item in enumerate(items)}


def _dot_quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: nx.DiGraph) -> str:
    """The graph in graphviz DOT, left to right, one colour per item, start steps bold and done
    steps grey."""
    colours = item_colours(graph)
    start, done = graph.graph.get("start", ()), graph.graph.get("done", ())
    lines = [f"digraph {_dot_quote(str(graph.graph.get('name') or 'process'))} {{",
             "  rankdir=LR;",
             '  node [shape=box, style="rounded,filled", fontname="Helvetica"];']
    for v in topological_order(graph):
        attrs = graph.nodes[v]
        label = f"{attrs.get('item', v[0])}\\n{attrs.get('step', v[1])}"
        if attrs.get("action"):
            label += f"\\n({attrs['action']})"
        fill = "#dddddd" if v in done else colours[attrs.get("item", v[0])] + "55"
        extra = ", penwidth=2.5" if v in start else ""
        lines.append(f"  {_dot_quote(f'{v[0]}.{v[1]}')} [label=\"{label}\", fillcolor=\"{fill}\", "
                     f"color=\"{colours[attrs.get('item', v[0])]}\"{extra}];")
    for u, v in graph.edges:
        lines.append(f"  {_dot_quote(f'{u[0]}.{u[1]}')} -> {_dot_quote(f'{v[0]}.{v[1]}')};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def graph_json(graph: nx.DiGraph) -> dict:
    """The graph as `gisdsl graph --json` lists it: the steps in process order with their
    depth and parents, the edges, and the start, finish and done steps."""
    depth, order = depths(graph), topological_order(graph)

    def listed(key: str) -> list[str]:
        return [step_text(k) for k in order if k in graph.graph.get(key, ())]

    return {"name": graph.graph.get("name"), "precedence": graph.graph.get("precedence"),
            "steps": [{"item": v[0], "step": v[1], "action": graph.nodes[v].get("action"),
                       "depth": depth[v], "parents": [step_text(p) for p in graph.predecessors(v)]}
                      for v in order],
            "edges": [[step_text(u), step_text(v)] for u, v in graph.edges],
            "start": listed("start"), "finish": listed("finish"), "done": listed("done")}
