"""PDDL's s-expressions, the first layer of the one reader (`emit.reader`).

PDDL is case-insensitive (symbols are read in lower case) and `;` starts a comment. Errors
are `GisError`s (code `bad-pddl`) that say what is wrong and where (uri:line:col). Lists are
nested at most `MAX_DEPTH` deep (a deeper one is such an error at its `(`), so that nothing
that walks them recursively can run out of stack (issue 22: a goal 500 deep was a
RecursionError).

The reading is lean, for hand-written problems of tens of megabytes (bench/reader.py): one
regular expression finds the tokens, and reads a list of symbols alone, `(at robot1 p1)`,
the most of a problem, as one match split in C; a symbol is a plain `str`, one object per
symbol however often it is written; a list is a `list` with the line and column of its `(`
in two slots. Only `read_sexpr(..., located=True)` (its default, for the readers in
`situations` and `planners.timescale`) gives each symbol its place too, as an `_Atom`, at
ten times the memory; `emit.reader` reads lean, and reads a file again located only when an
error is to point at a symbol.
"""

from __future__ import annotations

import re

from gisdsl.diagnostics import Collector, GisError, SourcePosition

# Comments, parentheses and symbols; the spaces between them are skipped. `_LEAN` also reads
# a list of symbols alone as one token (possessive: no backtracking on a list that is not).
_TOKEN = re.compile(r";[^\n]*|[()]|[^\s();]+")
_LEAN = re.compile(r";[^\n]*|\((?:\s*+[^\s();]++)*+\s*+\)|[()]|[^\s();]+")
# Lists inside lists at most this deep (GPP files go 7 deep; each level of the recursive
# readers and printers takes two or three of Python's 1,000 frames).
MAX_DEPTH = 100


class _Atom(str):
    """A symbol with the line and column it was read at (`read_sexpr(located=True)`)."""

    line: int
    col: int


class _List(list):
    """A list with the line and column of its `(`."""

    __slots__ = ("line", "col")


class Symbols(_List):
    """A list of plain symbols alone, `(at robot1 p1)`, as the lean reader reads one."""

    __slots__ = ()


class Comment(str):
    """A `;` comment, kept (with `comments=True`) for the titles and headers it carries."""

    line: int
    col: int


class Unlocated(Exception):
    """An error is to point at a symbol that was read without its place."""


def read_sexpr(text: str, uri: str = "<string>", comments: bool = False,
               located: bool = True) -> list:
    """Every top-level s-expression of a PDDL text, as nested lists of lower-case symbols
    (with `comments`, also the `;` comments, as `Comment`s where they stand). `located`
    symbols carry their line and column; otherwise they are plain strings, one object per
    symbol (what the model readers use: a tenth of the memory, a third of the time).

    Unbalanced parentheses, and lists nested more than `MAX_DEPTH` deep, are errors that
    say where the offending list opened.
    """
    forms = (_read_located if located else _read_lean)(text, uri, comments)
    if forms is None:  # an error at a `)`, which the lean reader does not place
        return _read_located(text, uri, comments)
    return forms


class _Lines:
    """Line and column of increasing offsets of a text, counting its `\\n`s once."""

    __slots__ = ("text", "line", "counted", "line_start")

    def __init__(self, text: str):
        self.text, self.line, self.counted, self.line_start = text, 1, 0, 0

    def at(self, offset: int) -> tuple[int, int]:
        newlines = self.text.count("\n", self.counted, offset)
        if newlines:
            self.line += newlines
            self.line_start = self.text.rfind("\n", self.counted, offset) + 1
        self.counted = offset
        return self.line, offset - self.line_start + 1


def _opened(uri: str, depth: int, line: int, col: int, kind: type = _List) -> "_List":
    if depth > MAX_DEPTH:
        raise pddl_error(uri, line, col, f"lists are nested more than {MAX_DEPTH} deep here",
                         hint=f"gisdsl reads PDDL nested at most {MAX_DEPTH} lists deep: "
                              "flatten the nested `and`s (or `not`s)")
    opened = kind()
    opened.line, opened.col = line, col
    return opened


def _unclosed(uri: str, stack: list) -> GisError:
    opened = stack[-1]
    return pddl_error(uri, opened.line, opened.col, "unbalanced `(`: this list is never closed",
                      hint="add the missing `)`")


def _read_lean(text: str, uri: str, comments: bool) -> list | None:
    """The forms with plain symbols, one object per symbol; None at an unbalanced `)`.

    Lower-cased at once when the text is ASCII (that keeps every offset). A list of symbols
    alone, `(at robot1 p1)`, the most of a problem, is one match of `_LEAN`, split in C."""
    lowered = text.isascii()
    source = text.lower() if lowered else text
    line, counted, line_start = 1, 0, 0  # the line at offset `counted`, and where it began
    stack: list[list] = [_List()]
    top = stack[0]
    symbols: dict[str, str] = {}
    for m in _LEAN.finditer(source):
        tok = m.group()
        first = tok[0]
        if first == "(":
            start = m.start()  # (`_Lines.at`, inline: this is the loop of a 30 MB file)
            newlines = text.count("\n", counted, start)
            if newlines:
                line += newlines
                line_start = text.rfind("\n", counted, start) + 1
            counted = start
            opened = _opened(uri, len(stack), line, start - line_start + 1,
                             Symbols if len(tok) > 1 else _List)
            top.append(opened)
            if len(tok) > 1:  # a list of symbols alone
                names = tok[1:-1].split()
                opened.extend(map(symbols.setdefault, names, names) if lowered else
                              (symbols.setdefault(n.lower(), n.lower()) for n in names))
                continue
            stack.append(opened)
            top = opened
        elif first == ")":
            if len(stack) == 1:
                return None
            stack.pop()
            top = stack[-1]
        elif first == ";":
            if comments:
                start = m.start()
                line += text.count("\n", counted, start)
                line_start, counted = text.rfind("\n", 0, start) + 1, start
                top.append(_located(Comment(text[start:m.end()]), line, start - line_start + 1))
        else:
            top.append(symbols.setdefault(tok, tok) if lowered else
                       symbols.setdefault(tok.lower(), tok.lower()))
    if len(stack) > 1:
        raise _unclosed(uri, stack)
    return stack[0]


def _read_located(text: str, uri: str, comments: bool) -> list:
    """The forms with every symbol located (`_Atom`)."""
    lines = _Lines(text)
    stack: list[list] = [_List()]
    for m in _TOKEN.finditer(text):
        tok = m.group()
        line, col = lines.at(m.start())
        if tok == "(":
            opened = _opened(uri, len(stack), line, col)
            stack[-1].append(opened)
            stack.append(opened)
        elif tok == ")":
            if len(stack) == 1:
                raise pddl_error(uri, line, col, "unbalanced `)`: no list is open here",
                                 hint="remove this `)` or open its list")
            stack.pop()
        elif tok[0] == ";":
            if comments:
                stack[-1].append(_located(Comment(tok), line, col))
        else:
            stack[-1].append(_located(_Atom(tok.lower()), line, col))
    if len(stack) > 1:
        raise _unclosed(uri, stack)
    return stack[0]


def _located(obj, line: int, col: int):
    obj.line, obj.col = line, col
    return obj


def pddl_error(uri: str, line: int, col: int, message: str, hint: str | None = None) -> GisError:
    problems = Collector()
    problems.error("bad-pddl", message, SourcePosition(uri, line, col), hint=hint)
    return GisError(problems.diagnostics)


def where(expr) -> tuple[int, int]:
    """The place of a list or a located symbol; a symbol read without its place asks for
    the file to be read again, located (`Unlocated`)."""
    if hasattr(expr, "line"):
        return expr.line, expr.col
    if isinstance(expr, str):
        raise Unlocated()
    if isinstance(expr, list):
        for sub in expr:
            if hasattr(sub, "line"):
                return sub.line, sub.col
            if isinstance(sub, str):
                raise Unlocated()
    return 1, 1


def fail(uri: str, at, message: str, hint: str | None = None):
    line, col = where(at)
    raise pddl_error(uri, line, col, message, hint)


def plain(expr):
    """An s-expression without its comments, as nested tuples of plain strings."""
    if isinstance(expr, list):
        return tuple(plain(e) for e in expr if not isinstance(e, Comment))
    return str(expr)
