"""What a user wrote is printed as written: a path, a title or a name with `[/]`, `[red]` or
`:smile:` in it is never read as rich's markup or an emoji code (issue 22: `[/]` crashed
`compile -o`, `results`, `validate --report`, `plan --gantt` and `check` on a terminal with a
MarkupError, and `[red]` was dropped from a printed path). Piped and on a terminal."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import struct
import subprocess
import sys
import termios
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.campaign.store import CampaignInfo, Run, Store
from gisdsl.cli import cli

ROOT = Path(__file__).resolve().parents[2]
GISDSL = Path(sys.executable).with_name("gisdsl")
PRODUCT_A = ROOT / "examples" / "product_a.gis"
MARKUP = "[red]a[/]b:smile:"  # a folder name that rich would read three ways


def invoke(*args) -> tuple[int, str]:
    result = CliRunner().invoke(cli, [str(a) for a in args])
    return result.exit_code, result.output


def on_a_terminal(*args, cwd: Path) -> tuple[int, str]:
    """Run gisdsl with its stdout and stderr on a pseudo-terminal; the text without colours."""
    master, slave = pty.openpty()
    # 400 columns, so that a long temporary path is not wrapped
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 50, 400, 0, 0))
    proc = subprocess.Popen([str(GISDSL), *map(str, args)], stdin=slave, stdout=slave,
                            stderr=slave, cwd=cwd, env={**os.environ, "COLUMNS": "400"})
    os.close(slave)
    chunks = []
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:  # EIO: the other side is closed
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(master)
    text = b"".join(chunks).decode("utf-8", "replace")
    return proc.wait(), re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", text)


def site_titled(folder: Path, title: str) -> Path:
    path = folder / "site.gis"
    path.write_text(PRODUCT_A.read_text().replace('"Product A: three items, four steps"',
                                                  f'"{title}"'))
    return path


@pytest.fixture
def odd(tmp_path) -> Path:
    folder = tmp_path / MARKUP  # `[/]` holds a separator: folders `[red]a[` and `]b:smile:`
    folder.mkdir(parents=True)
    return folder


@pytest.fixture
def results_file(odd) -> Path:
    path = odd / "results.sqlite"
    config = {"planners": ["kairos"], "nps": [4], "scenes": 1, "seed": 1, "timeout": 10.0,
              "sample": None, "memory_mb": None}
    with Store(path) as store:
        store.open_campaign(CampaignInfo("8109dcd0a1b2c3d4", "site", "site.gis", "0" * 64,
                                         config, 1, "2024-01-01T00:00:00", 1))
        store.add("8109dcd0a1b2c3d4", Run("4-0", 4, 0, "kairos", 1, "solved", 1.0, 10.0, 5))
    return path


def test_compile_prints_an_output_folder_with_markup_in_its_name_as_written(odd):
    code, out = invoke("compile", PRODUCT_A, "-o", odd / "out")
    assert code == 0, out
    assert f"  domain   {odd}/out/domain.pddl" in out.splitlines()


def test_results_prints_a_path_with_markup_as_written_in_the_table_and_the_report(results_file,
                                                                                 odd):
    code, out = invoke("results", results_file)
    assert code == 0 and f"campaigns in {results_file}" in out, out
    code, out = invoke("results", results_file, "--campaign", "8109", "--report", odd / "rep",
                       "--csv", odd / "runs.csv")
    assert code == 0 and f"report: {odd}/rep/index.html" in out, out
    assert (odd / "rep" / "index.html").is_file() and (odd / "runs.csv").is_file()


@pytest.mark.parametrize("command", ["plan --gantt", "validate --report"])
def test_a_planning_command_prints_its_output_paths_with_markup_as_written(odd, command):
    """kairos on product_a (a fraction of a second), one situation for validate."""
    if command == "plan --gantt":
        code, out = invoke("plan", PRODUCT_A, "--gantt", odd / "plan.png")
        shown = f"gantt chart: {odd}/plan.png"
    else:
        code, out = invoke("validate", PRODUCT_A, "--planners", "kairos", "--nps", "4",
                           "--sample", "1", "--quiet", "--db", odd / "r.sqlite",
                           "--report", odd / "rep")
        shown = f"report: {odd}/rep/index.html"
    assert code == 0 and shown in out.splitlines(), out


def test_check_on_a_terminal_shows_a_title_with_markup_as_written(tmp_path):
    site = site_titled(tmp_path, "Product [/] A [red]x[/red] :smile:")
    code, out = on_a_terminal("check", site, cwd=tmp_path)
    assert code == 0, out
    assert "product_a - Product [/] A [red]x[/red] :smile:" in out


def test_compile_on_a_terminal_prints_the_folder_as_written(odd):
    code, out = on_a_terminal("compile", PRODUCT_A, "-o", odd / "out", cwd=odd)
    assert code == 0, out
    assert f"  problem  {odd}/out/problem.pddl" in out.replace("\r", "").splitlines()


def test_a_gantt_chart_titled_with_a_file_name_holding_dollars_is_drawn_as_written(tmp_path):
    """The chart's title is the problem file's name: `$\\frac$` made matplotlib's mathtext
    raise (an internal error) before the figures drew every text as written."""
    fixtures = ROOT / "tests" / "planners" / "fixtures"
    problem = tmp_path / "p$\\frac$.pddl"
    problem.write_text((fixtures / "gpp-tiny.pddl").read_text())
    code, out = invoke("plan", "--domain", fixtures / "gpp-domain.pddl", "--problem", problem,
                       "--gantt", tmp_path / "plan.png")
    assert code == 0, out
    assert (tmp_path / "plan.png").stat().st_size > 1000
