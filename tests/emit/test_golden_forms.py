"""Every example and parse fixture compiles, in every form (reference, partial joins, time
scale and both), to exactly the committed golden PDDL: a redesign of parse, check or emit
that changes one byte fails here. `GISDSL_REGOLD=1` rewrites the golden files."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import golden_support as golden  # noqa: E402

SOURCES = golden.compiled_sources()


def test_every_example_and_good_fixture_has_golden_forms():
    names = {golden.golden_name(p) for p in SOURCES}
    assert {"examples__product_a", "examples__custom_grippers", "examples__grippers_extended",
            "tests__parse__fixtures__good__small_site"} <= names
    stored = {f.name.split(".")[0] for f in golden.FORMS_DIR.glob("*.pddl")}
    assert stored == names, "a source without golden files, or golden files without a source"


@pytest.mark.parametrize("path", SOURCES, ids=golden.golden_name)
def test_a_site_compiles_to_the_golden_bytes_in_every_form(path):
    for name, text in golden.forms_of(path).items():
        stored = golden.FORMS_DIR / name
        if golden.regold():
            stored.write_text(text)
        assert stored.is_file(), f"{name} has no golden file (GISDSL_REGOLD=1 writes it)"
        assert text == stored.read_text(), f"{name} differs from its golden file"
