"""Shared test fixtures: paths of the examples, and a throw-away planner configuration."""

from __future__ import annotations

from pathlib import Path

import pytest

from gisdsl import planners

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


@pytest.fixture
def examples() -> Path:
    return EXAMPLES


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
