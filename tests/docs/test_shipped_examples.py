"""The files the docs' examples run are shipped, and say what the docs say they are."""

from __future__ import annotations

import difflib
import re

from console_examples import ROOT, fenced_blocks


def _code(text: str) -> list[str]:
    """The lines of a .gis text without comments and blank lines."""
    lines = (re.sub(r"#.*", "", line).rstrip() for line in text.splitlines())
    return [line for line in lines if line.strip()]


def _block_after(doc: str, heading: str) -> str:
    text = (ROOT / doc).read_text()
    lines = text.splitlines()
    at = lines.index(heading)
    start, end = next((s, e) for _, s, e in fenced_blocks(text) if s > at)
    return "\n".join(lines[start + 1:end])


def test_the_language_pages_whole_file_is_shipped_as_examples_language_grippers():
    shown = _code(_block_after("docs/language.md", "## A whole file"))
    shipped = _code((ROOT / "examples" / "language" / "grippers.gis").read_text())
    assert shown == shipped, "\n".join(difflib.unified_diff(shown, shipped, lineterm=""))


def test_the_broken_example_is_the_readmes_product_a_with_one_misspelt_bench():
    readme = _code(_block_after("README.md", "## A five-minute tour"))
    broken = _code((ROOT / "examples" / "errors" / "broken.gis").read_text())
    product_a = _code((ROOT / "examples" / "product_a.gis").read_text())
    assert readme == product_a
    changed = [(a, b) for a, b in zip(product_a, broken) if a != b]
    assert len(broken) == len(product_a) and changed == [
        ('scenario product_a "Product A: three items, four steps"',
         'scenario product_a_broken "Product A with a misspelt bench"'),
        ("item item[1..3] stored pallet1", "item item[1..3] stored palet1")]
