"""Fixtures of the planner tests: hand-written GPP PDDL. (Fake planners declared in a
throw-away gisdsl-planners.toml, and the installed study planners, are fixtures of
tests/conftest.py: `planners_toml`, `study_planner`.)"""

from __future__ import annotations

from pathlib import Path

import pytest

from planner_testkit import FIXTURES, read


@pytest.fixture
def domain_text() -> str:
    return read("gpp-domain.pddl")


@pytest.fixture
def fixtures() -> Path:
    return FIXTURES
