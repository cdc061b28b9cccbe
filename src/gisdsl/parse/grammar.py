"""The Lark parser of grammar/gis.lark, built once per process."""

from __future__ import annotations

import contextlib
import functools
import importlib.resources
from pathlib import Path
from typing import Iterator

from lark import Lark, Token, Tree

GRAMMAR_FILE = "gis.lark"


def grammar_text() -> str:
    """The grammar shipped as `gisdsl.grammar`; in a source checkout, `grammar/` itself."""
    try:
        return importlib.resources.files("gisdsl.grammar").joinpath(GRAMMAR_FILE).read_text("utf-8")
    except (ModuleNotFoundError, FileNotFoundError, NotADirectoryError):
        # an editable install cannot import a namespace package nested in a regular one
        return (Path(__file__).resolve().parents[3] / "grammar" / GRAMMAR_FILE).read_text("utf-8")


class _NamesEverywhere:
    """A post-lexer that only asks the contextual lexer to try NAME in every state.

    Then a keyword is a keyword only where the parser can take it (a robot may be called
    `hands`), and a misspelt keyword reaches the parser as a NAME, not as a keyword prefix
    (`robots` is not `robot` + `s`).
    """

    always_accept = ("NAME",)

    def process(self, stream):
        return stream


def _first_place(children):
    """lark's `_pp_get_meta`: the first child that has a place, a token or a tree's meta."""
    for c in children:
        if isinstance(c, Tree):
            meta = c._meta
            if meta is not None and not meta.empty:
                return meta
        elif isinstance(c, Token):
            return c
    return None


class Place:
    """A rule's place in the text: lark's `Meta` in slots (what lark's `Meta` keeps in a dict
    of 13 entries, ~650 bytes a node, 400 MB of a site at the 100,000-step limit)."""

    __slots__ = ("empty", "line", "column", "start_pos", "end_line", "end_column", "end_pos",
                 "container_line", "container_column", "container_start_pos",
                 "container_end_line", "container_end_column", "container_end_pos")

    def __init__(self):
        self.empty = True


class LeanPositions:
    """lark's `PropagatePositions`, the same rule with fewer lookups: a node starts where
    its first placed child's container starts and ends where its last one's ends (the
    children as the rule matched them, the tokens the tree leaves out included). lark's
    took 44 % of the parse of a long site (a dozen `getattr`s with defaults per node);
    tests/parse/test_positions.py holds the two to the same places on every node."""

    __slots__ = ("node_builder",)

    def __init__(self, node_builder, node_filter=None):
        self.node_builder = node_builder

    def __call__(self, children):
        res = self.node_builder(children)
        if not isinstance(res, Tree):
            return res
        meta = res._meta
        if meta is None:
            meta = res._meta = Place()
        first = _first_place(children)
        if first is not None:
            if isinstance(first, Token):
                line, column, start = first.line, first.column, first.start_pos
            else:
                line, column, start = (first.container_line, first.container_column,
                                       first.container_start_pos)
            if not hasattr(meta, "line"):
                meta.line, meta.column, meta.start_pos, meta.empty = line, column, start, False
            meta.container_line, meta.container_column = line, column
            meta.container_start_pos = start
        last = _first_place(reversed(children))
        if last is not None:
            if isinstance(last, Token):
                line, column, end = last.end_line, last.end_column, last.end_pos
            else:
                line, column, end = (last.container_end_line, last.container_end_column,
                                     last.container_end_pos)
            if not hasattr(meta, "end_line"):
                meta.end_line, meta.end_column, meta.end_pos, meta.empty = line, column, end, False
            meta.container_end_line, meta.container_end_column = line, column
            meta.container_end_pos = end
        return res


@contextlib.contextmanager
def lean_positions() -> Iterator[None]:
    """lark builds its tree with `LeanPositions` for the parsers made inside: lark looks
    the class up when a parser is made (`make_propagate_positions`), and only then."""
    import lark.parse_tree_builder as builder

    saved = builder.PropagatePositions
    builder.PropagatePositions = LeanPositions
    try:
        yield
    finally:
        builder.PropagatePositions = saved


def make_parser(lean: bool = True) -> Lark:
    """The LALR parser of the grammar (with lark's own position rule when not `lean`)."""
    with lean_positions() if lean else contextlib.nullcontext():
        return Lark(grammar_text(), parser="lalr", lexer="contextual", propagate_positions=True,
                    maybe_placeholders=True, postlex=_NamesEverywhere())


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser, built once per process. It builds a plain tree (no transformer):
    the syntax-error wording reads lark's value stack of trees and tokens. `parse_text`
    reads a valid text by `parse.fast` (lark's table, one loop) and this parser only where
    that one gives up."""
    return make_parser()


@functools.lru_cache(maxsize=1)
def keywords() -> frozenset[str]:
    """Every word the grammar uses as a keyword (`robot`, `with`, `after`, ...). A name may
    be spelt like one only where the keyword cannot stand, so tools that write names (the
    editor's rename) keep off them all."""
    import re

    name = re.compile(r"[a-z_][a-z0-9_]*")
    return frozenset(t.pattern.value for t in parser().terminals
                     if t.pattern.type == "str" and name.fullmatch(t.pattern.value))

