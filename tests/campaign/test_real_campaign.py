"""Campaigns with the real planners on examples/product_a.gis: they complete, VAL checks
every plan, a kill -9 loses nothing, Dask gives the rows the local pool gives, and a sample's
interval covers the whole campaign's share."""

from __future__ import annotations

import csv
import json
import os
import shlex
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.campaign.executors import DaskExecutor, LocalExecutor
from gisdsl.campaign.sites import prepare
from gisdsl.campaign.store import Store
from gisdsl.check import load
from gisdsl.cli import cli
from gisdsl.report.qoi import summarise, wilson

ROOT = Path(__file__).resolve().parents[2]
SITE = ROOT / "examples" / "product_a.gis"
GISDSL = [sys.executable, "-c", "from gisdsl.cli import main; main()"]
# What must not change between two runs of one campaign (times may).
SAME = "situation, n_ps, scene, planner, seed, status, makespan, n_actions, n_updates, val_ok, plan"


def stored(db: Path) -> list[tuple]:
    with sqlite3.connect(db) as con:
        return con.execute(f"SELECT {SAME} FROM run ORDER BY situation, planner").fetchall()


def count(db: Path) -> int:
    try:
        with sqlite3.connect(db, timeout=5) as con:
            return con.execute("SELECT COUNT(*) FROM run").fetchone()[0]
    except sqlite3.OperationalError:  # not created yet
        return 0


def validate(db: Path, *args: str) -> list[str]:
    return ["validate", str(SITE), "--db", str(db), "--quiet", *args]


KAIROS = ("--planners", "kairos", "--nps", "1,2,3", "--scenes", "4")  # 164 runs


@pytest.fixture(scope="module")
def full_kairos(tmp_path_factory) -> Path:
    """An uninterrupted campaign, to compare the others with."""
    db = tmp_path_factory.mktemp("full") / "full.sqlite"
    result = CliRunner().invoke(cli, validate(db, *KAIROS, "--json"))
    assert result.exit_code == 0, result.output
    return db


def test_a_small_campaign_with_kairos_and_lpg_completes_and_every_solved_run_has_vals_verdict(tmp_path):
    db = tmp_path / "r.sqlite"
    result = CliRunner().invoke(cli, validate(db, "--planners", "kairos,lpg", "--nps", "1",
                                              "--scenes", "1", "--json",
                                              "--report", str(tmp_path / "report")))
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["complete"] and report["total"] == report["stored"] == 40
    with Store(db) as store:
        runs = store.runs(report["campaign"])
    assert {r.planner for r in runs} == {"kairos", "lpg"}
    solved = [r for r in runs if r.status == "solved"]
    assert solved and all(r.val_ok is True and r.plan and r.makespan > 0 for r in solved)
    assert all(r.val_ok is False for r in runs if r.status == "invalid")
    assert (tmp_path / "report" / "index.html").is_file()
    assert (tmp_path / "report" / "qoi_normalised.png").is_file()


def test_a_campaign_killed_with_sigkill_resumes_without_losing_or_repeating_a_run(tmp_path, full_kairos):
    db = tmp_path / "killed.sqlite"
    proc = subprocess.Popen(GISDSL + validate(db, *KAIROS), cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while count(db) < 20 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = count(db)
    assert 20 <= before < 164, "the campaign was not killed in the middle"

    result = CliRunner().invoke(cli, validate(db, *KAIROS, "--json"))
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["skipped"] == before
    assert stored(db) == stored(full_kairos)  # the same rows, each once
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT COUNT(DISTINCT situation || planner) FROM run").fetchone()[0] == 164


def test_ctrl_c_keeps_what_is_stored_and_prints_the_command_that_resumes(tmp_path, full_kairos):
    """The resume command starts with the program as invoked (the venv's script, not on
    PATH after `make demo`), and running it as printed finishes the campaign."""
    db = tmp_path / "stopped.sqlite"
    script = Path(sys.executable).parent / "gisdsl"
    if not script.is_file():
        pytest.skip("no gisdsl script beside the interpreter")
    # Ctrl-C as a terminal delivers it: a suite started in the background (`make test &`)
    # runs with SIGINT ignored, which its children inherit, and then the campaign rightly
    # ignores the signal and finishes (exit 0: the flake this test had)
    proc = subprocess.Popen([str(script)] + validate(db, *KAIROS), cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    while count(db) < 10 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Resume with:" in err
    resume = err.split("Resume with:")[1].strip().splitlines()[0]
    assert resume.startswith(f"{script} validate") and "--planners kairos" in resume
    env = {k: v for k, v in os.environ.items() if k != "PATH"} | {"PATH": "/usr/bin:/bin"}
    done = subprocess.run(shlex.split(resume) + ["--quiet"], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert stored(db) == stored(full_kairos)


def test_a_dask_local_cluster_gives_the_rows_of_the_local_pool(tmp_path):
    campaign = prepare(load(SITE), planners=("kairos", "lpg"), nps=(1,), scenes=1, seed=3,
                       timeout=10)
    local, dask = tmp_path / "local.sqlite", tmp_path / "dask.sqlite"
    with Store(local) as store:
        campaign.run(store, LocalExecutor(2))
    with Store(dask) as store:
        campaign.run(store, DaskExecutor(None, 2))
    assert len(stored(dask)) == 40 and stored(dask) == stored(local)


def test_a_sampled_campaign_plans_the_full_campaigns_rows_and_its_interval_covers_the_share(tmp_path, full_kairos):
    db = tmp_path / "sample.sqlite"
    result = CliRunner().invoke(cli, validate(db, *KAIROS, "--sample", "40", "--json"))
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["stored"] == 40 and report["sample"]["sampled"] == 40
    assert report["sample"]["population"] == 164
    full = {row[0]: row for row in stored(full_kairos)}
    sample = stored(db)
    assert all(full[row[0]] == row for row in sample)  # same seeds: same answers
    share = sum(row[5] == "solved" for row in full.values()) / len(full)
    low, high = wilson(sum(row[5] == "solved" for row in sample), len(sample))
    assert low <= share <= high
    estimate = next(e for e in report["sample"]["estimates"] if e["planner"] == "kairos")
    assert (estimate["ci_low"], estimate["ci_high"]) == (low, high)


def test_results_lists_campaigns_and_exports_runs_as_csv(tmp_path, full_kairos):
    runner = CliRunner()
    listed = json.loads(runner.invoke(cli, ["results", str(full_kairos), "--json"]).output)
    (campaign,) = listed["campaigns"]
    assert campaign["stored"] == campaign["total"] == 164 and campaign["complete"]
    out = tmp_path / "runs.csv"
    result = runner.invoke(cli, ["results", str(full_kairos), "--campaign", campaign["id"][:6],
                                 "--csv", str(out)])
    assert result.exit_code == 0, result.output
    rows = list(csv.reader(out.open(newline="")))
    assert rows[0][:5] == ["campaign", "situation", "n_ps", "scene", "planner"]
    assert len(rows) == 165 and {r[0] for r in rows[1:]} == {campaign["id"]}
    assert "QoI 1" in result.output and "kairos" in result.output


def test_bad_input_ends_with_exit_code_2_and_no_traceback(tmp_path):
    runner = CliRunner()
    (tmp_path / "notes.txt").write_text("not a database, " * 100)
    for args in (["validate", str(tmp_path / "missing.gis")],
                 validate(tmp_path / "notes.txt", "--planners", "kairos", "--nps", "1"),
                 validate(tmp_path / "r.sqlite", "--planners", "kairos", "--nps", "12"),
                 validate(tmp_path / "r.sqlite", "--planners", "kairos", "--sample", "999999"),
                 ["results", str(tmp_path / "notes.txt")],
                 validate(tmp_path / "r.sqlite", "--planners", "nosuchplanner"),
                 validate(tmp_path / "r.sqlite", "--nps", "four"),
                 validate(tmp_path / "r.sqlite", "--scheduler", "tcp://x:1"),
                 ["results", str(tmp_path / "none.sqlite")]):
        result = runner.invoke(cli, args)
        assert result.exit_code == 2, (args, result.output)
        assert "Traceback" not in result.output
