"""What the rules below a statement build: plain records of what was written, read into
the model (and reported on) only where a statement uses them (see `build`)."""

from __future__ import annotations

import attrs
from lark import Token

from gisdsl.diagnostics import SourcePosition
from gisdsl.parse.limits import shown


@attrs.frozen
class Range:
    """`base[lo..hi]` as written, not yet expanded."""

    base: Token
    lo: Token
    hi: Token
    pos: SourcePosition

    @property
    def written(self) -> str:
        return f"{self.base}[{shown(str(self.lo))}..{shown(str(self.hi))}]"


@attrs.frozen
class Names:
    """A `names` list: names and ranges, not yet expanded."""

    entries: tuple[Token | Range, ...]


@attrs.frozen
class Ref:
    """A pose reference (`bench.itempose1`) or a step reference (`base.step1`)."""

    name: Token | Range
    suffix: Token | None
    pos: SourcePosition


@attrs.frozen
class Clause:
    """One clause as written (`hands 2`, `stored a, b`, `at p1, p2`), its value unread."""

    word: str
    value: object
    pos: SourcePosition


@attrs.frozen
class StepLine:
    """A step line of a process block, its clauses unread."""

    step: Token
    action: Token
    clauses: tuple[Clause, ...]


@attrs.frozen
class Duration:
    entry: tuple[str, float, SourcePosition]
