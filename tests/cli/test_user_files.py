"""A file written for a user is whole or not there: on a full disk `compile` says so (exit 2)
and leaves the files it would have replaced as they were, never a truncated problem.pddl
beside its new domain (issue 22: a 4,096-byte problem.pddl and an internal error)."""

from __future__ import annotations

import errno
import io
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl import files
from gisdsl.cli import cli

ROOT = Path(__file__).resolve().parents[2]
GISDSL = Path(sys.executable).with_name("gisdsl")
PRODUCT_A = ROOT / "examples" / "product_a.gis"
GRIPPERS = ROOT / "examples" / "custom_grippers.gis"


class _FillingDisk(io.TextIOWrapper):
    """A file on a disk with `room` bytes left: the write past them fails with ENOSPC."""

    room = 4096

    def write(self, text: str) -> int:
        if len(text) > _FillingDisk.room:
            super().write(text[:_FillingDisk.room])
            self.flush()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        _FillingDisk.room -= len(text)
        return super().write(text)


def _full_disk_open(path, mode="r", encoding=None, newline=None, **kw):
    if "w" not in mode:
        return open(path, mode, encoding=encoding, newline=newline, **kw)
    return _FillingDisk(open(path, "wb"), encoding=encoding or "utf-8", newline=newline)


def fill_disk(monkeypatch, room: int = 4096) -> None:
    """From now on every file gisdsl writes for a user gets `room` bytes, then the disk is
    full."""
    _FillingDisk.room = room
    monkeypatch.setattr(files, "open", _full_disk_open, raising=False)


def compile_into(folder: Path, site: Path = GRIPPERS):
    return CliRunner().invoke(cli, ["compile", str(site), "-o", str(folder)])


def test_compile_on_a_full_disk_exits_2_naming_the_file_and_keeps_the_old_pair(tmp_path,
                                                                                monkeypatch):
    assert compile_into(tmp_path / "out", PRODUCT_A).exit_code == 0
    before = {p.name: p.read_bytes() for p in (tmp_path / "out").iterdir()}
    fill_disk(monkeypatch)
    result = compile_into(tmp_path / "out")
    assert result.exit_code == 2, result.output
    assert "No space left on device" in result.output and "domain.pddl" in result.output
    assert "free some space" in result.output and "Traceback" not in result.output
    after = {p.name: p.read_bytes() for p in (tmp_path / "out").iterdir()}
    assert after == before  # the pair of product_a, whole; no temporary file left


def test_compile_on_a_full_disk_leaves_no_file_where_there_was_none(tmp_path, monkeypatch):
    fill_disk(monkeypatch)
    result = compile_into(tmp_path / "out")
    assert result.exit_code == 2
    assert list((tmp_path / "out").iterdir()) == []


def test_files_that_belong_together_are_all_written_before_any_is_replaced(tmp_path, monkeypatch):
    """The domain fits, the problem does not: the old domain stays too."""
    domain, problem = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    domain.write_text("old domain")
    problem.write_text("old problem")
    fill_disk(monkeypatch, room=100)
    with pytest.raises(OSError) as info:
        files.write_files({domain: "d" * 50, problem: "p" * 100})
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(problem)
    assert (domain.read_text(), problem.read_text()) == ("old domain", "old problem")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["domain.pddl", "problem.pddl"]


def test_a_replaced_file_keeps_its_permissions_and_a_new_one_gets_the_usual_ones(tmp_path):
    kept = tmp_path / "kept.txt"
    kept.write_text("x")
    kept.chmod(0o640)
    files.write_file(kept, "y")
    assert stat.S_IMODE(kept.stat().st_mode) == 0o640 and kept.read_text() == "y"
    fresh = tmp_path / "fresh.txt"
    umask = os.umask(0o027)
    try:
        files.write_file(fresh, "z")
    finally:
        os.umask(umask)
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o640


def test_a_writer_that_fails_midway_leaves_the_old_file_and_no_temporary_one(tmp_path):
    chart = tmp_path / "plan.png"
    chart.write_bytes(b"old chart")
    with pytest.raises(OSError) as info:
        with files.replacing(chart) as (tmp,):
            assert tmp.parent == tmp_path and tmp.suffix == ".png"  # a writer goes by it
            tmp.write_bytes(b"half a ch")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert info.value.filename == str(chart)
    assert [p.name for p in tmp_path.iterdir()] == ["plan.png"]
    assert chart.read_bytes() == b"old chart"


def _can_mount_a_tmpfs() -> bool:
    unshare = shutil.which("unshare")
    if unshare is None:
        return False
    probe = subprocess.run([unshare, "-rm", "sh", "-c", "mount -t tmpfs -o size=16k tmpfs /mnt"],
                           capture_output=True)
    return probe.returncode == 0


@pytest.mark.skipif(not _can_mount_a_tmpfs(), reason="no mount namespace for a small tmpfs here")
def test_compile_on_a_real_full_disk_keeps_the_old_pair(tmp_path):
    """A 16 KiB tmpfs in a mount namespace of its own: product_a fits, the grippers do not."""
    disk = tmp_path / "disk"
    disk.mkdir()
    script = (f"mount -t tmpfs -o size=16k tmpfs {disk} && cd {disk} && "
              f"{GISDSL} compile {PRODUCT_A} -o out >/dev/null && cp out/problem.pddl ../before && "
              f"{GISDSL} compile {GRIPPERS} -o out; echo \"exit $?\"; cmp out/problem.pddl ../before"
              f" && ls -a out")
    done = subprocess.run(["unshare", "-rm", "sh", "-c", script], capture_output=True, text=True)
    assert "exit 2" in done.stdout, done.stdout + done.stderr
    assert "No space left on device" in done.stderr and "Traceback" not in done.stderr
    assert done.stdout.split()[-4:] == [".", "..", "domain.pddl", "problem.pddl"], done.stdout
