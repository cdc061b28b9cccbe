"""The outline shows the execution block, one child per line, inside the block's range."""

from __future__ import annotations

from gisdsl.lsp.convert import Positions
from gisdsl.lsp.symbols import document_symbols
from gisdsl.parse import parse_text

SITE = """scenario s
robot robot1
human human1
execution {
    noise human lognormal 0.3
    fail screw by human1 0.2
    fail grasp 0.05
}
"""


def test_the_outline_shows_the_execution_block_with_its_noise_and_fail_lines():
    symbols = document_symbols(parse_text(SITE), Positions(SITE))
    block = symbols[-1]
    assert block.name == "execution"
    assert block.detail == "1 noise, 2 fail"
    assert [(c.name, c.detail) for c in block.children] == [
        ("human", "noise lognormal 0.3"), ("screw", "fail by human1 0.2"),
        ("grasp", "fail 0.05")]
    assert (block.range.start.line, block.range.end.line) == (3, 7)
    for child in block.children:
        assert block.range.start.line <= child.range.start.line <= block.range.end.line


def test_a_site_without_an_execution_block_has_no_execution_symbol():
    text = "scenario s\nrobot robot1\n"
    symbols = document_symbols(parse_text(text), Positions(text))
    assert [s.name for s in symbols] == ["robot1"]
