"""A backend whose program `gisdsl planners install NAME` built: found through the install
manifest, never on PATH (so the pinned build, and not some other copy, is what runs)."""

from __future__ import annotations

import os
from pathlib import Path

from gisdsl.planners.install import Manifest, install_command, installed


class InstalledProgram:
    """Mixin for a ProcessBackend: `install_name` (the recipe) and `program_key` (the key of
    the manifest's paths) say where the program is; `manifest()` is read once per backend
    object (`planners.reset()` makes new objects after an install)."""

    install_name: str = ""
    program_key: str = "planner"
    _manifest: Manifest | None | bool = False

    def manifest(self) -> Manifest | None:
        if self._manifest is False:
            self._manifest = installed(self.install_name)
        return self._manifest

    def installed_path(self, key: str) -> Path | None:
        manifest = self.manifest()
        if manifest is None or key not in manifest.paths:
            return None
        return Path(manifest.paths[key])

    def executable(self) -> str | None:
        path = self.installed_path(self.program_key)
        if path is None or not path.is_file() or not os.access(path, os.X_OK):
            return None
        return str(path)

    def missing_reason(self) -> str:
        return f"not installed: run `{install_command(self.install_name)}`"

    @property
    def version(self) -> str:
        manifest = self.manifest()
        if manifest is None:
            return "?"
        return f"{manifest.repository}@{manifest.commit[:12]} (gisdsl build r{manifest.recipe_version})"
