"""Parsing an edited text again without parsing what did not change.

A `.gis` file is a scenario line and top-level statements, and the grammar reads each
statement the same whatever comes before it (its first token is a keyword, after which the
parser is in the same state). So the text is cut at every statement keyword outside all
braces, each piece is parsed alone (after a stand-in scenario line, padded with newlines and
spaces so that Lark gives its tokens the lines and columns they have in the file), and the
trees of the pieces an edit did not touch are kept for the next parse. A piece that moved
(lines typed above it) has its tree moved with it instead of being parsed again.

The result is the tree the whole parse gives, built into the site by the same
`build_site`. Whenever a piece does not parse (or the cut went wrong, say at a bench named
`travel`), the whole text is parsed as `parse_text` does, so syntax errors read exactly as
`gisdsl check` words them.
"""

from __future__ import annotations

import functools
import os
import re

from lark import Token, Tree
from lark.exceptions import LarkError

from gisdsl.diagnostics import GisError
from gisdsl.lsp.completion import statement_keywords
from gisdsl.model import Scenario
from gisdsl.parse import MAX_BYTES, parse_text, parser
from gisdsl.parse.located import with_sources
from gisdsl.parse.source import build_site

# `GISDSL_LSP_WHOLE_PARSE=1`: parse the whole text on every change (bench/lsp.py compares)
WHOLE = os.environ.get("GISDSL_LSP_WHOLE_PARSE") == "1"


@functools.cache
def _marks() -> re.Pattern:
    """Braces, strings, comments and the keywords that start a statement."""
    return re.compile(r'[{}]|"(?:\\.|[^"\\\n])*"|#[^\n]*|(?<![a-z0-9_.])(?:'
                      + "|".join(sorted(statement_keywords())) + r")(?![a-z0-9_])")


def pieces(text: str) -> list[tuple[int, int, int, int]]:
    """(start, end, line, column) of the statements of the text; the first piece holds the
    scenario line and every statement that starts on line 1."""
    second_line = text.find("\n") + 1 or len(text) + 1
    cuts, depth = [0], 0
    for m in _marks().finditer(text):
        word = m.group()
        if word == "{":
            depth += 1
        elif word == "}":
            depth = max(depth - 1, 0)
        elif depth == 0 and word[0] not in '"#' and m.start() >= second_line:
            cuts.append(m.start())
    out = []
    line = 1
    for k, start in enumerate(cuts):
        end = cuts[k + 1] if k + 1 < len(cuts) else len(text)
        if k:
            line += text.count("\n", cuts[k - 1], start)
        column = start - (text.rfind("\n", 0, start) + 1) + 1
        out.append((start, end, line, column))
    return out


def _moved(trees: list, lines: int) -> None:
    """Move every token and rule position of `trees` by `lines` lines."""
    for tree in trees:
        for sub in tree.iter_subtrees():
            meta = sub.meta
            if not getattr(meta, "empty", True):
                meta.line += lines
                meta.end_line += lines
            for child in sub.children:
                if isinstance(child, Token) and child.line is not None:
                    child.line += lines
                    child.end_line += lines


class StatementParser:
    """The parser of one document: it keeps the trees of the pieces of the last text."""

    def __init__(self) -> None:
        self.kept: dict[tuple[str, int], tuple[int, list]] = {}  # (piece, column) -> (line, trees)
        self.reused = 0  # pieces taken from the last parse (for the tests and the bench)

    def parse(self, text: str, uri: str) -> Scenario:
        if WHOLE or not text or len(text) > MAX_BYTES or "\x00" in text or text[0] == "\ufeff":
            return parse_text(text, uri)
        statements: list = []  # the scenario line, then every statement
        kept: dict[tuple[str, int], tuple[int, list]] = {}
        self.reused = 0
        for k, (start, end, line, column) in enumerate(pieces(text)):
            piece = text[start:end]
            key = (piece, column if k else 0)
            trees = None
            if key in self.kept and key not in kept:
                was, trees = self.kept[key]
                if was != line:
                    _moved(trees, line - was)
                self.reused += 1
            if trees is None:
                try:
                    if k == 0:
                        tree = parser().parse(piece)
                    else:
                        tree = parser().parse("scenario _" + "\n" * (line - 1) + " " * (column - 1)
                                              + piece)
                except (LarkError, RecursionError):
                    return parse_text(text, uri)  # the whole parse words the error
                trees = tree.children if k == 0 else tree.children[1:]
            kept[key] = (line, trees)
            statements += trees
        self.kept = kept
        try:
            return build_site(Tree("start", statements), uri, text)
        except GisError as exc:
            raise with_sources(exc, uri, text)
        except Exception:  # worded as `parse_text` words it
            return parse_text(text, uri)
