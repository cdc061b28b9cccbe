"""Text to model: the `.gis` grammar, a walk over Lark's tree that builds the frozen
`Scenario`, and syntax errors said in words.

`parse_text` and `parse_file` either return a `Scenario` (ranges expanded, parents resolved)
or raise `GisError` with located diagnostics and `exc.sources = {uri: text}`; no other
exception leaves this module, whatever bytes the file holds. Checks that span several
objects (unknown names, cycles, capacities) are not done here but in `gisdsl.check`.

Parents: a step's parents are its `after` list; without one, the last step of the same item
declared so far (the previous step of the block, or, in a later block of the same item, the
item's last step of the earlier blocks); an item's very first step has none.
"""

from __future__ import annotations

import functools
import importlib.resources
import re
from pathlib import Path
from typing import Iterable

from lark import Lark, Token, Tree
from rapidfuzz.distance import OSA
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from gisdsl.diagnostics import Collector, Diagnostic, GisError, SourcePosition, did_you_mean
from gisdsl.model import (
    DEFAULT_DURATIONS,
    FAMILIES,
    POSE_KINDS,
    ActionKind,
    Agent,
    Bench,
    PoseRef,
    ProcessStep,
    Room,
    Scenario,
    StepRef,
    Thing,
    Travel,
)

GRAMMAR_FILE = "gis.lark"

# The codes of the diagnostics this module raises (the semantic ones are in gisdsl.check).
PARSE_CODES = {
    "syntax": "the text does not fit the language (said in words: what was expected)",
    "bad-range": "a range that counts down or names too many things",
    "duplicate-clause": "a clause written twice in one line (`hands 1 hands 2`)",
    "duplicate-block": "a second `travel` block",
    "unknown-name": "an `action` line whose family is neither manipulate nor collaborate",
    "too-large": "a file, or a site's total (agents, things, steps, poses, references) beyond "
                 "what gisdsl compiles in reasonable time",
    "out-of-range": "a number outside the range of its field (a count, a bound, a duration)",
    "encoding": "bytes that are not UTF-8 text, or a NUL byte (a binary file)",
    "io": "a file that is missing, a directory, or unreadable",
    "internal": "a bug of gisdsl, still reported as a located error",
}

# A range or a count above this is a typo (or a hostile file), not a site: `x[1..100000000]`
# would otherwise expand to a hundred million names before any check could say so.
MAX_NAMES = 10_000

# Lark's pure-Python LALR reads about 0.3 MB a second; a site of thousands of steps is a few
# hundred kB, so a larger file is a mistake (a log, a dump) and gets an error, not a minute's wait.
MAX_BYTES = 4_000_000

# The totals of a site, counted on the syntax tree before any range is expanded: each range
# stays within MAX_NAMES, but a hundred of them (or a range of items times a hundred step
# lines) would otherwise make a million objects before a message. Chosen by measurement
# (bench/compile_scale.py): a site at every limit at once still checks in seconds, and the
# facts it can make are bounded apart (check.MAX_FACTS). docs/language.md (Limits).
LIMITS = {
    "agents": 2_000,
    "things": 50_000,
    "steps": 100_000,
    "poses": 100_000,
    "references": 1_000_000,
}
_TOTAL_WORDS = {
    "agents": "agents",
    "things": "items and tools",
    "steps": "process steps",
    "poses": "poses (agent, item and tool poses of the benches, and the agents' hands)",
    "references": "references (the names in `for`, `stored`, `starts`, `with`, `by`, `at` "
                  "and `after`, counted for each thing, agent and step)",
}

# The numbers of the grammar, each checked on its digits (never through a float): a range
# bound is part of a name (`part20240001`), a duration is written into the PDDL with at most
# six decimals (a 1e-7 would become 0), and nothing of a site lasts longer than 1e6.
MAX_BOUND = 999_999_999
MAX_DURATION = 1_000_000
MAX_DECIMALS = 6
DURATION_RULE = (f"a duration is more than 0 and at most {MAX_DURATION:,}, with at most "
                 f"{MAX_DECIMALS} digits after the point")

_POSE_SUFFIX = re.compile(r"(agentpose|itempose|toolpose)([0-9]+)")


def _bounded(digits: str, high: int) -> int | None:
    """The whole number written as `digits` when it is at most `high`, else None; exact, and
    never converting a 400-digit string (Python refuses ints of more than 4,300 digits)."""
    digits = digits.lstrip("0") or "0"
    if len(digits) > len(str(high)):
        return None
    value = int(digits)
    return value if value <= high else None


def _quiet_whole(token: Token, high: int = MAX_NAMES) -> int | None:
    """A whole number as `_Builder.whole` reads it, without reporting (the builder does)."""
    digits, _, decimals = str(token).partition(".")
    return None if decimals.strip("0") else _bounded(digits, high)


def _range_size(node: Tree) -> int:
    """How many names a range expands to; 0 for a bad one (the builder reports it)."""
    _, lo_tok, _, hi_tok = node.children
    lo, hi = _quiet_whole(lo_tok, MAX_BOUND), _quiet_whole(hi_tok, MAX_BOUND)
    if lo is None or hi is None or lo > hi or hi - lo + 1 > MAX_NAMES:
        return 0
    return hi - lo + 1


def _fill(what: str, number: str | None) -> str:
    """`the duration {n} of `screw`` with the number as written (or without it)."""
    if number is None:
        return what.replace(" {n}", "").replace("{n}", "")
    return what.replace("{n}", f"`{_shown(number)}`")


def _shown(text: str) -> str:
    """A number or name as written; only one longer than a line is cut in the middle."""
    if len(text) <= 120:
        return text
    return f"{text[:24]}...{text[-24:]} ({len(text):,} characters)"


# ---- the parser ------------------------------------------------------------------------------

def grammar_text() -> str:
    """The grammar shipped as `gisdsl.grammar`; in a source checkout, `grammar/` itself."""
    try:
        return importlib.resources.files("gisdsl.grammar").joinpath(GRAMMAR_FILE).read_text("utf-8")
    except (ModuleNotFoundError, FileNotFoundError, NotADirectoryError):
        # an editable install cannot import a namespace package nested in a regular one
        return (Path(__file__).resolve().parents[2] / "grammar" / GRAMMAR_FILE).read_text("utf-8")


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
    """The LALR parser, built once per process."""
    return Lark(grammar_text(), parser="lalr", lexer="contextual", propagate_positions=True,
                maybe_placeholders=True, postlex=_NamesEverywhere())


# ---- entry points ----------------------------------------------------------------------------

def parse_text(text: str | bytes, uri: str = "<string>") -> Scenario:
    """Parse the text of a `.gis` file; `uri` is the name diagnostics show."""
    if isinstance(text, (bytes, bytearray)):
        text = _decode(bytes(text), uri)
    try:
        if not isinstance(text, str):
            raise _error(uri, text="", code="io", message=f"expected the text of a .gis file, "
                         f"got {type(text).__name__}")
        if text.startswith("\ufeff"):
            text = text[1:]
        nul = text.find("\x00")
        if nul >= 0:
            line, column = _line_col(text, nul)
            raise _error(uri, text, "encoding", "the file holds a NUL byte: it looks like a binary "
                         "file, not a .gis text", SourcePosition(uri, line, column, line, column + 1),
                         hint="check that the path names the .gis source")
        if len(text) > MAX_BYTES:
            raise _error(uri, text[:10_000], "too-large", f"the file is {len(text) / 1e6:.1f} MB; "
                         f"gisdsl reads .gis files up to {MAX_BYTES / 1e6:.0f} MB",
                         SourcePosition(uri, 1, 1, 1, 2),
                         hint="check that the path names a .gis source, not a log or a dump")
        try:
            tree = parser().parse(text)
        except UnexpectedInput as exc:
            raise _with_sources(GisError([_syntax_diagnostic(exc, text, uri)]), uri, text) from None
        return _Builder(uri, text).scenario(tree)
    except GisError as exc:
        raise _with_sources(exc, uri, text if isinstance(text, str) else "")
    except RecursionError:
        raise _error(uri, text if isinstance(text, str) else "", "syntax",
                     "the file nests too deeply to be read", SourcePosition(uri, 1, 1)) from None
    except Exception as exc:  # a bug of gisdsl, still said in words and located at the file
        raise _error(uri, text if isinstance(text, str) else "", "internal",
                     f"internal error while reading the file: {type(exc).__name__}: {exc}",
                     SourcePosition(uri, 1, 1), hint="please report this with the file") from exc


def parse_file(path: str | Path) -> Scenario:
    """Read and parse a `.gis` file; a missing, unreadable or undecodable file is a `GisError`."""
    uri = str(path)
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise _error(uri, "", "io", f"no such file: {uri}",
                     hint="check the path; .gis files are usually under examples/") from None
    except IsADirectoryError:
        raise _error(uri, "", "io", f"{uri} is a directory, not a .gis file",
                     hint="name one .gis file inside it") from None
    except PermissionError:
        raise _error(uri, "", "io", f"cannot read {uri}: permission denied",
                     hint="check the file's permissions") from None
    except OSError as exc:
        raise _error(uri, "", "io", f"cannot read {uri}: {exc.strerror or exc}") from None
    text = _decode(data, uri)
    return parse_text(text, uri)


def read_source(path: str | Path) -> str:
    """The text of a file for showing source lines: never fails, undecodable bytes replaced."""
    try:
        data = Path(path).read_bytes()
    except OSError:
        return ""
    return data.decode("utf-8-sig", errors="replace")


# ---- helpers for errors ----------------------------------------------------------------------

def _with_sources(exc: GisError, uri: str, text: str) -> GisError:
    sources = dict(getattr(exc, "sources", None) or {})
    sources.setdefault(uri, text)
    exc.sources = sources
    return exc


def _error(uri: str, text: str, code: str, message: str, pos: SourcePosition | None = None,
           hint: str | None = None) -> GisError:
    """One error; without a position it is about the file as a whole (line 0: no caret)."""
    exc = GisError([Diagnostic("error", code, message, pos or SourcePosition(uri, 0, 0), hint)])
    return _with_sources(exc, uri, text)


def _line_col(text: str, index: int) -> tuple[int, int]:
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def _decode(data: bytes, uri: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        shown = data.decode("utf-8-sig", errors="replace")
        start = exc.start + (3 if data.startswith(b"\xef\xbb\xbf") else 0)
        line = data.count(b"\n", 0, start) + 1
        column = len(data[data.rfind(b"\n", 0, start) + 1:start].decode("utf-8", errors="replace")) + 1
        raise _error(uri, shown, "encoding",
                     f"the file is not UTF-8 text: byte 0x{data[start]:02x} cannot be decoded",
                     SourcePosition(uri, line, column, line, column + 1),
                     hint="save the file as UTF-8; a .gis file is plain text") from None


# ---- syntax errors in words ------------------------------------------------------------------

# What each terminal is, for "expected ..." messages.
_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "STRING": 'a title in double quotes',
    "LBRACE": "`{`",
    "RBRACE": "`}`",
    "COMMA": "`,`",
    "DOT": "`.`",
    "LSQB": "`[`",
    "RSQB": "`]`",
    "DOTDOT": "`..`",
    "$END": "the end of the file",
}

# Keyword groups said as one phrase ("a bench kind: itemsbench, toolbench or workbench").
_GROUPS = (
    ("a new line: robot, human, room, item, tool, durations, travel, action or process",
     {"ROBOT", "HUMAN", "ROOM", "ITEM", "TOOL", "DURATIONS", "TRAVEL", "ACTION", "PROCESS"}),
    ("a bench kind: itemsbench, toolbench or workbench", {"ITEMSBENCH", "TOOLBENCH", "WORKBENCH"}),
    ("a pose count: agentposes N, itemposes N or toolposes N",
     {"AGENTPOSES", "ITEMPOSES", "TOOLPOSES"}),
    ("a step clause: at, with, by or after", {"AT", "WITH", "BY", "AFTER"}),
    ("a thing clause: for, stored, at or fixed", {"FOR", "STORED", "AT", "FIXED"}),
    ("an agent clause: hands N or starts BENCHES", {"HANDS", "STARTS"}),
    ("a travel entry: `within room N` or `between rooms N`", {"WITHIN", "BETWEEN"}),
)

_BLOCK_KEYWORDS = {"ROBOT", "HUMAN", "ROOM", "ITEM", "TOOL", "DURATIONS", "TRAVEL", "ACTION",
                   "PROCESS", "SCENARIO"}

# Common mistakes, recognised by the parser state they leave (lark's `match_examples`).
_EXAMPLES: dict[str, list[str]] = {
    "missing `{` after the room name": [
        "scenario s\nroom r itemsbench b { }\n",
        "scenario s\nroom r\n",
    ],
    "missing `{` after the bench name": [
        "scenario s\nroom r { itemsbench b agentposes 1 }\n",
        "scenario s\nroom r { itemsbench b }\n",
    ],
    "missing `{` after `process`": ["scenario s\nprocess a { }\n", "scenario s\nprocess\n"],
    "missing `{` after `durations`": ["scenario s\ndurations navigate 1\n", "scenario s\ndurations\n"],
    "missing `{` after `travel`": ["scenario s\ntravel within room 1\n", "scenario s\ntravel\n"],
    "missing `{` after the item names of a process block": [
        "scenario s\nprocess { a step1 connect }\n",
        "scenario s\nprocess { a }\n",
        "scenario s\nprocess { a[1..2] step1 connect }\n",
        "scenario s\nprocess { a, b step1 connect }\n",
    ],
    "missing a name after the comma (a stray comma?)": [
        "scenario s\nrobot a,\n", "scenario s\nrobot a, 1\n",
        "scenario s\nrobot a starts b,\n",
        "scenario s\nitem a for b,\n", "scenario s\nitem a stored b,\n",
        "scenario s\nitem a,\n",
        "scenario s\nprocess { a, { } }\n",
        "scenario s\nprocess { a { s connect with t, } }\n",
        "scenario s\nprocess { a { s connect by t, } }\n",
        "scenario s\nprocess { a { s connect at t, } }\n",
        "scenario s\nprocess { a { s connect after t, } }\n",
    ],
}


def _phrase(expected: Iterable[str]) -> str:
    """`{"ITEMSBENCH", "TOOLBENCH", "WORKBENCH", "RBRACE"}` -> "a bench kind: ..., or `}`"."""
    left = set(expected)
    parts = []
    for words, group in _GROUPS:
        if group <= left:
            parts.append(words)
            left -= group
    for name in sorted(left, key=lambda n: (n not in _WORDS, n)):
        parts.append(_WORDS.get(name, f"`{name.lower()}`"))
    if not parts:
        return "something else"
    if len(parts) == 1:
        return parts[0]
    return ", ".join(parts[:-1]) + " or " + parts[-1]


def _keywords(expected: Iterable[str]) -> list[str]:
    return [n.lower() for n in expected if n.isalpha() and n.isupper() and n not in _WORDS]


def _open_block(value_stack: list) -> tuple[str, Token] | None:
    """The innermost block still open at the error: ("room `hall`", its `{` token)."""
    depth = 0
    for i in range(len(value_stack) - 1, -1, -1):
        v = value_stack[i]
        if not isinstance(v, Token):
            continue
        if v.type == "RBRACE":
            depth += 1
        elif v.type == "LBRACE":
            if depth:
                depth -= 1
                continue
            before = [w for w in value_stack[max(0, i - 3):i]]
            return _describe_block(before), v
    return None


def _describe_block(before: list) -> str:
    last = before[-1] if before else None
    if isinstance(last, Tree) and last.data == "names":
        return "the block of " + ", ".join(_tree_words(last))
    if isinstance(last, Token) and last.type == "NAME":
        kind = before[-2] if len(before) >= 2 else None
        if isinstance(kind, Token) and kind.type == "ROOM":
            return f"room `{last}`"
        if isinstance(kind, Tree) and kind.data == "bench_kind":
            return f"bench `{last}`"
        return f"`{last}`"
    if isinstance(last, Token):
        return f"`{last.value}`"
    return "the block"


def _tree_words(tree: Tree) -> list[str]:
    out = []
    for child in tree.children:
        if isinstance(child, Token):
            out.append(f"`{child}`")
        elif isinstance(child, Tree) and child.data == "range":
            n, lo, _, hi = child.children
            out.append(f"`{n}[{lo}..{hi}]`")
    return out


def _syntax_diagnostic(exc: UnexpectedInput, text: str, uri: str) -> Diagnostic:
    """One located message that says what was expected in words, and what was meant."""
    d = _describe_syntax_error(exc, text, uri)
    if d.hint is None:
        hint = ("the file seems cut off: finish the last line and close every `{`"
                if "ends too early" in d.message else
                "docs/language.md shows every line of the language with an example")
        d = Diagnostic(d.severity, d.code, d.message, d.pos, hint, d.related)
    return d


def _describe_syntax_error(exc: UnexpectedInput, text: str, uri: str) -> Diagnostic:
    ip = getattr(exc, "interactive_parser", None)
    value_stack = list(ip.parser_state.value_stack) if ip is not None else []
    hint = None
    related: list[tuple[str, SourcePosition]] = []

    if isinstance(exc, UnexpectedCharacters):
        line, column = exc.line, exc.column
        index = exc.pos_in_stream if exc.pos_in_stream is not None else 0
        char = text[index] if 0 <= index < len(text) else ""
        pos = SourcePosition(uri, line, column, line, column + 1)
        expected = _phrase(exc.allowed or ())
        if char.isalpha() and char.isupper():
            word = re.match(r"[A-Za-z0-9_]+", text[index:])
            shown = word.group(0) if word else char
            return Diagnostic("error", "syntax", f"names are lower case: `{shown}` is not a name",
                              SourcePosition(uri, line, column, line, column + len(shown)),
                              hint=f"write `{shown.lower()}`; names match [a-z_][a-z0-9_]*")
        if char == '"':
            return Diagnostic("error", "syntax", "a title in double quotes must end on its line",
                              pos, hint='close it with `"`, or remove the quote')
        if char == "-" or (char.isalnum() and not char.isascii()):
            message = f"unexpected character `{char}` in a name"
            return Diagnostic("error", "syntax", message, pos,
                              hint="names use only a-z, 0-9 and `_`, e.g. `tool_for_human`")
        if not char.isprintable() or char.isspace():
            return Diagnostic("error", "syntax", f"unexpected control character U+{ord(char):04X}"
                              if char else "unexpected end of the file", pos,
                              hint="a .gis file is plain text; remove the character")
        return Diagnostic("error", "syntax", f"unexpected character `{char}`: expected {expected}",
                          pos)

    if not isinstance(exc, UnexpectedToken):  # UnexpectedEOF and future kinds
        return Diagnostic("error", "syntax", f"cannot read the file: {exc}",
                          SourcePosition(uri, getattr(exc, "line", 1) or 1,
                                         getattr(exc, "column", 1) or 1))

    token: Token = exc.token
    expected_set = set(exc.accepts or exc.expected or ())
    expected = _phrase(expected_set)
    at_end = token.type == "$END"
    if at_end:
        line, column = _end_position(text)
        pos = SourcePosition(uri, line, column, line, column + 1)
        shown = "the end of the file"
    else:
        line, column = token.line or 1, token.column or 1
        end_column = token.end_column if token.end_line == token.line else column + 1
        pos = SourcePosition(uri, line, column, line, end_column or column + 1)
        shown = {"NUMBER": f"the number `{token}`", "NAME": f"`{token}`",
                 "STRING": "a title"}.get(token.type, f"`{token}`")

    block = _open_block(value_stack)
    if block is not None:
        brace = block[1]
        related.append((f"{block[0]} opens here", SourcePosition(uri, brace.line, brace.column,
                                                                 brace.line, brace.column + 1)))

    # 1. common mistakes recognised by parser state
    label = _match_examples(exc)
    if label is not None:
        if label.startswith("missing `{`"):
            return Diagnostic("error", "syntax", f"{label}: found {shown}", pos,
                              hint="a block is written `NAME { ... }`")
        if label.startswith("missing a name after the comma") and token.type not in ("NAME", "NUMBER"):
            return Diagnostic("error", "syntax", f"{label}: found {shown}", pos,
                              hint="remove the trailing comma, or add the missing name")

    word = str(token).lower() if token.type == "NAME" else ""
    is_block_word = word.upper() in _BLOCK_KEYWORDS
    prev = value_stack[-1] if value_stack else None
    prev2 = value_stack[-2] if len(value_stack) >= 2 else None

    # 2. the file's first line
    if "SCENARIO" in expected_set:
        if at_end:
            return Diagnostic("error", "syntax", "the file is empty: a .gis file starts with "
                              "`scenario NAME \"title\"`", pos,
                              hint='write e.g. `scenario my_site "My site"` on the first line')
        return Diagnostic("error", "syntax", f"expected `scenario NAME \"title\"` first, found "
                          f"{shown}", pos, hint="a .gis file starts with its scenario line")
    if word == "scenario":
        return Diagnostic("error", "syntax", "a second `scenario` line: a file describes one "
                          "scenario", pos, hint="split the file, or remove this line")

    # 3. a comma that swallowed the next line's keyword: `robot a,` then `human b`
    swallowed = _swallowed_keyword(prev, prev2)
    if swallowed is not None:
        comma_at = text.rfind(",", 0, swallowed.start_pos or 0)
        cl, cc = _line_col(text, comma_at) if comma_at >= 0 else (swallowed.line, swallowed.column)
        return Diagnostic("error", "syntax", f"a stray comma: the `{swallowed}` after it was read "
                          "as a name", SourcePosition(uri, cl, cc, cl, cc + 1),
                          hint="remove the comma at the end of the list")

    # 4. a closing brace is missing: a block keyword (or the end) arrives inside a block
    if "RBRACE" in expected_set and (at_end or is_block_word or token.type in _BLOCK_KEYWORDS) \
            and block:
        return Diagnostic("error", "syntax", f"missing `}}` to close {block[0]}: found {shown}",
                          pos, hint="close every `{` with a `}`", related=related)

    # 5. a comma where none belongs, a number for a name, a misspelt keyword, a missing comma
    if token.type == "COMMA":
        return Diagnostic("error", "syntax", f"a stray comma: expected {expected}", pos,
                          hint="commas separate the names of one list; remove this one",
                          related=related)
    if token.type == "NUMBER" and "NAME" in expected_set:
        return Diagnostic("error", "syntax", f"expected a name, found the number `{token}`", pos,
                          hint="names start with a letter or `_` (e.g. `robot1`); a range is "
                               "written `name[1..4]`", related=related)
    if token.type == "NAME" and "NAME" not in expected_set:
        guess = _suggest_keyword(word, _keywords(expected_set))
        if guess:
            return Diagnostic("error", "syntax", f"unknown keyword `{token}`; did you mean "
                              f"`{guess}`?", pos, hint=f"expected {expected}", related=related)
        if isinstance(prev, Token) and prev.type == "NAME" and "COMMA" in expected_set or \
                isinstance(prev, Tree) and prev.data in ("names", "range"):
            hint = "a missing comma? the names of one list are separated by commas"
        return Diagnostic("error", "syntax", f"unexpected {shown}: expected {expected}", pos,
                          hint=hint, related=related)
    if at_end:
        return Diagnostic("error", "syntax", f"the file ends too early: expected {expected}", pos,
                          related=related)
    return Diagnostic("error", "syntax", f"unexpected {shown}: expected {expected}", pos,
                      related=related)


def _swallowed_keyword(prev, prev2) -> Token | None:
    """The block keyword that ended a names list because a comma came before it."""
    last = None
    if isinstance(prev, Tree) and prev.data == "names" and len(prev.children) >= 2:
        last = prev.children[-1]
    elif isinstance(prev, Token) and isinstance(prev2, Token) and prev2.type == "COMMA":
        last = prev
    if isinstance(last, Token) and last.type == "NAME" and str(last).upper() in _BLOCK_KEYWORDS:
        return last
    return None


def _suggest_keyword(word: str, keywords: Iterable[str]) -> str | None:
    """A keyword one or two edits away (`robots`, `stord`, `wiht`); nothing for `b`."""
    if len(word) < 2:
        return None
    limit = 1 if len(word) <= 4 else 2
    best = min(((OSA.distance(word, k), k) for k in keywords), default=None)
    return best[1] if best is not None and best[0] <= limit else None


def _match_examples(exc: UnexpectedInput) -> str | None:
    """The label of `_EXAMPLES` whose error leaves the parser in the same state.

    Lark's `match_examples` also compares the depth of the parser stack, which depends on how
    many lines came before; when it finds nothing, the state alone decides.
    """
    try:
        label = exc.match_examples(parser().parse, _EXAMPLES, use_accepts=True)
        if label is not None:
            return label
        state = _state_of(exc)
        if state is None:
            return None
        for label, examples in _example_states().items():
            if state in examples:
                return label
    except Exception:  # the error message must never fail because of the matching
        return None
    return None


def _state_of(exc: UnexpectedInput):
    ip = getattr(exc, "interactive_parser", None)
    return ip.parser_state.position if ip is not None else None


@functools.lru_cache(maxsize=1)
def _example_states() -> dict[str, set]:
    out: dict[str, set] = {}
    for label, examples in _EXAMPLES.items():
        for example in examples:
            try:
                parser().parse(example)
            except UnexpectedInput as ut:
                state = _state_of(ut)
                if state is not None:
                    out.setdefault(label, set()).add(state)
    return out


def _end_position(text: str) -> tuple[int, int]:
    """Just after the last character that is not blank: where a missing `}` belongs."""
    stripped = text.rstrip()
    if not stripped:
        return 1, 1
    return _line_col(stripped, len(stripped))


# ---- the tree walk ---------------------------------------------------------------------------

class _Builder:
    """Builds the Scenario from Lark's tree; errors of the walk are collected, then raised."""

    def __init__(self, uri: str, text: str):
        self.uri = uri
        self.text = text
        self.problems = Collector()

    # positions
    def pos(self, node) -> SourcePosition:
        if isinstance(node, Token):
            return SourcePosition(self.uri, node.line or 1, node.column or 1,
                                  node.end_line or node.line or 1, node.end_column or node.column or 1)
        meta = getattr(node, "meta", None)
        if meta is None or getattr(meta, "empty", True):
            return SourcePosition(self.uri, 1, 1)
        return SourcePosition(self.uri, meta.line, meta.column, meta.end_line, meta.end_column)

    def span(self, first, last) -> SourcePosition:
        a, b = self.pos(first), self.pos(last)
        return SourcePosition(self.uri, a.line, a.column, b.end_line, b.end_column)

    # numbers and names
    def number(self, token: Token, what: str) -> float | None:
        """A duration or travel time: at most MAX_DURATION, at most MAX_DECIMALS decimals.

        Checked on the digits before any float is made: `float` of a 400-digit number is
        `inf`, and more decimals than the output writes would turn 1e-7 into a duration 0.
        """
        text = str(token)
        digits, _, decimals = text.partition(".")
        if len(decimals.rstrip("0")) > MAX_DECIMALS or _bounded(digits, MAX_DURATION) is None \
                or float(text) > MAX_DURATION:
            self.problems.error("out-of-range", f"{_fill(what, text)} is out of range: "
                                f"{DURATION_RULE}", self.pos(token),
                                hint="check the number; docs/language.md (Limits) lists the "
                                     "ranges of every number")
            return None
        return float(text)

    def whole(self, token: Token, what: str, rule: str, high: int = MAX_NAMES) -> int | None:
        """A count or a range bound: a whole number from 0 to `high`, read exactly (no float:
        `int(float("1" + "0" * 400))` is an OverflowError, and 10**17 + 1 is not exact)."""
        text = str(token)
        digits, _, decimals = text.partition(".")
        if decimals.strip("0"):
            below = _bounded(digits, 10**15)
            fix = (f"write `{below}` or `{below + 1}`" if below is not None
                   else f"write a whole number: {rule}")
            self.problems.error("syntax", f"{_fill(what, None)} must be a whole number, not "
                                f"`{_shown(text)}`", self.pos(token), hint=fix)
            return None
        value = _bounded(digits, high)
        if value is None:
            self.problems.error("out-of-range", f"{_fill(what, text)} is out of range: {rule}",
                                self.pos(token), hint="check the number; docs/language.md "
                                "(Limits) lists the ranges of every number")
        return value

    def names(self, tree: Tree) -> list[tuple[str, SourcePosition]]:
        """A `names` list with ranges expanded, each name with the place it was written."""
        out: list[tuple[str, SourcePosition]] = []
        for child in tree.children:
            out.extend(self.name(child))
        return out

    def name(self, node) -> list[tuple[str, SourcePosition]]:
        if isinstance(node, Token):
            return [(str(node), self.pos(node))]
        base, lo_tok, _, hi_tok = node.children
        pos = self.pos(node)
        written = f"{base}[{_shown(str(lo_tok))}..{_shown(str(hi_tok))}]"  # as the file has it
        lo, hi = (self.whole(t, "the range bound {n}", f"in `{written}`, a bound is a whole "
                             f"number from 0 to {MAX_BOUND:,}", high=MAX_BOUND)
                  for t in (lo_tok, hi_tok))
        if lo is None or hi is None:
            return []
        if lo > hi:
            self.problems.error("bad-range", f"the range `{written}` is empty: it counts "
                                "down", pos, hint=f"write `{base}[{hi_tok}..{lo_tok}]`")
            return []
        if hi - lo + 1 > MAX_NAMES:
            self.problems.error("bad-range", f"the range `{written}` names {hi - lo + 1:,} "
                                f"things: a range names at most {MAX_NAMES:,}", pos,
                                hint="check the bounds")
            return []
        return [(f"{base}{k}", pos) for k in range(lo, hi + 1)]

    def pose_refs(self, tree: Tree) -> list[PoseRef]:
        """`bench`, `bench.agentpose2`, `bench[1..2].itempose1`: one PoseRef per bench."""
        children = tree.children
        suffix = children[1] if len(children) > 1 else None
        kind = index = None
        if suffix is not None:
            match = _POSE_SUFFIX.fullmatch(str(suffix))
            if match is None:
                guess = did_you_mean(re.sub(r"[0-9]+$", "", str(suffix)), POSE_KINDS)
                digits = re.search(r"[0-9]+$", str(suffix))
                meant = f"; did you mean `{guess}{digits.group(0) if digits else 1}`?" if guess else ""
                self.problems.error("syntax", f"`{suffix}` is not a pose{meant}", self.pos(suffix),
                                    hint="a pose is agentposeK, itemposeK or toolposeK, "
                                         "e.g. `pallet1.itempose2`")
            else:
                kind, index = match.group(1), _bounded(match.group(2), MAX_NAMES)
                if index is None:
                    self.problems.error("out-of-range", f"the pose index of `{_shown(str(suffix))}`"
                                        f" is out of range: a bench has at most {MAX_NAMES:,} "
                                        "poses of a kind", self.pos(suffix),
                                        hint=f"write e.g. `{kind}1`")
        pos = self.pos(tree)
        return [PoseRef(bench, kind, index, pos) for bench, _ in self.name(children[0])]

    def once(self, seen: dict, clause: str, node, owner: str) -> bool:
        """A clause written twice in one line is an error; the first one counts."""
        if clause in seen:
            self.problems.error("duplicate-clause", f"`{clause}` is given twice for {owner}",
                                self.pos(node), hint="keep one of them",
                                related=[(f"the first `{clause}`", seen[clause])])
            return False
        seen[clause] = self.pos(node)
        return True

    # the whole file
    def scenario(self, tree: Tree) -> Scenario:
        agents: list[Agent] = []
        rooms: list[Room] = []
        benches: list[Bench] = []
        things: list[Thing] = []
        steps: list[ProcessStep] = []
        durations: list[tuple[str, float, SourcePosition]] = []
        actions: list[ActionKind] = []
        travel: Travel | None = None
        travel_pos: SourcePosition | None = None
        last_step: dict[str, str] = {}

        head, *statements = tree.children
        name_tok, title_tok = head.children
        self.totals(statements)
        for st in statements:
            kind = st.data
            if kind == "agent_line":
                agents += self.agent_line(st)
            elif kind == "room_block":
                room, room_benches = self.room_block(st)
                rooms.append(room)
                benches += room_benches
            elif kind == "thing_line":
                things += self.thing_line(st)
            elif kind == "durations_block":
                for entry in st.children:
                    n, value = entry.children
                    number = self.number(value, f"the duration {{n}} of `{n}`")
                    if number is not None:
                        durations.append((str(n), number, self.span(n, value)))
            elif kind == "travel_block":
                new = self.travel_block(st)
                if travel_pos is not None:
                    self.problems.error("duplicate-block", "a second `travel` block",
                                        self.pos(st), hint="keep one `travel` block",
                                        related=[("the first one", travel_pos)])
                elif new is not None:
                    travel, travel_pos = new, self.pos(st)
            elif kind == "action_line":
                action = self.action_line(st)
                if action is not None:
                    actions.append(action)
            elif kind == "process_block":
                for block in st.children:
                    steps += self.item_block(block, last_step)

        self.problems.raise_if_errors()
        return Scenario(
            name=str(name_tok),
            title=_unquote(title_tok) if title_tok is not None else "",
            agents=tuple(agents), rooms=tuple(rooms), benches=tuple(benches),
            things=tuple(things), steps=tuple(steps), durations=tuple(durations),
            travel=travel, actions=tuple(actions), uri=self.uri, pos=self.pos(head),
        )

    def totals(self, statements: list[Tree]) -> None:
        """Count what the site declares, on the tree, before any range is expanded; the first
        line that takes a total over its limit (LIMITS) is an error, raised at once."""
        counted = dict.fromkeys(LIMITS, 0)
        crossed: set[str] = set()

        def add(total: str, n: int, node, what: str) -> None:
            before = counted[total]
            counted[total] += n
            if counted[total] > LIMITS[total] and total not in crossed:
                crossed.add(total)
                self.problems.error(
                    "too-large", f"the site has more than {LIMITS[total]:,} "
                    f"{_TOTAL_WORDS[total]}: {what} {n:,}, after {before:,} before it",
                    self.pos(node), hint="a range written too wide (`part[1..100000]`), or a "
                    "site to split; docs/language.md (Limits) has every limit")

        def size(names) -> int:
            return sum(1 if isinstance(c, Token) else _range_size(c) for c in names.children) \
                if names is not None else 0

        def clause(tree: Tree, data: str):
            return next((c for c in tree.children[2:] if c.data == data), None)

        for st in statements:
            if st.data == "agent_line":
                names = st.children[1]
                n = size(names)
                add("agents", n, names, "this line adds")
                hands_clause = clause(st, "hands_clause")
                hands = (_quiet_whole(hands_clause.children[0]) if hands_clause is not None
                         else 1) or 0
                add("poses", n * hands, hands_clause.children[0] if hands_clause else names,
                    "the hands of this line add")
                starts = clause(st, "starts_clause")
                add("references", n * size(starts.children[0] if starts else None), names,
                    "this line adds")
            elif st.data == "room_block":
                for bench in st.children[1:]:
                    for count in bench.children[2:]:
                        add("poses", _quiet_whole(count.children[1]) or 0, count.children[1],
                            "this count adds")
            elif st.data == "thing_line":
                names = st.children[1]
                n = size(names)
                add("things", n, names, "this line adds")
                listed = sum(size(c.children[0]) for c in st.children[2:]
                             if c.data in ("for_clause", "stored_clause"))
                add("references", n * listed, names, "this line adds")
            elif st.data == "process_block":
                for block in st.children:
                    n = size(block.children[0])
                    for step in block.children[1:]:
                        refs = 0
                        for c in step.children[2:]:
                            if c.data in ("with_clause", "by_clause"):
                                refs += size(c.children[0])
                            else:  # at (pose_ref) and after (step_ref): a name or a range first
                                refs += sum(size(Tree("names", [r.children[0]])) for r in c.children)
                        add("steps", n, step.children[0], "this step line adds one per item,")
                        add("references", n * refs, step.children[0],
                            "this step line adds, for each item,")
        self.problems.raise_if_errors()

    def agent_line(self, tree: Tree) -> list[Agent]:
        kind_tree, names_tree, *clauses = tree.children
        kind = str(kind_tree.children[0])
        hands, starts, refs, seen = 1, (), [], {}
        names = self.names(names_tree)
        owner = f"`{names[0][0]}`" if names else "the agent"
        for clause in clauses:
            if clause.data == "hands_clause" and self.once(seen, "hands", clause, owner):
                hands = self.whole(clause.children[0], "the number of hands {n}",
                                   f"an agent has 0 to {MAX_NAMES:,} hands")
                hands = 1 if hands is None else hands
            elif clause.data == "starts_clause" and self.once(seen, "starts", clause, owner):
                listed = self.names(clause.children[0])
                starts = tuple(n for n, _ in listed)
                refs += [("starts", n, p) for n, p in listed]
        return [Agent(name, kind, hands, starts, pos, tuple(refs)) for name, pos in names]

    def room_block(self, tree: Tree) -> tuple[Room, list[Bench]]:
        name_tok, *bench_trees = tree.children
        benches = []
        for b in bench_trees:
            kind_tree, bname, *counts = b.children
            values = {"agentposes": 0, "itemposes": 0, "toolposes": 0}
            seen: dict = {}
            for c in counts:
                what = str(c.children[0].children[0])
                if self.once(seen, what, c, f"bench `{bname}`"):
                    words = what.replace("poses", " poses")
                    count = self.whole(c.children[1], f"the number of {words} {{n}}",
                                       f"a bench has 0 to {MAX_NAMES:,} {words}")
                    values[what] = count or 0
            benches.append(Bench(str(bname), str(kind_tree.children[0]), str(name_tok),
                                 values["agentposes"], values["itemposes"], values["toolposes"],
                                 self.pos(bname)))
        room = Room(str(name_tok), tuple(b.name for b in benches), self.pos(name_tok))
        return room, benches

    def thing_line(self, tree: Tree) -> list[Thing]:
        kind_tree, names_tree, *clauses = tree.children
        kind = str(kind_tree.children[0])
        names = self.names(names_tree)
        owner = f"`{names[0][0]}`" if names else f"the {kind}"
        for_agents: tuple[str, ...] = ()
        stored: tuple[str, ...] = ()
        at: PoseRef | None = None
        fixed = False
        refs: list[tuple[str, str, SourcePosition]] = []
        seen: dict = {}
        for clause in clauses:
            data = clause.data
            if data == "for_clause" and self.once(seen, "for", clause, owner):
                listed = self.names(clause.children[0])
                for_agents = tuple(n for n, _ in listed)
                refs += [("for", n, p) for n, p in listed]
            elif data == "stored_clause" and self.once(seen, "stored", clause, owner):
                listed = self.names(clause.children[0])
                stored = tuple(n for n, _ in listed)
                refs += [("stored", n, p) for n, p in listed]
            elif data == "place_clause" and self.once(seen, "at", clause, owner):
                ref_tree = clause.children[0]
                poses = self.pose_refs(ref_tree)
                if len(poses) != 1 or isinstance(ref_tree.children[0], Tree):
                    self.problems.error("syntax", f"{owner} stands at one pose, not a range",
                                        self.pos(ref_tree), hint="write `at bench.itempose1`")
                elif poses:
                    at = poses[0]
            elif data == "fixed_clause" and self.once(seen, "fixed", clause, owner):
                fixed = True
        return [Thing(name, kind, for_agents, stored, at, fixed, pos, tuple(refs))
                for name, pos in names]

    def travel_block(self, tree: Tree) -> Travel | None:
        values: dict[str, float] = {}
        seen: dict = {}
        for entry in tree.children:
            key = "within room" if entry.data == "travel_within" else "between rooms"
            if self.once(seen, key, entry, "`travel`"):
                value = self.number(entry.children[0], f"the travel time {{n}} ({key})")
                # None: out of range, already reported; 0 stays 0 for check's bad-duration
                values[key] = 1.0 if value is None else value
        missing = [k for k in ("within room", "between rooms") if k not in values]
        if missing:
            self.problems.error("syntax", f"`travel` needs `{missing[0]} N`", self.pos(tree),
                                hint="write `travel { within room 5  between rooms 15 }`")
            return None
        return Travel(values["within room"], values["between rooms"], self.pos(tree))

    def action_line(self, tree: Tree) -> ActionKind | None:
        name_tok, family_tok, duration_tree = tree.children
        family = str(family_tok)
        if family not in FAMILIES:
            guess = did_you_mean(family, FAMILIES)
            meant = f"; did you mean `{guess}`?" if guess else ""
            self.problems.error("unknown-name", f"unknown action family `{family}`{meant}",
                                self.pos(family_tok),
                                hint="an `action` line derives from manipulate or collaborate")
            return None
        if duration_tree is not None:
            duration = self.number(duration_tree.children[0],
                                   f"the duration {{n}} of `{name_tok}`")
            duration = DEFAULT_DURATIONS.get(family, 1.0) if duration is None else duration
        else:
            duration = DEFAULT_DURATIONS.get(family, 1.0)
        return ActionKind(str(name_tok), family, duration,
                          f"derived from {family} by an `action` line", "file", self.pos(tree))

    def item_block(self, tree: Tree, last_step: dict[str, str]) -> list[ProcessStep]:
        """The steps of a block, each step line for every item in turn (`a[1..2] { s1 .. s2 .. }`
        gives a1.s1, a2.s1, a1.s2, a2.s2); clauses are read once, so an error is reported once."""
        names_tree, *step_trees = tree.children
        items = self.names(names_tree)
        specs = [self.step_spec(st) for st in step_trees]
        out = []
        for step, action, with_, by, at, after, pos, refs in specs:
            for item, item_pos in items:
                if after:
                    parents = tuple(self.step_refs(after, item))
                    explicit = True
                elif item in last_step and last_step[item] != step:
                    # (a step declared twice does not follow itself: check reports the duplicate)
                    parents = (StepRef(item, last_step[item], pos),)
                    explicit = False
                else:
                    parents, explicit = (), False
                last_step[item] = step
                out.append(ProcessStep(
                    item=item, name=step, action=action,
                    with_=tuple(n for n, _ in with_), by=tuple(n for n, _ in by), at=tuple(at),
                    parents=parents, explicit_after=explicit, pos=pos,
                    ref_pos=(("item", item, item_pos), *refs)))
        if items:
            self.step_refs([r for spec in specs for r in spec[5]], items[0][0], report=True)
        return out

    def step_spec(self, st: Tree):
        step_tok, action_tok, *clauses = st.children
        step = str(step_tok)
        with_: list[tuple[str, SourcePosition]] = []
        by: list[tuple[str, SourcePosition]] = []
        at: list[PoseRef] = []
        after: list = []
        seen: dict = {}
        owner = f"step `{step}`"
        for clause in clauses:
            data = clause.data
            if data == "with_clause" and self.once(seen, "with", clause, owner):
                with_ = self.names(clause.children[0])
            elif data == "by_clause" and self.once(seen, "by", clause, owner):
                by = self.names(clause.children[0])
            elif data == "at_clause" and self.once(seen, "at", clause, owner):
                at = [p for ref in clause.children for p in self.pose_refs(ref)]
            elif data == "after_clause" and self.once(seen, "after", clause, owner):
                after = list(clause.children)
        refs = [("with", n, p) for n, p in with_] + [("by", n, p) for n, p in by]
        refs.append(("action", str(action_tok), self.pos(action_tok)))
        return step, str(action_tok), with_, by, at, after, self.pos(step_tok), refs

    def step_refs(self, refs: list[Tree], item: str, report: bool = False) -> list[StepRef]:
        """`step1` (the same item), `base.step1`, `corner[1..4].step2` (each item of the range).

        Errors (a range without a step, a bad range) are reported once, on the `report` call.
        """
        out = []
        for ref in refs:
            pos = self.pos(ref)
            children = ref.children
            if len(children) == 1 or children[1] is None:
                only = children[0]
                if isinstance(only, Tree):
                    if report:
                        base, lo, _, hi = only.children
                        self.problems.error("syntax", "an `after` reference to a range needs a "
                                            "step", pos, hint=f"write `{base}[{lo}..{hi}].step1`")
                    continue
                out.append(StepRef(item, str(only), pos))
            elif report:
                self.name(children[0])  # a bad range is reported here, once
            else:
                out += [StepRef(name, str(children[1]), pos)
                        for name, _ in self.name_quiet(children[0])]
        return out

    def name_quiet(self, node) -> list[tuple[str, SourcePosition]]:
        """`name` without reporting: the `report` pass of step_refs does that once."""
        saved = self.problems
        self.problems = Collector()
        try:
            return self.name(node)
        finally:
            self.problems = saved


def _unquote(token: Token) -> str:
    inner = str(token)[1:-1]
    return re.sub(r"\\(.)", lambda m: m.group(1) if m.group(1) in '"\\' else m.group(0), inner)


__all__ = ["parse_text", "parse_file", "read_source", "parser", "grammar_text", "PARSE_CODES",
           "MAX_NAMES", "MAX_BYTES", "MAX_BOUND", "MAX_DURATION", "MAX_DECIMALS", "LIMITS"]
