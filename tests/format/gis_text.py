"""Random `.gis` texts that parse, laid out at random: tokens drawn from the grammar, joined by
random spaces, line breaks, blank lines and comments (on their own lines and at line ends).

Only what `gisdsl.parse` itself refuses is avoided (empty ranges, a clause twice, fractions
where whole numbers go, a second `travel` or `execution` block, a distribution other than
`lognormal` and `normal`); what `gisdsl.check` refuses (unknown
names, cycles) is fine: the formatter works at the level of the grammar.
"""

from __future__ import annotations

from hypothesis import strategies as st

KEYWORDS = {
    "scenario", "robot", "human", "hands", "starts", "room", "itemsbench", "toolbench",
    "workbench", "agentposes", "itemposes", "toolposes", "item", "tool", "for", "stored", "at",
    "fixed", "durations", "travel", "within", "rooms", "between", "action", "from", "duration",
    "process", "with", "by", "after", "execution", "noise", "fail", "lognormal", "normal",
}
TIGHT = {",", ".", "[", "]", ".."}

_FIRST = "abcdefghijklmnopqrstuvwxyz_"
names = st.builds(lambda a, b: a + b, st.sampled_from(_FIRST),
                  st.text(_FIRST + "0123456789", max_size=7)).filter(lambda n: n not in KEYWORDS)
whole = st.integers(0, 40).map(str)
number = st.one_of(whole, st.tuples(st.integers(0, 99), st.integers(0, 99))
                   .map(lambda p: f"{p[0]}.{p[1]}"))
comment_text = st.text(st.characters(min_codepoint=32, max_codepoint=0x2FF,
                                     blacklist_categories=("Cc", "Cs")), max_size=20)


@st.composite
def name_or_range(draw) -> list[str]:
    base = draw(names)
    if draw(st.integers(0, 3)):
        return [base]
    lo = draw(st.integers(0, 9))
    return [base, "[", str(lo), "..", str(lo + draw(st.integers(0, 4))), "]"]


@st.composite
def name_list(draw, max_size: int = 3) -> list[str]:
    out: list[str] = []
    for k in range(draw(st.integers(1, max_size))):
        out += ([","] if k else []) + draw(name_or_range())
    return out


@st.composite
def pose_ref(draw, single: bool = False) -> list[str]:
    out = [draw(names)] if single else draw(name_or_range())
    if draw(st.booleans()):
        kind = draw(st.sampled_from(["agentpose", "itempose", "toolpose"]))
        out += [".", f"{kind}{draw(st.integers(1, 9))}"]
    return out


@st.composite
def clauses(draw, options: dict) -> list[str]:
    """Some of the clauses, each at most once, in any order."""
    chosen = draw(st.lists(st.sampled_from(sorted(options)), unique=True))
    out: list[str] = []
    for key in chosen:
        out += draw(options[key])
    return out


def _seq(*parts) -> st.SearchStrategy[list[str]]:
    """A strategy for a fixed sequence: a string is a token, a strategy gives tokens."""
    def build(drawn):
        out: list[str] = []
        for p in drawn:
            out += [p] if isinstance(p, str) else p
        return out
    return st.tuples(*[st.just(p) if isinstance(p, str) else p for p in parts]).map(build)


def _comma_list(element) -> st.SearchStrategy[list[str]]:
    return st.lists(element, min_size=1, max_size=3).map(
        lambda xs: [t for k, x in enumerate(xs) for t in ([","] if k else []) + x])


agent_line = _seq(st.sampled_from(["robot", "human"]), name_list(), clauses({
    "hands": _seq("hands", whole), "starts": _seq("starts", name_list())}))
bench = _seq(st.sampled_from(["itemsbench", "toolbench", "workbench"]), names, "{",
             clauses({k: _seq(k, whole) for k in ("agentposes", "itemposes", "toolposes")}), "}")
room_block = _seq("room", names, "{", st.lists(bench, max_size=4)
                  .map(lambda xs: [t for x in xs for t in x]), "}")
thing_line = _seq(st.sampled_from(["item", "tool"]), name_list(), clauses({
    "for": _seq("for", name_list()), "stored": _seq("stored", name_list()),
    "at": _seq("at", pose_ref(single=True)), "fixed": st.just(["fixed"])}))
durations_block = _seq("durations", "{", st.lists(_seq(names, number), max_size=6)
                       .map(lambda xs: [t for x in xs for t in x]), "}")
travel_block = st.permutations([["within", "room"], ["between", "rooms"]]).flatmap(
    lambda order: _seq("travel", "{", *order[0], number, *order[1], number, "}"))
action_line = _seq("action", names, "from", st.sampled_from(["manipulate", "collaborate"]),
                   st.one_of(st.just([]), _seq("duration", number)))

noise_line = _seq("noise", name_list(), st.sampled_from(["lognormal", "normal"]), number)
fail_line = _seq("fail", names, st.one_of(st.just([]), _seq("by", name_list())), number)
execution_block = _seq("execution", "{", st.lists(st.one_of(noise_line, fail_line), max_size=6)
                       .map(lambda xs: [t for x in xs for t in x]), "}")


@st.composite
def step_ref(draw) -> list[str]:
    base = draw(name_or_range())
    if len(base) > 1 or draw(st.booleans()):
        return base + [".", draw(names)]
    return base


step = _seq(names, names, clauses({
    "at": _seq("at", _comma_list(pose_ref())), "with": _seq("with", name_list(2)),
    "by": _seq("by", name_list(2)), "after": _seq("after", _comma_list(step_ref()))}))
item_block = _seq(name_list(2), "{", st.lists(step, max_size=4)
                  .map(lambda xs: [t for x in xs for t in x]), "}")
process_block = _seq("process", "{", st.lists(item_block, max_size=3)
                     .map(lambda xs: [t for x in xs for t in x]), "}")

title = st.text(st.sampled_from('abc XYZ-:é\\"'), max_size=12).map(
    lambda s: '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"')


@st.composite
def site_tokens(draw, execution: bool | None = None) -> list[str]:
    """`execution`: True, always an execution block (beside agent lines); None: maybe."""
    out = ["scenario", draw(names)] + ([draw(title)] if draw(st.booleans()) else [])
    kinds = [agent_line, room_block, thing_line, durations_block, action_line, process_block]
    if execution:
        kinds = [agent_line]
    statements = draw(st.lists(st.sampled_from(kinds), max_size=7))
    at = draw(st.integers(0, len(statements)))
    if draw(st.booleans()) and not execution:
        statements.insert(at, travel_block)
    if execution or draw(st.booleans()):
        statements.insert(draw(st.integers(0, len(statements))), execution_block)
    for s in statements:
        out += draw(s)
    return out


@st.composite
def separator(draw, before: str, after: str) -> str:
    """What stands between two tokens: mostly a space, sometimes a line break, a blank line,
    a comment at the end of the line or one on its own line; nothing where it may be tight."""
    if (after in TIGHT or before in {".", "[", ".."}) and draw(st.booleans()):
        return ""
    kind = draw(st.sampled_from(["space"] * 6 + ["spaces", "newline", "blank", "end-comment",
                                                 "own-comment", "tab"]))
    if kind == "space":
        return " "
    if kind == "spaces":
        return " " * draw(st.integers(2, 9))
    if kind == "newline":
        return "\n" + " " * draw(st.integers(0, 10))
    if kind == "blank":
        return "\n" * draw(st.integers(2, 4)) + "  "
    if kind == "tab":
        return "\t"
    text = "#" + draw(comment_text)
    if kind == "end-comment":
        return " " * draw(st.integers(0, 5)) + text + "\n"
    return "\n" + " " * draw(st.integers(0, 6)) + text + "\n" * draw(st.integers(1, 2))


@st.composite
def site_texts(draw, execution: bool | None = None) -> str:
    """A site as a text: the tokens of a site with random layout, comments before and after."""
    tokens = draw(site_tokens(execution))
    text = ""
    if draw(st.booleans()):
        text += "# " + draw(comment_text) + "\n" * draw(st.integers(1, 3))
    for k, tok in enumerate(tokens):
        if k:
            text += draw(separator(tokens[k - 1], tok))
        text += tok
    if draw(st.booleans()):
        text += draw(separator(tokens[-1], "")) + "# the end"
    return text + draw(st.sampled_from(["", "\n", "\n\n", "  \n"]))
