"""Shared test fixtures: paths of the examples, a throw-away planner configuration, and the
hermetic machine every test runs on.

Every test sees a fresh machine, whatever this one holds: HOME and the XDG folders are empty
temporary folders (each test gets its own empty data folder, so no planner is installed
there), GISDSL_PLANNERS names an empty gisdsl-planners.toml (the user's, set or in the
current folder, is never read), and GISDSL_PLANNERS_HOME and GISDSL_VAL are unset. The
planners the venv ships (kairos, LPG, Aries, VAL) are there, as on any machine. Subprocesses
inherit all of it. A test that needs the planners `gisdsl planners install` builds (popf,
optic, tfd, nextflap) asks for them with the `study_planner` fixture, which marks it
`study_planners`.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import platformdirs
import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"

REQUIRE_ENV = "GISDSL_REQUIRE_PLANNERS"
STUDY_MARKER = "study_planners"
# The user's settings a test must not see (each is what a fresh machine does not have).
UNSET = ("GISDSL_PLANNERS_HOME", "GISDSL_VAL")
FOLDERS = ("HOME", "XDG_DATA_HOME", "XDG_CONFIG_HOME", "XDG_CACHE_HOME", "XDG_STATE_HOME")

_saved: dict[str, str | None] = {}
_hermetic: Path | None = None
# Where this machine's installed planners are: its data folder and GISDSL_PLANNERS_HOME, as
# they were before the tests replaced them (filled in by pytest_configure).
_real_planner_env: dict[str, str] = {}


def pytest_configure(config):
    """Replace the user's folders and planner settings, for the whole session (a module or
    session fixture sees the fresh machine too), before any test module imports gisdsl."""
    global _hermetic
    if _hermetic is not None:
        return
    _real_planner_env["XDG_DATA_HOME"] = platformdirs.user_data_dir()
    if os.environ.get("GISDSL_PLANNERS_HOME"):
        _real_planner_env["GISDSL_PLANNERS_HOME"] = os.environ["GISDSL_PLANNERS_HOME"]
    _hermetic = Path(tempfile.mkdtemp(prefix="gisdsl-tests-machine-"))
    config_file = _hermetic / "gisdsl-planners.toml"
    config_file.write_text("")
    for name in (*FOLDERS, "GISDSL_PLANNERS", *UNSET):
        _saved[name] = os.environ.get(name)
    for name in FOLDERS:
        folder = _hermetic / name.lower()
        folder.mkdir()
        os.environ[name] = str(folder)
    os.environ["GISDSL_PLANNERS"] = str(config_file)
    for name in UNSET:
        os.environ.pop(name, None)


def pytest_unconfigure(config):
    global _hermetic
    if _hermetic is None:
        return
    for name, value in _saved.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value
    shutil.rmtree(_hermetic, ignore_errors=True)
    _hermetic = None


def pytest_collection_modifyitems(config, items):
    """A test that asks for `study_planner` is marked `study_planners` (`-m study_planners`
    selects them); the marker written by hand, without the fixture, would see no planner."""
    for item in items:
        asks = "study_planner" in getattr(item, "fixturenames", ())
        if item.get_closest_marker(STUDY_MARKER) and not asks:
            raise pytest.UsageError(f"{item.nodeid}: marked {STUDY_MARKER} without the "
                                    "study_planner fixture; ask for the fixture instead")
        if asks:
            item.add_marker(STUDY_MARKER)


@pytest.fixture(autouse=True)
def _empty_planner_home(tmp_path_factory, monkeypatch):
    """Each test its own empty data folder: what one test installs, the next does not see."""
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path_factory.mktemp("data-home")))


def required_planners() -> set[str]:
    """The planners that must be here (`GISDSL_REQUIRE_PLANNERS=popf,optic`, set by CI)."""
    return {n.strip() for n in os.environ.get(REQUIRE_ENV, "").split(",") if n.strip()}


def need_planner(name: str):
    """The backend `name`, when it is available; otherwise skip the test, or fail it when
    `name` is in GISDSL_REQUIRE_PLANNERS (so CI cannot pass without the planner)."""
    from gisdsl import planners

    try:
        backend = planners.get_backend(name)
        ok, reason = backend.available()
    except planners.UnknownPlanner as exc:
        backend, ok, reason = None, False, str(exc)
    if ok:
        return backend
    message = f"{name} is not available: {reason}"
    if name in required_planners():
        pytest.fail(f"{message} (and {REQUIRE_ENV} requires it)", pytrace=False)
    pytest.skip(message)


@pytest.fixture
def study_planner(_empty_planner_home, monkeypatch):
    """`study_planner("popf")`: the test sees this machine's installed planners (its real
    data folder) and gets the backend; it skips when the planner is not installed, and
    fails instead when GISDSL_REQUIRE_PLANNERS names it."""
    for name, value in _real_planner_env.items():
        monkeypatch.setenv(name, value)
    return need_planner


@pytest.fixture
def examples() -> Path:
    return EXAMPLES


@pytest.fixture
def planners_toml(tmp_path, monkeypatch):
    """`write(text)` puts a planner configuration in place (GISDSL_PLANNERS) and forgets the
    collected backends; the registry is reset again afterwards."""
    from gisdsl import planners

    path = tmp_path / "gisdsl-planners.toml"

    def write(text: str) -> Path:
        path.write_text(text)
        monkeypatch.setenv("GISDSL_PLANNERS", str(path))
        planners.reset()
        return path

    yield write
    monkeypatch.delenv("GISDSL_PLANNERS", raising=False)
    planners.reset()
