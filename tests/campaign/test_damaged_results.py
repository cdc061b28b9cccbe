"""A results file that is damaged, or that cannot be written, is bad input: `results` and
`validate` end with exit 2 and say what is wrong with it (issue 22: a zeroed page made
`results` fail with an internal DatabaseError, and `validate` told the user to free some
space). `results` only reads: it opens the file read-only, so a file on a read-only file
system can be read, and it never changes a byte of it."""

from __future__ import annotations

import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.campaign.store import CampaignInfo, Run, Store
from gisdsl.cli import cli

ROOT = Path(__file__).resolve().parents[2]
GISDSL = Path(sys.executable).with_name("gisdsl")
PAGE = 4096
CAMPAIGN = "8109dcd0a1b2c3d4"


def results_file(path: Path, runs: int = 120) -> Path:
    """A small results file by hand: one campaign, `runs` runs with messages (a few pages)."""
    config = {"planners": ["kairos", "lpg"], "nps": [4], "scenes": 250, "seed": 1,
              "timeout": 10.0, "sample": None, "memory_mb": None}
    with Store(path) as store:
        store.open_campaign(CampaignInfo(CAMPAIGN, "site", "site.gis", "0" * 64, config,
                                         2 * runs, "2024-01-01T00:00:00", runs))
        for s in range(runs):
            store.add(CAMPAIGN, Run(f"4-{s}", 4, s, "kairos", 1, "solved", 1.5, 10.0, 5))
            store.add(CAMPAIGN, Run(f"4-{s}", 4, s, "lpg", 1, "error", 4.8,
                                    message=f"LPG gave up after its restarts ({s})"))
    with sqlite3.connect(path) as db:  # fold the WAL into the file: the pages are all there
        db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    return path


def zero_page(path: Path, page: int) -> None:
    with open(path, "r+b") as f:
        f.seek(page * PAGE)
        f.write(bytes(PAGE))


def invoke(*args):
    result = CliRunner().invoke(cli, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}")
    return result.exit_code, result.output


@pytest.fixture(scope="module")
def intact(tmp_path_factory) -> Path:
    return results_file(tmp_path_factory.mktemp("results") / "results.sqlite")


def test_results_on_a_file_with_any_page_zeroed_exits_0_or_2_and_says_it_is_damaged(intact,
                                                                                    tmp_path):
    pages = intact.stat().st_size // PAGE
    assert pages >= 4
    refused = 0
    for page in range(1, pages):
        damaged = tmp_path / f"page{page}.sqlite"
        shutil.copy(intact, damaged)
        zero_page(damaged, page)
        for args in ((), ("--campaign", CAMPAIGN, "--csv", "-"), ("--campaign", CAMPAIGN,
                                                                   "--json")):
            code, out = invoke("results", damaged, *args)
            assert code in (0, 2), out
            if code == 2:
                refused += 1
                assert f"the results file {damaged} is damaged" in out, out
                assert "restore it from a copy" in out and ".recover" in out
                assert "free some space" not in out
    assert refused  # a zeroed page of a table is found


def test_results_on_a_file_without_an_sqlite_header_says_it_is_not_a_results_file(tmp_path):
    text = tmp_path / "notes.sqlite"
    text.write_text("not a database\n" * 400)
    code, out = invoke("results", text)
    assert code == 2 and "cannot use" in out and "file is not a database" in out
    assert "damaged" not in out


def test_validate_on_a_damaged_results_file_says_it_is_damaged_not_that_the_disk_is_full(
        intact, tmp_path):
    damaged = tmp_path / "results.sqlite"
    shutil.copy(intact, damaged)
    zero_page(damaged, 1)
    code, out = invoke("validate", ROOT / "examples" / "product_a.gis", "--planners", "kairos",
                       "--nps", "4", "--sample", "1", "--quiet", "--db", damaged)
    assert code == 2, out
    assert f"the results file {damaged} is damaged" in out
    assert "free some space" not in out


def test_results_reads_a_file_without_changing_a_byte_of_it(intact, tmp_path):
    copy = tmp_path / "results.sqlite"
    shutil.copy(intact, copy)
    before = copy.read_bytes()
    code, out = invoke("results", copy, "--campaign", CAMPAIGN, "--csv", "-")
    assert code == 0 and out.count("\n") == 241  # the header and 240 runs
    assert copy.read_bytes() == before


def test_a_file_of_an_older_schema_is_read_through_a_copy_in_memory(intact, tmp_path):
    """Reading is never a reason to change a file: the upgrade happens in the copy."""
    old = tmp_path / "results.sqlite"
    shutil.copy(intact, old)
    with sqlite3.connect(old) as db:
        db.execute("PRAGMA user_version = 2")
    before = old.read_bytes()
    with Store(old, readonly=True) as store:
        assert store.campaign(CAMPAIGN).stored == 240
    assert old.read_bytes() == before


def _can_mount_read_only() -> bool:
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(["unshare", "-rm", "sh", "-c", "mount --bind -o ro /tmp /tmp"],
                           capture_output=True)
    return probe.returncode == 0


@pytest.mark.skipif(not _can_mount_read_only(), reason="no mount namespace for a read-only bind")
def test_results_reads_a_file_on_a_read_only_file_system(intact, tmp_path):
    """The file's folder bound read-only in a mount namespace of its own: SQLite can create
    no `-shm` beside a WAL file there (was "unable to open database file")."""
    folder = tmp_path / "ro"
    folder.mkdir()
    shutil.copy(intact, folder / "results.sqlite")
    script = (f"mount --bind -o ro {folder} {folder} && "
              f"{GISDSL} results {folder / 'results.sqlite'} --campaign {CAMPAIGN} --csv -")
    done = subprocess.run(["unshare", "-rm", "sh", "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("\n") == 241
