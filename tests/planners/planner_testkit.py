"""Helpers of the planner tests: fixture paths, fake planners, TOML entries."""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
FIXTURES = HERE / "fixtures"
FAKE = HERE / "fake_planners" / "fake_planner.py"


def read(name: str) -> str:
    return (FIXTURES / name).read_text()


def fake_command(mode: str, *args: str) -> list[str]:
    return [sys.executable, str(FAKE), mode, *args]


def toml_entry(name: str, command: list[str], **extra) -> str:
    lines = [f"[planners.{name}]", f"command = {json.dumps(command)}"]
    for key, value in extra.items():
        if isinstance(value, dict):
            inner = ", ".join(f"{json.dumps(str(k))} = {json.dumps(v)}" for k, v in value.items())
            lines.append(f"{key} = {{ {inner} }}")
        else:
            lines.append(f"{key} = {json.dumps(value)}")
    return "\n".join(lines) + "\n"
