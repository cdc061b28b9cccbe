"""Located diagnostics: every message about a `.gis` file says where, what and how to fix it.

Errors are collected, not raised one by one, so that a user sees every problem of a pass
at once (as miniwdl's multi-error collector does). `GisError` carries the whole list.
"""

from __future__ import annotations

import functools
import re
from typing import Iterable, Sequence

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

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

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
        return out


class GisError(Exception):
    """Raised when a pass found errors; the diagnostics list holds every one of them."""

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
            raise GisError(self.diagnostics)


def plural(n: int, word: str) -> str:
    """`1 step`, `3 steps`, `12,000 steps`: counts in messages read as English."""
    return f"{n:,} {word}" + ("s" if n != 1 else "")


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """The closest known name, for 'unknown bench `palet1`; did you mean `pallet1`?'."""
    choices = sorted(set(candidates))
    if not choices:
        return None
    best = _fuzzy.extractOne(name, choices, score_cutoff=60)
    return best[0] if best else None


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
