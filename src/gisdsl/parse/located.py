"""Errors located in a source: the one-error `GisError` of reading, and line:column of an index."""

from __future__ import annotations

from gisdsl.diagnostics import Diagnostic, GisError, SourcePosition


def with_sources(exc: GisError, uri: str, text: str) -> GisError:
    sources = dict(getattr(exc, "sources", None) or {})
    sources.setdefault(uri, text)
    exc.sources = sources
    return exc


def error(uri: str, text: str, code: str, message: str, pos: SourcePosition | None = None,
          hint: str | None = None) -> GisError:
    """One error; without a position it is about the file as a whole (line 0: no caret)."""
    exc = GisError([Diagnostic("error", code, message, pos or SourcePosition(uri, 0, 0), hint)])
    return with_sources(exc, uri, text)


def line_col(text: str, index: int) -> tuple[int, int]:
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1
