"""What the rules below a statement build: plain records of what was written, read into
the model (and reported on) only where a statement uses them (see `build`). Named tuples
that keep lark's `meta`, not a position: most records are never reported on, and a site of
thousands of steps makes hundreds of thousands of them."""

from __future__ import annotations

from typing import Any, NamedTuple

from lark import Token

from gisdsl.parse.limits import shown


class Range(NamedTuple):
    """`base[lo..hi]` as written, not yet expanded."""

    base: Token
    lo: Token
    hi: Token
    meta: Any

    @property
    def written(self) -> str:
        return f"{self.base}[{shown(str(self.lo))}..{shown(str(self.hi))}]"


class Names(NamedTuple):
    """A `names` list: names and ranges, not yet expanded."""

    entries: tuple


class Ref(NamedTuple):
    """A pose reference (`bench.itempose1`) or a step reference (`base.step1`)."""

    name: Any  # Token | Range
    suffix: Token | None
    meta: Any


class Clause(NamedTuple):
    """One clause as written (`hands 2`, `stored a, b`, `at p1, p2`), its value unread."""

    word: str
    value: Any
    meta: Any


class StepLine(NamedTuple):
    """A step line of a process block, its clauses unread."""

    step: Token
    action: Token
    clauses: tuple


class StepSpec(NamedTuple):
    """A step line read: the step as for any item (a `ProcessStep` whose item, parents and
    item reference `item_block` fills in), and its `after` references."""

    step: Any  # ProcessStep
    after: list


class Duration(NamedTuple):
    entry: tuple  # (name, seconds, SourcePosition)
