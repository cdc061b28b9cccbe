"""`gisdsl check`: the summary, `--json`, `--strict` and exit code 2 with located errors."""

from __future__ import annotations

import json
import re

from click.testing import CliRunner

from gisdsl.cli import cli

from parse_support import FIXTURES

GOOD = FIXTURES / "good" / "small_site.gis"
UNKNOWN_BENCH = FIXTURES / "bad" / "unknown_bench.gis"
NOWHERE = FIXTURES / "warn" / "thing_nowhere.gis"


def run(*args: str):
    return CliRunner().invoke(cli, ["check", *map(str, args)])


def test_check_prints_a_summary_of_a_clean_site():
    result = run(GOOD)
    assert result.exit_code == 0, result.output
    summary = dict(re.split(r"\s{2,}", line, maxsplit=1) for line in result.output.splitlines())
    assert summary["scenario"] == "small_site - a plate and two bolts"
    assert summary["agents"] == "2 (1 robot, 1 human), 2 hands"
    assert summary["rooms"] == "1"
    assert summary["benches"] == "3 (1 itemsbench, 1 toolbench, 1 workbench)"
    assert summary["poses"] == "4 agent poses, 5 item poses, 3 tool poses"
    assert summary["things"] == "3 items, 1 tool"
    assert summary["process steps"] == "5"
    assert summary["action kinds"] == "connect (connect, 3 steps), tighten (manipulate, 2 steps)"
    assert summary["start steps"] == "1: plate.step1"


def test_check_json_has_the_summary_and_no_diagnostics_for_a_clean_site():
    result = run(GOOD, "--json")
    assert result.exit_code == 0
    data = json.loads(result.output)
    assert (data["ok"], data["scenario"], data["diagnostics"]) == (True, "small_site", [])
    s = data["summary"]
    assert (s["agents"], s["rooms"], s["agentposes"], s["itemposes"], s["toolposes"]) == (
        {"robots": 1, "humans": 1, "total": 2}, 1, 4, 5, 3)
    assert (s["hands"], s["items"], s["tools"], s["steps"]) == (2, 3, 1, 5)
    assert s["action_kinds"]["connect"] == {"family": "connect", "source": "builtin", "steps": 3}
    assert s["start_steps"] == ["plate.step1"]


def test_check_exits_2_with_located_errors_and_a_caret():
    result = run(UNKNOWN_BENCH)
    assert result.exit_code == 2
    lines = result.output.splitlines()
    assert lines[0] == (f"{UNKNOWN_BENCH}:14:19: error: unknown bench `palet1`; did you mean "
                        "`pallet1`?")
    assert lines[1] == "    item plate stored palet1"
    assert lines[2] == "                      ^^^^^^"
    assert lines[-1] == "1 error"
    assert "Traceback" not in result.output


def test_check_json_reports_errors_with_the_summary_of_what_parsed():
    result = run(UNKNOWN_BENCH, "--json")
    assert result.exit_code == 2
    data = json.loads(result.output)
    assert data["ok"] is False and data["scenario"] == "small_site"
    (d,) = data["diagnostics"]
    assert (d["code"], d["line"], d["column"], d["severity"]) == ("unknown-name", 14, 19, "error")
    assert data["summary"]["items"] == 3


def test_check_json_sums_up_a_site_that_does_not_check_without_reading_it_twice(monkeypatch):
    import importlib

    loading = importlib.import_module("gisdsl.check.load")  # the module, not its `load`
    reads = []
    parse_file = loading.parse_file
    monkeypatch.setattr(loading, "parse_file", lambda path: reads.append(path) or parse_file(path))
    data = json.loads(run(UNKNOWN_BENCH, "--json").output)
    assert data["summary"]["steps"] == 5 and data["ok"] is False
    assert reads == [str(UNKNOWN_BENCH)]


def test_check_json_of_a_syntax_error_has_no_summary():
    result = run(FIXTURES / "bad" / "unknown_keyword.gis", "--json")
    assert result.exit_code == 2
    data = json.loads(result.output)
    assert data["summary"] is None and data["diagnostics"][0]["code"] == "syntax"


def test_check_prints_warnings_and_still_succeeds():
    result = run(NOWHERE)
    assert result.exit_code == 0
    assert f"{NOWHERE}:16:6: warning: item `spare` has nowhere to be" in result.output
    assert "1 warning" in result.output


def test_check_strict_fails_on_warnings():
    result = run(NOWHERE, "--strict")
    assert result.exit_code == 2
    assert f"{NOWHERE}:16:6: error: item `spare` has nowhere to be" in result.output


def test_check_of_a_missing_file_exits_2_without_a_traceback(tmp_path):
    result = run(tmp_path / "nope.gis")
    assert result.exit_code == 2
    assert "no such file" in result.output and "Traceback" not in result.output


def test_check_of_a_directory_exits_2(tmp_path):
    result = run(tmp_path)
    assert result.exit_code == 2 and "is a directory" in result.output
