"""The fast reading of a valid text: lark's own LALR table, driven by one loop over one
regular expression, building the tree lark builds (the same rules, tokens and places).

lark spends most of the parse of a long site in its per-token machinery (a lexer object per
parser state, a generator, a chain of callbacks per rule). Here the text is cut by one
pattern, each word is typed as the contextual lexer types it (a keyword where the state
takes that keyword, else a NAME), and each rule is reduced by one function that filters,
inlines and places its children as lark's `ChildFilterLALR` and `LeanPositions` do.

It only reads valid text: at the first thing it does not take (a character no terminal
starts, a token the table has no action for) it gives up, and the caller parses again with
lark, whose errors (and their value stack, which the syntax-error wording reads) are the
reference. tests/parse/test_fast_parse.py holds the two to the same trees, node for node,
places included, and to giving up exactly where lark raises.
"""

from __future__ import annotations

import functools
import re

from lark import Lark, Token, Tree
from lark.parse_tree_builder import ChildFilterLALR, maybe_create_child_filter
from lark.parsers.lalr_analysis import Shift

from gisdsl.parse.grammar import parser

# The terminals whose first character tells them apart; `.` is DOT or DOTDOT by the next one.
_PUNCTUATION = {"{": "LBRACE", "}": "RBRACE", ",": "COMMA", "[": "LSQB", "]": "RSQB",
                ".": "DOT", "..": "DOTDOT"}


# gis.lark's WS: the blanks between tokens; only `\n` breaks a line (as lark counts lines)
_WS = "[ \t\r\n\f]+"


class GaveUp(Exception):
    """The text is not one the fast reading takes: lark reads it (and words the error)."""


class _Tables:
    """What the loop reads, made once from lark's parser: its parse table, the keywords by
    spelling, the pattern of the text's pieces and one reduce function per rule."""

    def __init__(self, lark: Lark):
        table = lark.parser.parser.parser.parse_table
        reducers = {rule: _reducer(rule) for rule, _ in lark._parse_tree_builder.rule_builders}
        # each state's actions by plain strings: a shift is the next state (an int), a reduce
        # (the number of children, the reduce function, the rule's name for the goto)
        self.states = {state: {str(sym): arg if action is Shift else
                               (len(arg.expansion), reducers[arg], str(arg.origin.name))
                               for sym, (action, arg) in actions.items()}
                       for state, actions in table.states.items()}
        self.start = table.start_states["start"]
        self.end = table.end_states["start"]
        terminals = {t.name: t.pattern for t in lark.terminals}
        name = re.compile(terminals["NAME"].to_regexp())
        self.keywords = {p.value: n for n, p in terminals.items()
                         if p.type == "str" and name.fullmatch(p.value)}
        _check_terminals(lark, self.keywords)
        if terminals["WS"].value != _WS or terminals["COMMENT"].value != "#[^\n]*":
            raise ValueError("the fast reading cuts the text by gis.lark's WS and COMMENT")
        # one match a token, with the blanks before it; a line break and the blanks after it
        # are a match of their own (NL), so that the lines are counted
        kinds = [(k, terminals[k].to_regexp()) for k in ("NAME", "NUMBER", "STRING")]
        kinds += [("P", r"\.\.|[{}\[\],.]"), ("NL", "\n" + _WS[:-1] + "*"),
                  ("COMMENT", "#[^\n]*")]
        self.pattern = re.compile(_WS.replace("\n", "")[:-1] + "*(?:"
                                  + "|".join(f"(?P<{k}>{p})" for k, p in kinds) + ")")
        self.blanks = re.compile(_WS.replace("\n", "")[:-1] + "*")


def _check_terminals(lark: Lark, keywords: dict) -> None:
    """The loop cuts the text as lark's lexer does only for the terminals it knows: a new
    one (a pattern that takes some NAMEs, a priority) must be taught to it first."""
    cut = {"NAME", "NUMBER", "STRING", "WS", "COMMENT", *keywords.values(),
           *_PUNCTUATION.values()}
    for t in lark.terminals:
        if t.name not in cut or t.priority != 0 or (
                t.name in _PUNCTUATION.values() and _PUNCTUATION.get(t.pattern.value) != t.name):
            raise ValueError(f"the fast reading does not cut the terminal {t.name} ({t.pattern})")


def _reducer(rule):
    """The function lark's callback chain of `rule` amounts to: the children filtered (tokens
    the tree leaves out dropped, `_rule`s inlined, placeholders for a missing `[x]`), a Tree
    named after the rule, placed from the children as matched (the dropped tokens count)."""
    options = rule.options
    if not rule.expansion:  # the loop takes `values[-size:]`, the whole stack for 0
        raise ValueError(f"the fast reading does not reduce the empty rule {rule}")
    if options.expand1 or rule.alias or options.template_source:
        raise ValueError(f"the fast reading does not build rule {rule}")  # the grammar has none
    made = maybe_create_child_filter(rule.expansion, options.keep_all_tokens, False,
                                     options.empty_indices)
    data = rule.origin.name
    if made is None:
        return lambda children: Tree(data, children, Span(children))
    if made.func is ChildFilterLALR:
        include, trailing = made.args
    else:  # ChildFilterLALR_NoPlaceholders
        include, trailing = [(i, x, 0) for i, x in made.args[0]], 0

    def reduce(children: list) -> Tree:
        kept = []
        for i, inline, nones in include:
            if nones:
                kept += [None] * nones
            if inline:
                kept += children[i].children
            else:
                kept.append(children[i])
        if trailing:
            kept += [None] * trailing
        return Tree(data, kept, Span(children))

    return reduce


def _placed(children) -> Token | None:
    """lark's `_pp_get_meta`, as a token: the first token of the first child that has a
    place (a token, or a tree that is not empty)."""
    for c in children:
        if type(c) is Token:
            return c
        if c._meta.first is not None:
            return c._meta.first
    return None


def _placed_last(children) -> Token | None:
    for c in reversed(children):
        if type(c) is Token:
            return c
        if c._meta.last is not None:
            return c._meta.last
    return None


class Span:
    """A rule's place as `LeanPositions` gives it to a new node, kept as the tokens it starts
    and ends with: a node starts where its first placed child starts, which is, all the way
    down, a token (and the same for its end). Two slots where lark's `Meta` holds 13 entries;
    a new node's container is the node itself, so both read the same."""

    __slots__ = ("first", "last")

    def __init__(self, children: list):
        c = children[0]
        first = c if type(c) is Token else c._meta.first
        self.first = first = first if first is not None else _placed(children)
        c = children[-1]
        last = c if type(c) is Token else c._meta.last
        self.last = last if last is not None or first is None else _placed_last(children)

    @property
    def empty(self) -> bool:
        return self.first is None

    def _start(self) -> Token:
        if self.first is None:
            raise AttributeError("an empty place has no start")
        return self.first

    def _end(self) -> Token:
        if self.last is None:
            raise AttributeError("an empty place has no end")
        return self.last

    line = container_line = property(lambda s: s._start().line)
    column = container_column = property(lambda s: s._start().column)
    start_pos = container_start_pos = property(lambda s: s._start().start_pos)
    end_line = container_end_line = property(lambda s: s._end().end_line)
    end_column = container_end_column = property(lambda s: s._end().end_column)
    end_pos = container_end_pos = property(lambda s: s._end().end_pos)


@functools.lru_cache(maxsize=1)
def tables() -> _Tables:
    return _Tables(parser())


def _token(kind: str, value: str, start: int, line: int, column: int) -> Token:
    """lark's `Token(kind, value, start, line, column, line, column + n, start + n)` without
    its constructor's dispatch (no token of this grammar spans a line break)."""
    token = str.__new__(Token, value)
    token.type, token.value, token.start_pos = kind, value, start
    token.line = token.end_line = line
    token.column, token.end_column = column, column + len(value)
    token.end_pos = start + len(value)
    return token


def fast_tree(text: str) -> Tree:
    """The tree `parser().parse(text)` gives; `GaveUp` where lark would raise (or where this
    reading is not sure it reads as lark does)."""
    t = tables()
    states, keywords, punctuation = t.states, t.keywords, _PUNCTUATION
    stack, values = [t.start], []
    line, line_start, at = 1, 0, 0
    for m in t.pattern.finditer(text):
        if m.start() != at:  # a character no terminal starts
            raise GaveUp(at)
        at = m.end()
        kind = m.lastgroup
        if kind == "NL":
            blank = m.group(kind)
            line += blank.count("\n")
            line_start = m.start(kind) + blank.rindex("\n") + 1
            continue
        if kind == "COMMENT":
            continue
        value, start = m.group(kind), m.start(kind)
        actions = states[stack[-1]]
        if kind == "NAME":
            kind = keywords.get(value, "NAME")
            if kind not in actions:  # a keyword only where the state takes it
                kind = "NAME"
        elif kind == "P":
            kind = punctuation[value]
        token = _token(kind, value, start, line, start - line_start + 1)
        while True:  # lark's `feed_token`: reduce while the table says so, then shift
            action = actions.get(kind)
            if action is None:
                raise GaveUp(start)
            if type(action) is int:
                stack.append(action)
                values.append(token)
                break
            size, reduce, goto = action
            children = values[-size:]
            del stack[-size:]
            del values[-size:]
            values.append(reduce(children))
            actions = states[stack[-1]]
            stack.append(actions[goto])
            actions = states[stack[-1]]
    if t.blanks.match(text, at).end() != len(text):
        raise GaveUp(at)
    return _finish(states, stack, values, t.end)


def _finish(states, stack, values, end) -> Tree:
    """The `$END` token: reduce until the start rule is accepted."""
    while True:
        action = states[stack[-1]].get("$END")
        if action is None or type(action) is int:
            raise GaveUp("$END")
        size, reduce, goto = action
        children = values[-size:]
        del stack[-size:]
        del values[-size:]
        values.append(reduce(children))
        stack.append(states[stack[-1]][goto])
        if stack[-1] == end:
            return values[-1]
