"""`gisdsl check` (plain, `--strict`, `--json`) says exactly the committed golden text, with
the same exit code, of every fixture and example: the messages, hints, positions and codes
of parse and check survive a redesign. `GISDSL_REGOLD=1` rewrites the golden files."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import golden_support as golden  # noqa: E402

SOURCES = golden.checked_sources()


def test_every_fixture_and_example_has_a_golden_check_output():
    stored = {f.stem for f in golden.CHECK_DIR.glob("*.txt")}
    assert stored == {golden.golden_name(p) for p in SOURCES}


@pytest.mark.parametrize("path", SOURCES, ids=golden.golden_name)
def test_gisdsl_check_says_the_golden_text_with_the_golden_exit_code(path):
    text = golden.check_output(path)
    stored = golden.CHECK_DIR / f"{golden.golden_name(path)}.txt"
    if golden.regold():
        stored.write_text(text)
    assert stored.is_file(), f"{stored.name} is missing (GISDSL_REGOLD=1 writes it)"
    assert text == stored.read_text()


def test_every_small_mutation_of_the_good_fixtures_says_the_golden_diagnostics():
    """Each line of the good fixtures dropped, doubled, misspelt, with wrong numbers or
    reversed ranges: the same codes, positions, messages and hints as committed."""
    import json

    outcomes = golden.mutation_outcomes()
    if golden.regold():
        golden.write_mutations()
    stored = json.loads(golden.MUTATIONS_FILE.read_text())
    assert outcomes.keys() == stored.keys()
    differ = [label for label in outcomes if outcomes[label] != stored[label]]
    assert not differ, f"{len(differ)} variants differ, e.g. {differ[:5]}"
