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




REQUIRE_ENV = "GISDSL_REQUIRE_PLANNERS"


def required_planners() -> set[str]:
    """The planners that must be here (`GISDSL_REQUIRE_PLANNERS=popf,optic`, set by CI)."""
    import os

    return {n.strip() for n in os.environ.get(REQUIRE_ENV, "").split(",") if n.strip()}


def need_planner(name: str):
    """The backend `name`, when it is available; otherwise skip the test, or fail it when
    `name` is in GISDSL_REQUIRE_PLANNERS (so CI cannot pass without the planner)."""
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
def require_planner():
    """`require_planner("popf")` returns the available backend, or skips the test (fails it
    when the name is in GISDSL_REQUIRE_PLANNERS)."""
    return need_planner
