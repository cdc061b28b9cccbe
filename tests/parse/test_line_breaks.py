"""Line breaks: `\\n`, `\\r\\n` and a lone `\\r` end a line, for the parser, for the positions
of every diagnostic and for the line each one shows; a form feed, a vertical tab or a Unicode
line separator never does (as in the positions of the language server). Issue 22: a file
with CR endings read as one line (the bad example was "the file is empty"), and a form feed
in a comment showed the wrong source line under the right position. End to end through
`gisdsl check`."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli

ROOT = Path(__file__).resolve().parents[2]
BROKEN = ROOT / "examples" / "errors" / "broken.gis"
NOWHERE = ROOT / "tests" / "parse" / "fixtures" / "warn" / "thing_nowhere.gis"
SHOWN = "    item item[1..3] stored palet1"


def check(path: Path, *args: str) -> tuple[int, list[str]]:
    result = CliRunner().invoke(cli, ["check", str(path), *args])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.output
    return result.exit_code, result.output.splitlines()


def written(tmp_path: Path, text: str, name: str = "site.gis") -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8"))
    return path


@pytest.mark.parametrize("ending", ["\r", "\r\n"], ids=["CR", "CRLF"])
def test_the_bad_example_with_other_line_endings_is_reported_where_it_is(tmp_path, ending):
    path = written(tmp_path, BROKEN.read_text().replace("\n", ending))
    code, lines = check(path)
    assert code == 2
    assert lines[0] == f"{path}:18:24: error: unknown bench `palet1`; did you mean `pallet1`?"
    assert lines[1:3] == [SHOWN, "                           ^^^^^^"]


@pytest.mark.parametrize("ending", ["\r", "\r\n"], ids=["CR", "CRLF"])
def test_a_warning_of_a_file_with_other_line_endings_shows_its_own_line(tmp_path, ending):
    path = written(tmp_path, NOWHERE.read_text().replace("\n", ending))
    code, lines = check(path)
    assert code == 0
    at = next(k for k, line in enumerate(lines) if line.startswith(f"{path}:16:6: warning: "))
    assert lines[at + 1] == "    item spare"


SEPARATORS = {"form feed": "\f", "vertical tab": "\v", "line separator": "\u2028",
              "paragraph separator": "\u2029", "next line": "\u0085", "file separator": "\x1c"}


@pytest.mark.parametrize("separator", SEPARATORS.values(), ids=SEPARATORS.keys())
def test_a_separator_in_a_comment_breaks_no_line(tmp_path, separator):
    text = BROKEN.read_text()
    path = written(tmp_path, f"# a comment{separator}that goes on\n{text}")
    code, lines = check(path)
    assert code == 2
    assert lines[0].startswith(f"{path}:19:24: error: unknown bench `palet1`")
    assert lines[1] == SHOWN


@pytest.mark.parametrize("separator", ["\v", "\u2028"], ids=["vertical tab", "line separator"])
def test_a_separator_between_two_statements_is_an_error_on_its_own_line(tmp_path, separator):
    path = written(tmp_path, f'scenario s "t"\nrobot r1{separator}human h1\n')
    code, lines = check(path)
    assert code == 2
    assert lines[0].startswith(f"{path}:2:9: error: ")
    assert lines[1] == "    robot r1?human h1"  # shown, never printed raw into the terminal


def test_fmt_writes_a_file_with_cr_endings_with_newlines(tmp_path):
    path = written(tmp_path, NOWHERE.read_text().replace("\n", "\r"))
    result = CliRunner().invoke(cli, ["fmt", str(path)])
    assert result.exit_code == 0, result.output
    formatted = path.read_text()
    assert "\r" not in formatted and formatted.count("\n") >= 20
    assert check(path)[0] == 0
