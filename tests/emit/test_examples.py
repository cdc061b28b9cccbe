"""The shipped examples compile, unified-planning reads their PDDL, and kairos plans product_a."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BIN = Path(sys.executable).parent


@pytest.mark.parametrize("example", ["product_a", "custom_grippers"])
def test_each_example_compiles_to_pddl_that_unified_planning_reads(tmp_path, example):
    from unified_planning.io import PDDLReader

    result = CliRunner().invoke(cli, ["compile", str(EXAMPLES / f"{example}.gis"),
                                      "-o", str(tmp_path), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["ok"] and Path(data["domain"]).is_file()
    problem = PDDLReader().parse_problem(data["domain"], data["problem"])
    assert len(problem.goals) >= 1 and problem.name


def test_compile_writes_into_build_scenario_by_default(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(cli, ["compile", str(EXAMPLES / "product_a.gis")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "build" / "product_a" / "domain.pddl").is_file()
    assert (tmp_path / "build" / "product_a" / "problem.pddl").is_file()


def test_compiling_twice_gives_byte_identical_files(tmp_path):
    for out in ("a", "b"):
        assert CliRunner().invoke(cli, ["compile", str(EXAMPLES / "custom_grippers.gis"), "-o",
                                        str(tmp_path / out), "--time-scale", "10"]).exit_code == 0
    for name in ("domain.pddl", "problem.pddl"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_compile_of_a_missing_file_exits_2_without_a_traceback(tmp_path):
    result = CliRunner().invoke(cli, ["compile", str(tmp_path / "nope.gis")])
    assert result.exit_code == 2
    assert "Traceback" not in result.output


def test_kairos_finds_a_plan_for_product_a(tmp_path):
    assert CliRunner().invoke(cli, ["compile", str(EXAMPLES / "product_a.gis"),
                                    "-o", str(tmp_path)]).exit_code == 0
    run = subprocess.run([str(BIN / "kairos"), "domain.pddl", "problem.pddl", "--timeout", "20",
                          "--no-anytime", "--threads", "1", "--seed", "1"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "(connect " in run.stdout and "(manipulate " in run.stdout


def test_compile_into_a_folder_that_cannot_be_made_exits_2_and_names_the_path(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    result = CliRunner().invoke(cli, ["compile", str(EXAMPLES / "product_a.gis"),
                                      "-o", str(blocker / "out")])
    assert result.exit_code == 2
    assert "cannot write" in result.output and "a-file is a file, not a folder" in result.output
    assert "Traceback" not in result.output and "internal error" not in result.output
