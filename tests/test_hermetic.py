"""Every test runs on a fresh machine (tests/conftest.py): an empty planner home, no user
configuration, not the user's home; the venv's planners are there. These check that world
itself, so that a hole in it fails here rather than passing on a machine that happens to
hold the study's planners."""

from __future__ import annotations

import json
import os
import pwd
import subprocess
import sys
from pathlib import Path

import pytest

from gisdsl import planners
from gisdsl.planners.install import planners_home, recipe_names

SCRIPT = Path(sys.executable).parent / "gisdsl"
SHIPPED = ("kairos", "lpg", "aries")
FOLDERS = ("HOME", "XDG_DATA_HOME", "XDG_CONFIG_HOME", "XDG_CACHE_HOME", "XDG_STATE_HOME")


def test_a_test_sees_temporary_folders_and_not_the_users_home():
    real = Path(pwd.getpwuid(os.getuid()).pw_dir).resolve()
    for name in FOLDERS:
        folder = Path(os.environ[name]).resolve()
        assert folder.is_dir() and folder != real and real not in folder.parents, name
    assert Path.home().resolve() != real
    assert "GISDSL_PLANNERS_HOME" not in os.environ and "GISDSL_VAL" not in os.environ


def test_the_planner_home_is_empty_and_inside_the_tests_data_folder():
    home = planners_home()
    assert Path(os.environ["XDG_DATA_HOME"]) in home.parents
    assert not home.exists() or not any(home.iterdir())


@pytest.mark.parametrize("turn", ["first", "second"])
def test_each_test_gets_a_data_folder_of_its_own(turn):
    """What one test leaves in the data folder (an install, say), the next does not see."""
    data = Path(os.environ["XDG_DATA_HOME"])
    assert list(data.iterdir()) == []
    (data / f"left by the {turn} test").write_text("")


def test_the_study_planners_are_not_installed_for_a_test_that_does_not_ask_for_them():
    known = planners.backends()
    assert [n for n in recipe_names() if known[n].available()[0]] == []
    assert all(known[n].available()[0] for n in SHIPPED)  # the venv ships these


@pytest.mark.skipif(not SCRIPT.is_file(), reason="no gisdsl script beside the interpreter")
def test_a_cli_run_in_a_subprocess_inherits_the_empty_planner_home(tmp_path):
    done = subprocess.run([str(SCRIPT), "planners", "--json"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    available = {p["name"]: p["available"] for p in json.loads(done.stdout)["planners"]}
    assert {n: available[n] for n in recipe_names()} == {n: False for n in recipe_names()}
    assert all(available[n] for n in SHIPPED)


def test_a_planner_configuration_in_the_current_folder_is_not_read(tmp_path, monkeypatch):
    """The user's gisdsl-planners.toml, beside a checkout, declares planners no fresh machine
    has."""
    (tmp_path / "gisdsl-planners.toml").write_text('[planners.mine]\ncommand = ["true"]\n')
    monkeypatch.chdir(tmp_path)
    planners.reset()
    try:
        assert "mine" not in planners.backends()
    finally:
        planners.reset()


def test_a_test_that_asks_for_the_study_planners_is_marked_so_and_sees_the_real_home(
        study_planner, request):
    """`-m study_planners` (CI's run with an empty home) selects exactly the tests that ask."""
    assert request.node.get_closest_marker("study_planners") is not None
    machine = Path(os.environ["HOME"]).parent  # the temporary folders of tests/conftest.py
    assert machine not in planners_home().parents
