"""What the formatter tests share: a model with its source positions taken out, and the
comments of a text, so that "the same site, the same comments" can be asserted."""

from __future__ import annotations

from pathlib import Path

import attrs

from gisdsl.diagnostics import SourcePosition
from gisdsl.parse import parse_text

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.gis"))
FIXTURES = sorted((ROOT / "tests" / "parse" / "fixtures").glob("*/*.gis"))


def without_positions(value):
    """A model as plain data, every SourcePosition (and the file's uri) left out."""
    if isinstance(value, SourcePosition):
        return None
    if attrs.has(type(value)):
        return {f.name: without_positions(getattr(value, f.name))
                for f in attrs.fields(type(value)) if f.name != "uri"}
    if isinstance(value, (tuple, list)):
        return tuple(without_positions(v) for v in value)
    return value


def site_model(text: str):
    return without_positions(parse_text(text, "site.gis"))


def comments(text: str) -> list[str]:
    """The comments of a text, in order, as the lexer sees them (a `#` in a title is none)."""
    from gisdsl.format import _parser

    lark, sink = _parser()
    sink.sink = []
    lark.parse(text.lstrip("\ufeff"))
    return [str(c).rstrip() for c in sorted(sink.sink, key=lambda t: t.start_pos)]


def parses(text: str) -> bool:
    try:
        parse_text(text)
    except Exception:
        return False
    return True


