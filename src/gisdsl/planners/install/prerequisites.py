"""Checking a recipe's system prerequisites before anything is compiled, and saying in one
command how to install the missing ones."""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path
from typing import Iterable

from gisdsl.planners.install.recipe import (HEADER, LIBRARY, PROGRAM, PYTHON_MODULE,
                                            Prerequisite)


def compiler() -> str:
    """The C++ compiler the builds use: $CXX, else g++."""
    return os.environ.get("CXX") or "g++"


@lru_cache(maxsize=8)
def include_dirs(cxx: str) -> tuple[Path, ...]:
    """The compiler's header search folders, as `cxx -E -v` lists them (CPATH included)."""
    if not shutil.which(cxx):
        return ()
    try:
        done = subprocess.run([cxx, "-E", "-x", "c++", "-", "-v"], input="", text=True,
                              capture_output=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return ()
    m = re.search(r"#include <\.\.\.> search starts here:\n(.*?)End of search list",
                  done.stderr, re.DOTALL)
    quoted = re.search(r'#include "\.\.\." search starts here:\n(.*?)#include <', done.stderr,
                       re.DOTALL)
    lines = (quoted.group(1).splitlines() if quoted else []) + (m.group(1).splitlines() if m else [])
    return tuple(Path(line.strip().split(" (")[0]) for line in lines if line.strip())


def _header_found(name: str) -> bool:
    return any((folder / name).is_file() for folder in include_dirs(compiler()))


def _library_found(name: str) -> bool:
    cxx = compiler()
    if not shutil.which(cxx):
        return False
    for suffix in (".so", ".a"):
        try:
            done = subprocess.run([cxx, f"-print-file-name=lib{name}{suffix}"], text=True,
                                  capture_output=True, timeout=30)
        except (OSError, subprocess.SubprocessError):
            return False
        found = done.stdout.strip()
        if os.path.isabs(found) and os.path.exists(found):
            return True
    return False


def is_present(prerequisite: Prerequisite) -> bool:
    if prerequisite.what == PROGRAM:
        return shutil.which(prerequisite.check) is not None
    if prerequisite.what == HEADER:
        return _header_found(prerequisite.check)
    if prerequisite.what == LIBRARY:
        return _library_found(prerequisite.check)
    if prerequisite.what == PYTHON_MODULE:
        try:
            return importlib.util.find_spec(prerequisite.check) is not None
        except (ImportError, ValueError):
            return False
    return False  # pragma: no cover - the attrs validator refuses other kinds


def missing(prerequisites: Iterable[Prerequisite]) -> list[Prerequisite]:
    """The prerequisites that are not here, each once, in the order given."""
    seen, out = set(), []
    for p in prerequisites:
        key = (p.what, p.check)
        if key in seen:
            continue
        seen.add(key)
        if not is_present(p):
            out.append(p)
    return out


def _unique(items: Iterable[str]) -> list[str]:
    return list(dict.fromkeys(items))


def install_commands(absent: list[Prerequisite]) -> dict[str, str]:
    """The one command per system that installs every missing prerequisite it knows a
    package for: {"debian": "sudo apt-get install -y ...", "fedora": "sudo dnf ..."}."""
    sudo = "" if hasattr(os, "geteuid") and os.geteuid() == 0 else "sudo "
    commands = {}
    debian = _unique(pkg for p in absent for pkg in p.debian)
    fedora = _unique(pkg for p in absent for pkg in p.fedora)
    if debian:
        commands["debian"] = f"{sudo}apt-get install -y {' '.join(debian)}"
    if fedora:
        commands["fedora"] = f"{sudo}dnf install -y {' '.join(fedora)}"
    return commands


def missing_message(absent: list[Prerequisite], needed_by: dict) -> str:
    """What is missing, for which planner, and the command(s) that install it all."""
    lines = ["missing system prerequisites (nothing was compiled):"]
    for p in absent:
        who = ", ".join(needed_by.get((p.what, p.check), ()))
        note = f"; {p.note}" if p.note else ""
        lines.append(f"  - {p.describe()}" + (f" (for {who})" if who else "") + note)
    commands = install_commands(absent)
    if "debian" in commands:
        lines.append(f"install them on Debian/Ubuntu with:\n  {commands['debian']}")
    if "fedora" in commands:
        lines.append(f"on Fedora:\n  {commands['fedora']}")
    unpackaged = [p for p in absent if not p.debian and not p.fedora]
    if unpackaged and not commands:
        lines.append("no system package is known for these; see docs/planners.md")
    return "\n".join(lines)
