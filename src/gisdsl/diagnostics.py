"""Located diagnostics: every message about a `.gis` file says where, what and how to fix it.

Errors are collected, not raised one by one, so that a user sees every problem of a pass
at once (as miniwdl's multi-error collector does). `GisError` carries the list, bounded as
compilers bound theirs: the first `MAX_SHOWN` errors and warnings in full, and for the rest
one diagnostic that counts them (`more-errors`, `more-warnings`), located at the first of
them.
"""

from __future__ import annotations

import functools
import re
from typing import Callable, Iterable, Sequence

import attrs
from rapidfuzz import process as _fuzzy


@attrs.frozen(order=True)
class SourcePosition:
    """Where a node of the model was written: 1-based line and column, as editors count."""

    uri: str
    line: int
    column: int
    end_line: int = attrs.field(default=0)
    end_column: int = attrs.field(default=0)

    def __str__(self) -> str:
        return f"{self.uri}:{self.line}:{self.column}"


UNKNOWN_POSITION = SourcePosition("<unknown>", 0, 0)
_PRINTABLE = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u2028\u2029]")


@attrs.frozen
class Diagnostic:
    """One problem: `code` is stable for scripts (`--json`), `message` is for people."""

    severity: str  # "error" | "warning"
    code: str
    message: str
    pos: SourcePosition | None = None
    hint: str | None = None
    related: tuple[tuple[str, SourcePosition], ...] = ()
    # a diagnostic that stands for this many others of its severity, not shown (`bounded`)
    omitted: int = 0

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    @property
    def counted(self) -> int:
        """How many diagnostics this one is in a total: itself, or those it stands for."""
        return self.omitted or 1

    def as_json(self) -> dict:
        out: dict = {"severity": self.severity, "code": self.code, "message": self.message}
        if self.pos is not None:
            out.update(file=self.pos.uri, line=self.pos.line, column=self.pos.column)
        if self.hint:
            out["hint"] = self.hint
        if self.related:
            out["related"] = [
                {"note": note, "file": p.uri, "line": p.line, "column": p.column}
                for note, p in self.related
            ]
        if self.omitted:
            out["omitted"] = self.omitted
        return out


# A pass reports this many errors, and this many warnings, in full; one more diagnostic
# counts the rest. 100,000 errors of one misspelt range would otherwise take minutes to word
# (each with its did-you-mean) and scroll every useful one off the screen.
MAX_SHOWN = 50
_MORE_HINT = ("fix the ones above and check again: one mistake (a misspelt name, a range "
              "written wrong) often makes many")


def more_diagnostic(severity: str, omitted: int, pos: SourcePosition | None,
                    limit: int = MAX_SHOWN) -> Diagnostic:
    """The diagnostic that stands for `omitted` others of a severity, from `pos` (the first
    of them) on."""
    def message(word: str) -> str:
        return (f"... and {plural(omitted, 'more ' + word)} from here on "
                f"({omitted + limit:,} in all; the first {limit:,} are shown)")

    if severity == "error":
        return Diagnostic("error", "more-errors", message("error"), pos, _MORE_HINT,
                          omitted=omitted)
    return Diagnostic("warning", "more-warnings", message("warning"), pos, _MORE_HINT,
                      omitted=omitted)


def bounded(diagnostics: Iterable[Diagnostic], limit: int = MAX_SHOWN) -> list[Diagnostic]:
    """The first `limit` errors and the first `limit` warnings, in their order; the rest of
    each severity counted by one `more_diagnostic` placed after the last one kept."""
    kept: list[Diagnostic] = []
    shown: dict[str, int] = {}
    left: dict[str, list] = {}  # severity -> [count, position of the first left out]
    for d in diagnostics:
        n = shown.get(d.severity, 0)
        if n < limit:
            shown[d.severity] = n + 1
            kept.append(d)
        else:
            entry = left.setdefault(d.severity, [0, d.pos])
            entry[0] += d.counted
    for severity, (count, pos) in left.items():
        last = max(i for i, d in enumerate(kept) if d.severity == severity)
        kept.insert(last + 1, more_diagnostic(severity, count, pos, limit))
    return kept


class GisError(Exception):
    """Raised when a pass found errors; the diagnostics list holds them, bounded (`bounded`:
    the first `MAX_SHOWN` of each severity, and one that counts the rest)."""

    def __init__(self, diagnostics: Sequence[Diagnostic]):
        self.diagnostics = list(diagnostics)
        first = self.diagnostics[0] if self.diagnostics else None
        super().__init__(str(first.message) if first else "error")


class Collector:
    """Gathers the diagnostics of one pass; `raise_if_errors` ends the pass."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []

    def error(self, code: str, message: str, pos: SourcePosition | None = None,
              hint: str | None = None, related: Iterable[tuple[str, SourcePosition]] = ()) -> None:
        self.diagnostics.append(Diagnostic("error", code, message, pos, hint, tuple(related)))

    def warning(self, code: str, message: str, pos: SourcePosition | None = None,
                hint: str | None = None, related: Iterable[tuple[str, SourcePosition]] = ()) -> None:
        self.diagnostics.append(Diagnostic("warning", code, message, pos, hint, tuple(related)))

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    def raise_if_errors(self) -> None:
        if self.errors:
            raise GisError(bounded(self.diagnostics))


def plural(n: int, word: str) -> str:
    """`1 step`, `3 steps`, `12,000 steps`: counts in messages read as English."""
    return f"{n:,} {word}" + ("s" if n != 1 else "")


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """The closest known name, for 'unknown bench `palet1`; did you mean `pallet1`?'."""
    return NearestName(candidates)(name)


class NearestName:
    """`did_you_mean` against one set of names, prepared once (sorted, each once) for the
    many unknown names a file may have, and remembered per name."""

    def __init__(self, candidates: Iterable[str]):
        self.choices = sorted(set(candidates))
        self._found: dict[str, str | None] = {}

    def __call__(self, name: str) -> str | None:
        if name not in self._found:
            best = (_fuzzy.extractOne(name, self.choices, score_cutoff=60)
                    if self.choices else None)
            self._found[name] = best[0] if best else None
        return self._found[name]


Suggestion = Callable[[], str]  # the words a message ends in, worked out only when shown


def source_lines(text: str) -> list[str]:
    """The lines of a source as the parser counts them: split at `\\n` alone. (The parser
    reads `\\r\\n` and `\\r` as `\\n`: `parse.source.normalise_line_ends`.) A form feed,
    a vertical tab or a Unicode line separator is a character of its line, as in the LSP's
    positions, never a line break: `str.splitlines` would break there and show the wrong
    line under the right line number."""
    return text.split("\n")


@functools.lru_cache(maxsize=8)
def _lines(text: str) -> list[str]:
    """The lines of a source, split once however many diagnostics it has (splitting per
    diagnostic made 20,000 warnings on one file take minutes); a str caches its own hash."""
    return source_lines(text)


def render(diagnostic: Diagnostic, sources: dict[str, str] | None = None) -> str:
    """`file:line:col: error: message`, then the source line and a caret under the spot."""
    pos = diagnostic.pos
    head = f"{pos}: " if pos is not None and pos.line > 0 else ""
    lines = [f"{head}{diagnostic.severity}: {diagnostic.message}"]
    text = (sources or {}).get(pos.uri) if pos is not None else None
    if text is not None and pos is not None and pos.line > 0:
        source_lines = _lines(text)
        if pos.line <= len(source_lines):
            # control characters from the file would drive the terminal: show them as `?`
            src = _PRINTABLE.sub("?", source_lines[pos.line - 1].expandtabs(1))
            if len(src) > 200:  # a 10 MB one-liner must not flood the terminal
                start = max(0, pos.column - 80)
                src, col = src[start:start + 160], pos.column - start
            else:
                col = pos.column
            width = 1
            if pos.end_line == pos.line and pos.end_column > pos.column:
                width = min(pos.end_column - pos.column, max(1, len(src) - col + 1))
            lines.append(f"    {src}")
            lines.append("    " + " " * max(col - 1, 0) + "^" * max(width, 1))
    if diagnostic.hint:
        lines.append(f"  hint: {diagnostic.hint}")
    for note, rpos in diagnostic.related:
        lines.append(f"  note: {rpos}: {note}")
    return "\n".join(lines)
