"""The Lark parser of grammar/gis.lark, built once per process."""

from __future__ import annotations

import functools
import importlib.resources
from pathlib import Path

from lark import Lark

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


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser, built once per process. It builds a plain tree (no transformer):
    the syntax-error wording reads lark's value stack of trees and tokens."""
    return Lark(grammar_text(), parser="lalr", lexer="contextual", propagate_positions=True,
                maybe_placeholders=True, postlex=_NamesEverywhere())


@functools.lru_cache(maxsize=1)
def keywords() -> frozenset[str]:
    """Every word the grammar uses as a keyword (`robot`, `with`, `after`, ...). A name may
    be spelt like one only where the keyword cannot stand, so tools that write names (the
    editor's rename) keep off them all."""
    import re

    name = re.compile(r"[a-z_][a-z0-9_]*")
    return frozenset(t.pattern.value for t in parser().terminals
                     if t.pattern.type == "str" and name.fullmatch(t.pattern.value))

