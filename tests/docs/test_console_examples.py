"""Every console example of README.md and docs/*.md comes from running it (see
`console_examples` for the rules). `GISDSL_UPDATE_DOCS=1 .venv/bin/python -m pytest
tests/docs` rewrites the expected outputs from real runs; add `-m slow` (or `-m ''`) for the
blocks marked slow."""

from __future__ import annotations

import difflib
import os
from concurrent.futures import ThreadPoolExecutor

import pytest

from console_examples import (ROOT, console_blocks, documents, fenced_blocks, matches,
                              normalised, rewrite, run, scratch_folder, segments)

BLOCKS = [block for path in documents() for block in console_blocks(path)]
UPDATE = bool(os.environ.get("GISDSL_UPDATE_DOCS"))


def _param(block):
    marks = [pytest.mark.slow, pytest.mark.timeout(3600)] if block.slow else []
    return pytest.param(block, id=block.name, marks=marks)


def _run_block(block, folder) -> list[list[str]]:
    folder = scratch_folder(folder)
    return [run(c, folder, timeout=3000 if block.slow else 120).splitlines()
            for c in block.commands]


@pytest.fixture(scope="session")
def outputs(request, tmp_path_factory):
    """The real outputs of every selected block, run two at a time (each command is one
    process, mostly waiting on one core): the doc test takes half as long on two cores."""
    chosen = [item.callspec.params["block"] for item in request.session.items
              if getattr(item, "callspec", None) and "block" in item.callspec.params]
    with ThreadPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as pool:
        futures = {b.name: pool.submit(_run_block, b, tmp_path_factory.mktemp("site"))
                   for b in chosen}
    return {name: future.result() for name, future in futures.items()}


@pytest.mark.parametrize("block", [_param(b) for b in BLOCKS])
def test_a_console_example_prints_what_the_docs_show(block, outputs):
    failures = []
    for command, output in zip(block.commands, outputs[block.name]):
        if not matches(command.expected, output):
            diff = difflib.unified_diff(normalised(command.expected), normalised(output),
                                        "the docs (normalised)", "a real run (normalised)",
                                        lineterm="")
            failures.append(f"$ {command.text}\n" + "\n".join(diff)
                            + "\n--- the real output:\n" + "\n".join(output))
    if UPDATE:
        if failures:
            rewrite(block, outputs[block.name])
        return
    assert not failures, (f"{block.name}: the output differs (rerun with GISDSL_UPDATE_DOCS=1 "
                          f"to take the real one)\n\n" + "\n\n".join(failures))


def test_every_console_example_of_the_docs_is_a_console_block():
    """A bare block that starts with `$ ` would escape the test: it must say ```console (or
    name another language, for a synopsis that is not meant to run)."""
    loose = []
    for path in documents():
        lines = path.read_text().splitlines()
        for language, start, end in fenced_blocks(path.read_text()):
            body = [line for line in lines[start + 1:end] if line.strip()]
            if not language and body and body[0].startswith("$ "):
                loose.append(f"{path.relative_to(ROOT)}:{start + 1}")
    assert not loose


def test_the_docs_have_console_examples_and_each_runs_a_command():
    assert {b.path.name for b in BLOCKS} >= {"README.md", "situations.md", "plugins.md"}
    assert all(b.commands for b in BLOCKS)


# ---- the rules of the comparison itself -----------------------------------------------------

def test_an_ellipsis_line_stands_for_any_number_of_lines_and_nothing_else():
    shown = ["first", "...", "middle", "...", "last"]
    assert matches(shown, ["first", "middle", "last"])
    assert matches(shown, ["first", "a", "b", "middle", "c", "last"])
    assert not matches(shown, ["first", "a", "last"])
    assert not matches(shown, ["first", "middle", "last", "more"])
    assert not matches(["first", "second"], ["first", "second", "third"])
    assert matches(["...", "last"], ["a", "b", "last"]) and not matches(["...", "last"], ["a"])


def test_times_ids_and_table_widths_do_not_count_as_differences():
    assert matches(["counted in 0.061 s (loaded in 2 min)", "campaign 5f1a2c05cc0b4301"],
                   ["counted in 12.5 s (loaded in 3 min)", "campaign 0123456789abcdef"])
    assert matches(["│ kairos │ 0.9 s │", "┡━━━━╇━━━┩"], ["│ kairos │ 10.25 s │", "┡━━━━━━╇━━━━━┩"])
    assert not matches(["25 steps, 43 edges"], ["25 steps, 44 edges"])


def test_a_table_row_that_wraps_elsewhere_is_the_same_row():
    narrow = ["│ kairos │ yes │ .venv/bin/k │", "│        │     │ airos       │"]
    wide = ["│ kairos │ yes │ .venv/bin/kairos │"]
    assert normalised(narrow) == normalised(wide) == ["│kairos│yes│.venv/bin/kairos│"]
    assert not matches(narrow, ["│ kairos │ no │ .venv/bin/kairos │"])


def test_the_update_keeps_the_elisions_of_a_block():
    from console_examples import updated

    old = ["head 1", "...", "kept middle", "...", "tail 1"]
    new = ["head 2", "x", "kept middle", "y", "z", "tail 2"]
    assert updated(old, new) == ["head 2", "...", "kept middle", "...", "tail 2"]
    assert updated(["a", "...", "z"], ["only"]) == ["only"]
    # a shown tail that is still there grows to the end instead of being lost
    assert updated(["...", "note: no pair"], ["table", "note: no pair", "counted in 1 s"]) == [
        "...", "note: no pair", "counted in 1 s"]
    assert segments(updated(old, new)) == [["head 2"], ["kept middle"], ["tail 2"]]
