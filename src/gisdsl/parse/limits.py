"""The ranges of the numbers of a `.gis` file and the totals of a site, checked on the
syntax tree before any range is expanded (a hostile `x[1..100000000]` never becomes a
hundred million names)."""

from __future__ import annotations

from typing import Callable

from lark import Token, Tree

from gisdsl.diagnostics import Collector, SourcePosition

# A range or a count above this is a typo (or a hostile file), not a site: `x[1..100000000]`
# would otherwise expand to a hundred million names before any check could say so.
MAX_NAMES = 10_000

# A name of a site makes PDDL names (`NAME_thingpose10000`: 15 characters more) and, for the
# scenario, the folder `build/NAME/`; 100 characters keeps every one within the 255 bytes of
# a file name (NAME_MAX) and of an FF-based planner's name buffer (LPG-td). `check` says so
# (`long-name`); docs/language.md (Limits).
MAX_NAME_LENGTH = 100

# Reading (pure Python) takes about 2 s of CPU a MB; a site of thousands of steps is a few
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
                  "and `after`, counted for each thing, agent and step, and in `noise` and "
                  "`fail` lines)",
}

# The numbers of the grammar, each checked on its digits (never through a float): a range
# bound is part of a name (`part20240001`), a duration is written into the PDDL with at most
# six decimals (a 1e-7 would become 0), and nothing of a site lasts longer than 1e6.
MAX_BOUND = 999_999_999
MAX_DURATION = 1_000_000
MAX_DECIMALS = 6
DURATION_RULE = (f"a duration is more than 0 and at most {MAX_DURATION:,}, with at most "
                 f"{MAX_DECIMALS} digits after the point")


def bounded(digits: str, high: int) -> int | None:
    """The whole number written as `digits` when it is at most `high`, else None; exact, and
    never converting a 400-digit string (Python refuses ints of more than 4,300 digits)."""
    digits = digits.lstrip("0") or "0"
    if len(digits) > len(str(high)):
        return None
    value = int(digits)
    return value if value <= high else None


def quiet_whole(token: Token, high: int = MAX_NAMES) -> int | None:
    """A whole number as the builder reads it, without reporting (the builder does)."""
    digits, _, decimals = str(token).partition(".")
    return None if decimals.strip("0") else bounded(digits, high)


def range_size(node: Tree) -> int:
    """How many names a range expands to; 0 for a bad one (the builder reports it)."""
    _, lo_tok, _, hi_tok = node.children
    lo, hi = quiet_whole(lo_tok, MAX_BOUND), quiet_whole(hi_tok, MAX_BOUND)
    if lo is None or hi is None or lo > hi or hi - lo + 1 > MAX_NAMES:
        return 0
    return hi - lo + 1


def fill(what: str, number: str | None) -> str:
    """`the duration {n} of `screw`` with the number as written (or without it)."""
    if number is None:
        return what.replace(" {n}", "").replace("{n}", "")
    return what.replace("{n}", f"`{shown(number)}`")


def shown(text: str) -> str:
    """A number or name as written; only one longer than a line is cut in the middle."""
    if len(text) <= 120:
        return text
    return f"{text[:24]}...{text[-24:]} ({len(text):,} characters)"


# ---- the totals ------------------------------------------------------------------------------

def _size(names: Tree | None) -> int:
    return sum(1 if isinstance(c, Token) else range_size(c) for c in names.children) \
        if names is not None else 0


def _clause(tree: Tree, data: str) -> Tree | None:
    return next((c for c in tree.children[2:] if c.data == data), None)


class _Totals:
    """What the site declares, counted line by line; the first line that takes a total over
    its limit (LIMITS) is an error."""

    def __init__(self, problems: Collector, pos: Callable[[object], SourcePosition]):
        self.problems = problems
        self.pos = pos
        self.counted = dict.fromkeys(LIMITS, 0)
        self.crossed: set[str] = set()

    def add(self, total: str, n: int, node, what: str) -> None:
        before = self.counted[total]
        self.counted[total] += n
        if self.counted[total] > LIMITS[total] and total not in self.crossed:
            self.crossed.add(total)
            self.problems.error(
                "too-large", f"the site has more than {LIMITS[total]:,} "
                f"{_TOTAL_WORDS[total]}: {what} {n:,}, after {before:,} before it",
                self.pos(node), hint="a range written too wide (`part[1..100000]`), or a "
                "site to split; docs/language.md (Limits) has every limit")

    def agent_line(self, st: Tree) -> None:
        names = st.children[1]
        n = _size(names)
        self.add("agents", n, names, "this line adds")
        hands_clause = _clause(st, "hands_clause")
        hands = (quiet_whole(hands_clause.children[0]) if hands_clause is not None else 1) or 0
        self.add("poses", n * hands, hands_clause.children[0] if hands_clause else names,
                 "the hands of this line add")
        listed = 0
        for data in ("starts_clause", "reaches_clause", "does_clause"):
            clause = _clause(st, data)
            listed += _size(clause.children[-1]) if clause is not None else 0
        self.add("references", n * listed, names, "this line adds")

    def room_block(self, st: Tree) -> None:
        for bench in st.children[1:]:
            named = bench.children[1]  # a name, or a range of benches
            benches = 1 if isinstance(named, Token) else range_size(named)
            for count in bench.children[2:]:
                self.add("poses", benches * (quiet_whole(count.children[1]) or 0),
                         count.children[1], "this count adds")

    def thing_line(self, st: Tree) -> None:
        names = st.children[1]
        n = _size(names)
        self.add("things", n, names, "this line adds")
        listed = sum(_size(c.children[0]) for c in st.children[2:]
                     if c.data in ("for_clause", "stored_clause"))
        self.add("references", n * listed, names, "this line adds")

    def process_block(self, st: Tree) -> None:
        for block in st.children:
            n = _size(block.children[0])
            for step in block.children[1:]:
                refs = 0
                for c in step.children[2:]:
                    if c.data == "with_clause":
                        refs += _size(c.children[0])
                    elif c.data == "step_by_clause":  # its roles, each a names list
                        refs += sum(_size(role) for role in c.children)
                    else:  # at (pose_ref) and after (step_ref): a name or a range first
                        refs += sum(_size(Tree("names", [r.children[0]])) for r in c.children)
                self.add("steps", n, step.children[0], "this step line adds one per item,")
                self.add("references", n * refs, step.children[0],
                         "this step line adds, for each item,")

    def execution_block(self, st: Tree) -> None:
        for line in st.children:
            names = line.children[0] if line.data == "noise_line" else (
                line.children[1].children[0] if line.children[1] is not None else None)
            self.add("references", _size(names), names or line, "this line adds")


def check_totals(statements: list[Tree], problems: Collector,
                 pos: Callable[[object], SourcePosition]) -> None:
    """Count what the site declares, on the tree, before any range is expanded; the first
    line that takes a total over its limit is an error, raised at once."""
    totals = _Totals(problems, pos)
    for st in statements:
        count = getattr(totals, st.data, None)
        if count is not None:
            count(st)
    problems.raise_if_errors()
