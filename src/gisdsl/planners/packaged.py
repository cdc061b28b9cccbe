"""Finding a planner that a Python package ships (up-lpg, up-aries, kairos-planner): its
folder, version and executable, looked up without importing the package (up_lpg imports
unified-planning, which takes a second), and once per backend object."""

from __future__ import annotations

import importlib.metadata
import importlib.util
import os
from pathlib import Path


def package_dir(name: str) -> Path | None:
    """A package's folder without importing it (up_lpg imports unified-planning: slow)."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0])


def dist_version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def executable_file(path: Path | str | None) -> str | None:
    if path is None:
        return None
    path = Path(path)
    return str(path) if path.is_file() and os.access(path, os.X_OK) else None


def first_line(text: str) -> str:
    return next((line.strip() for line in text.splitlines() if line.strip()), "")


class CachedLookup:
    """Look the executable and version up once per backend object."""

    _exe: str | None | bool = False
    _version_text: str | None = None

    def executable(self) -> str | None:
        if self._exe is False:
            self._exe = self.locate()
        return self._exe

    def locate(self) -> str | None:  # pragma: no cover - every backend defines it
        return None

    @property
    def version(self) -> str:
        if self._version_text is None:
            self._version_text = self.ask_version() if self.executable() else "?"
        return self._version_text

    def ask_version(self) -> str:
        return "?"
