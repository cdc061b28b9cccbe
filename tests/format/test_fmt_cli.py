"""`gisdsl fmt`: rewrites in place, --check and --diff write nothing, --json, standard input,
and a file that does not parse is left untouched with the error `gisdsl check` prints."""

from __future__ import annotations

import json
import os
import shutil
import stat

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli
from gisdsl.format import format_text

from format_support import ROOT

MESSY = "scenario   s\nrobot  r1 ,r2\n"
TIDY = "scenario s\nrobot r1, r2\n"
BROKEN = "scenario s\nrobot a,\nhuman b\n"

# Examples another branch rewrites: after merging it, the lead runs `gisdsl fmt examples/`
# and empties this set, so that from then on every example must stay formatted.
NOT_YET_FORMATTED: set[str] = set()


def run(*args, input=None):
    return CliRunner().invoke(cli, ["fmt", *map(str, args)], input=input)


@pytest.fixture
def site(tmp_path):
    path = tmp_path / "site.gis"
    path.write_text(MESSY)
    return path


def test_fmt_rewrites_a_file_in_place_and_says_so(site):
    result = run(site)
    assert result.exit_code == 0, result.output
    assert site.read_text() == TIDY
    assert f"reformatted {site}" in result.stderr


def test_fmt_keeps_the_permissions_of_the_file_and_leaves_no_temporary_file(site):
    site.chmod(0o640)
    run(site)
    assert stat.S_IMODE(site.stat().st_mode) == 0o640
    assert sorted(p.name for p in site.parent.iterdir()) == ["site.gis"]


def test_fmt_check_writes_nothing_lists_the_file_and_exits_1(site):
    result = run("--check", site)
    assert result.exit_code == 1
    assert site.read_text() == MESSY
    assert f"would reformat {site}" in result.stderr


def test_fmt_check_exits_0_on_a_formatted_file(site):
    site.write_text(TIDY)
    result = run("--check", site)
    assert result.exit_code == 0
    assert "1 file already formatted" in result.stderr


def test_fmt_diff_prints_a_unified_diff_and_writes_nothing(site):
    result = run("--diff", site)
    assert result.exit_code == 0
    assert site.read_text() == MESSY
    assert result.stdout.splitlines() == [
        f"--- {site}\t(original)", f"+++ {site}\t(formatted)", "@@ -1,2 +1,2 @@",
        "-scenario   s", "-robot  r1 ,r2", "+scenario s", "+robot r1, r2"]


def test_fmt_json_reports_each_file(site, tmp_path):
    tidy = tmp_path / "tidy.gis"
    tidy.write_text(TIDY)
    result = run("--check", "--json", site, tidy)
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert (data["ok"], data["changed"], data["unchanged"], data["errors"]) == (False, 1, 1, 0)
    assert [(f["path"], f["status"]) for f in data["files"]] == [
        (str(site), "would-reformat"), (str(tidy), "unchanged")]


def test_a_formatted_file_with_a_byte_order_mark_loses_it_and_then_checks_clean(tmp_path):
    path = tmp_path / "bom.gis"
    clean = format_text((ROOT / "examples" / "product_a.gis").read_bytes(), "product_a.gis")
    path.write_bytes(b"\xef\xbb\xbf" + clean.encode())
    assert run(str(path)).exit_code == 0
    assert path.read_bytes() == clean.encode()
    assert run("--check", str(path)).exit_code == 0


def test_fmt_of_a_folder_formats_the_gis_files_under_it(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / ".hidden").mkdir()
    for name in ("a.gis", "sub/b.gis", ".hidden/c.gis"):
        (tmp_path / name).write_text(MESSY)
    (tmp_path / "notes.txt").write_text("not a site")
    assert run(tmp_path).exit_code == 0
    assert (tmp_path / "a.gis").read_text() == (tmp_path / "sub/b.gis").read_text() == TIDY
    assert (tmp_path / ".hidden/c.gis").read_text() == MESSY


def test_fmt_of_standard_input_prints_the_formatted_text():
    result = run("-", input=MESSY)
    assert result.exit_code == 0
    assert result.stdout == TIDY


def test_a_file_that_does_not_parse_is_untouched_and_gets_the_error_of_check(tmp_path, site):
    bad = tmp_path / "bad.gis"
    bad.write_text(BROKEN)
    result = run(bad, site)
    checked = CliRunner().invoke(cli, ["check", str(bad)])
    assert result.exit_code == checked.exit_code == 2
    assert bad.read_text() == BROKEN
    assert result.stderr.startswith(checked.stderr)  # the same located message, then a summary
    assert f"{bad}:2:8: error: a stray comma" in result.stderr
    assert site.read_text() == TIDY  # the other files are still formatted


@pytest.mark.parametrize("name, message", [("missing.gis", "no such file"),
                                           ("empty", "no .gis files under")])
def test_a_missing_file_or_an_empty_folder_is_bad_input(tmp_path, name, message):
    (tmp_path / "empty").mkdir()
    result = run(tmp_path / name)
    assert result.exit_code == 2
    assert message in result.stderr and "Traceback" not in result.stderr


def test_a_file_that_cannot_be_written_is_an_error_and_leaves_the_file_whole(site, monkeypatch):
    def refuse(src, dst):  # as a read-only folder refuses the rename, even to root
        raise PermissionError(13, "Permission denied", str(dst))

    monkeypatch.setattr(os, "replace", refuse)
    result = run(site)
    assert result.exit_code == 2
    assert f"cannot write {site}: Permission denied" in result.stderr
    assert site.read_text() == MESSY
    assert sorted(p.name for p in site.parent.iterdir()) == ["site.gis"]


def test_the_shipped_examples_are_formatted(tmp_path):
    """`gisdsl fmt --check examples/` (the lead's CI runs it through `make test`)."""
    result = CliRunner().invoke(cli, ["fmt", "--check", "--json", str(ROOT / "examples")])
    files = json.loads(result.stdout)["files"]
    unformatted = {os.path.basename(f["path"]) for f in files if f["status"] != "unchanged"}
    assert unformatted <= NOT_YET_FORMATTED, f"run `gisdsl fmt examples/`: {unformatted}"
    assert result.exit_code == (1 if unformatted else 0)
    for name in NOT_YET_FORMATTED:  # formatting them changes nothing but the layout
        copy = tmp_path / name
        shutil.copy(ROOT / "examples" / name, copy)
        assert run(copy).exit_code == 0
        assert format_text(copy.read_text()) == copy.read_text()
