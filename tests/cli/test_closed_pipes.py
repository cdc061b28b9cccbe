"""Output cut by a closed pipe (`gisdsl ... | head -1`) ends every command quietly with 141
(128 + SIGPIPE, as a shell reports it), not with 1, which means "no plan" for `plan` and
"target not met" for `validate --check`. Real pipes: the reader is closed before gisdsl
writes, so the write fails whether it comes mid-run or at the final flush."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import EXIT_CODES, EXIT_PIPE_CLOSED, cli

ROOT = Path(__file__).resolve().parents[2]
GISDSL = Path(sys.executable).with_name("gisdsl")
TINY = ROOT / "tests" / "planners" / "fixtures"


def run_with_closed_stdout(*args: str, cwd: Path = ROOT) -> tuple[int, str]:
    proc = subprocess.Popen([str(GISDSL), *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # the reader goes away before the first line
    try:
        err = proc.stderr.read()
        return proc.wait(timeout=120), err
    finally:
        proc.kill()


@pytest.mark.parametrize("args", [
    ("--help",),
    ("check", "--help"),
    ("check", "examples/product_a.gis"),            # a few lines, written at the final flush
    ("plugins",),                                   # rich tables, written as they are printed
    ("situations", "examples/custom_grippers.gis", "--count-only"),
], ids=lambda a: " ".join(a))
def test_a_command_whose_reader_goes_away_exits_141_without_a_word(args):
    assert run_with_closed_stdout(*args) == (EXIT_PIPE_CLOSED, "")


def test_compile_cut_by_a_pipe_still_writes_its_files_and_exits_141(tmp_path):
    code, err = run_with_closed_stdout("compile", str(ROOT / "examples" / "product_a.gis"),
                                       "-o", str(tmp_path))
    assert (code, err) == (EXIT_PIPE_CLOSED, "")
    assert (tmp_path / "domain.pddl").is_file() and (tmp_path / "problem.pddl").is_file()


def test_plan_without_a_plan_cut_by_a_pipe_exits_141_not_the_no_plan_code(tmp_path):
    problem = tmp_path / "unsolvable.pddl"
    problem.write_text((TINY / "gpp-tiny.pddl").read_text().replace("(thing_for_agent base robot1)", ""))
    assert run_with_closed_stdout("plan", "--domain", str(TINY / "gpp-domain.pddl"),
                                  "--problem", str(problem), "--timeout", "10") == (EXIT_PIPE_CLOSED, "")


def test_validate_check_cut_by_a_pipe_exits_141_and_keeps_its_runs(tmp_path):
    db = tmp_path / "results.sqlite"
    code, err = run_with_closed_stdout("validate", str(ROOT / "examples" / "product_a.gis"),
                                       "--sample", "2", "--planners", "kairos", "--timeout", "10",
                                       "--db", str(db), "--quiet", "--check", "--target", "1")
    assert code == EXIT_PIPE_CLOSED and "Traceback" not in err and "error" not in err
    from gisdsl.campaign.store import Store

    with Store(db) as store:
        [campaign] = store.campaigns()
        assert store.count(campaign.id) == 2


def test_every_exit_code_is_in_the_one_table_of_gisdsl_help():
    text = CliRunner().invoke(cli, ["--help"]).output
    assert [code for code, _ in EXIT_CODES] == [0, 1, 2, 130, 141]
    for code, meaning in EXIT_CODES:
        assert f"{code:<5}{meaning}" in text
