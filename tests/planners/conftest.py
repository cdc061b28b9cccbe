"""Fixtures of the planner tests: hand-written GPP PDDL, and fake planners declared in a
throw-away gisdsl-planners.toml."""

from __future__ import annotations

from pathlib import Path

import pytest

from gisdsl import planners
from planner_testkit import FIXTURES, read


@pytest.fixture
def domain_text() -> str:
    return read("gpp-domain.pddl")


@pytest.fixture
def fixtures() -> Path:
    return FIXTURES


@pytest.fixture
def planners_toml(tmp_path, monkeypatch):
    """`write(text)` puts a planner configuration in place (GISDSL_PLANNERS) and forgets the
    collected backends; the registry is reset again afterwards."""
    path = tmp_path / "gisdsl-planners.toml"

    def write(text: str) -> Path:
        path.write_text(text)
        monkeypatch.setenv("GISDSL_PLANNERS", str(path))
        planners.reset()
        return path

    yield write
    monkeypatch.delenv("GISDSL_PLANNERS", raising=False)
    planners.reset()
