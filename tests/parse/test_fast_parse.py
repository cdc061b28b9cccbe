"""The fast reading (`parse.fast`) builds the tree lark builds, node for node, every token and
every place included, and gives up exactly where lark raises; so `parse_text` gives the same
model (positions included) and the same diagnostics with it as with lark's parse alone."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path
from unittest import mock

import attrs
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from lark.exceptions import UnexpectedInput

from gisdsl.diagnostics import GisError, render
from gisdsl.parse import parse_text, parser
from gisdsl.parse.fast import GaveUp, fast_tree

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "tests" / "format"))

from gis_text import KEYWORDS, site_tokens, site_texts  # noqa: E402
from long_sites import block_site, limit_site  # noqa: E402

PLACES = ("empty", "line", "column", "start_pos", "end_line", "end_column", "end_pos",
          "container_line", "container_column", "container_start_pos", "container_end_line",
          "container_end_column", "container_end_pos")
TOKEN_FIELDS = ("type", "value", "start_pos", "line", "column", "end_line", "end_column",
                "end_pos")
EXAMPLES = sorted(ROOT.glob("examples/**/*.gis")) + sorted(ROOT.glob("tests/**/*.gis"))
PROPERTY = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _nodes(tree) -> list[tuple]:
    """Every node with its place, and every token with its fields, in order."""
    out = []
    for t in tree.iter_subtrees_topdown():
        out.append((t.data, *(getattr(t.meta, k, None) for k in PLACES)))
        out += [(type(c).__name__, *(getattr(c, k, None) for k in TOKEN_FIELDS))
                if c is not None else None for c in t.children]
    return out


def _larks(text: str):
    try:
        return parser().parse(text)
    except UnexpectedInput:
        return None


def _fast(text: str):
    try:
        return fast_tree(text)
    except GaveUp:
        return None


def assert_reads_as_lark_does(text: str) -> None:
    theirs, ours = _larks(text), _fast(text)
    if theirs is None:
        assert ours is None, "the fast reading took a text lark refuses"
    else:
        assert ours is not None, "the fast reading gave up on a text lark reads"
        assert ours == theirs
        assert _nodes(ours) == _nodes(theirs)


@contextmanager
def larks_parse_only():
    """`parse_text` as it was before the fast reading: lark's parse, always."""
    with mock.patch("gisdsl.parse.source.fast_tree", side_effect=GaveUp("off")):
        yield


def _outcome(text: str):
    """The model with every field (positions too), or the diagnostics as shown."""
    try:
        return attrs.asdict(parse_text(text, "site.gis"))
    except GisError as exc:
        return [render(d, exc.sources) for d in exc.diagnostics]


def assert_same_outcome(text: str) -> None:
    ours = _outcome(text)
    with larks_parse_only():
        assert ours == _outcome(text)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_example_reads_as_lark_reads_it(path):
    assert_reads_as_lark_does(path.read_text())


def test_long_sites_read_as_lark_reads_them():
    for text in (limit_site(300), block_site(300)):
        assert _fast(text) is not None
        assert_reads_as_lark_does(text)


@PROPERTY
@given(site_texts())
def test_a_random_valid_site_gives_the_tree_and_the_model_lark_gives(text):
    assert _larks(text) is not None  # the generator's promise
    assert_reads_as_lark_does(text)
    assert_same_outcome(text)


# words that are keywords in one place and names in another: the contextual lexer's trap
_TRAPS = sorted(KEYWORDS | {"not", "or", "noise", "fail"})


@st.composite
def keyword_named_sites(draw) -> str:
    """A valid site's tokens with some names spelt as keywords, some tokens dropped or
    doubled: lark reads some of these and refuses others."""
    tokens = draw(site_tokens())
    for _ in range(draw(st.integers(1, 5))):
        k = draw(st.integers(0, len(tokens) - 1))
        edit = draw(st.sampled_from(["keyword", "keyword", "drop", "double", "swap"]))
        if edit == "keyword" and tokens[k][:1].isalpha():
            tokens[k] = draw(st.sampled_from(_TRAPS))
        elif edit == "drop":
            del tokens[k]
        elif edit == "double":
            tokens.insert(k, tokens[k])
        elif edit == "swap" and k + 1 < len(tokens):
            tokens[k], tokens[k + 1] = tokens[k + 1], tokens[k]
    sep = draw(st.sampled_from([" ", "\n", " \n  ", "\t"]))
    return sep.join(tokens) + "\n"


@PROPERTY
@given(keyword_named_sites())
def test_names_spelt_as_keywords_read_or_fail_as_in_lark(text):
    assert_reads_as_lark_does(text)
    assert_same_outcome(text)


_PIECES = ["{", "}", ",", ".", "..", "[", "]", "1", "2.5", '"t"', '"open', "#c\n", "\n", " ",
           "at", "with", "by", "after", "or", "not", "robot", "item", "room", "process",
           "does", "s1", "a", "A", "-1", "é", "\r", "\f", "\x0b", "..."]


@PROPERTY
@given(st.lists(st.sampled_from(_PIECES), max_size=50).map(
    lambda parts: "scenario s\nprocess { a { " + " ".join(parts)))
def test_broken_text_gives_up_where_lark_raises_and_says_the_same(text):
    assert_reads_as_lark_does(text)
    assert_same_outcome(text)


def test_a_syntax_error_is_worded_from_larks_parse():
    text = "scenario s\nprocess { a { s1 connect at work\n}\n"
    assert _fast(text) is None
    with pytest.raises(GisError) as caught:
        parse_text(text, "site.gis")
    assert caught.value.diagnostics[0].message.startswith("missing `}` to close")


def test_a_terminal_the_fast_reading_does_not_cut_is_refused_when_its_tables_are_made():
    """A new kind of token in gis.lark (here one that takes some names) must be taught to
    the fast reading before it reads anything."""
    from lark import Lark

    from gisdsl.parse.fast import _check_terminals

    with pytest.raises(ValueError, match="does not cut the terminal POSE"):
        _check_terminals(Lark('start: NAME POSE\nNAME: /[a-z_]+/\nPOSE: /pose[0-9]+/\n',
                              parser="lalr"), {})


def test_an_item_blocks_steps_are_built_with_every_field_of_a_process_step():
    """`item_block` builds each item's copy of a step field by field (faster than
    `attrs.evolve` at the step limit): a field added to ProcessStep must be passed there
    too, or every parsed step would silently get its default."""
    import ast
    import inspect
    import textwrap

    import attrs

    from gisdsl.model import ProcessStep
    from gisdsl.parse.process import ProcessRules

    tree = ast.parse(textwrap.dedent(inspect.getsource(ProcessRules.item_block)))
    (call,) = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
               and getattr(n.func, "id", None) == "ProcessStep"]
    assert {k.arg for k in call.keywords} == {f.name for f in attrs.fields(ProcessStep)}
