"""A backend whose program `gisdsl planners install NAME` built: found through the install
manifest, never on PATH (so the pinned build, and not some other copy, is what runs)."""

from __future__ import annotations

import os
from pathlib import Path

from gisdsl.planners.install import Manifest, install_command, installed, planners_home


class InstalledProgram:
    """Mixin for a ProcessBackend: `install_name` (the recipe) and `program_key` (the key of
    the manifest's paths) say where the program is."""

    install_name: str = ""
    program_key: str = "planner"
    _found: tuple | None = None  # (the install root it was found under, its manifest)

    def manifest(self) -> Manifest | None:
        """The install's manifest. A found one is kept while the install root stays the
        same; a missing one is looked for again each time (it may be installed since)."""
        home = str(planners_home())
        if self._found is not None and self._found[0] == home:
            return self._found[1]
        manifest = installed(self.install_name)
        self._found = (home, manifest) if manifest is not None else None
        return manifest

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
