"""Where installed planners live, and the manifest that says what each one is.

An installed planner is a folder `<root>/<name>/` holding its files and `manifest.json`.
The root is `$GISDSL_PLANNERS_HOME` when set, else the per-user data folder
(platformdirs: `~/.local/share/gisdsl/planners` on Linux). An install elsewhere
(`--prefix DIR`) leaves a pointer `<root>/<name>.location` (one line: the folder) so that
it is found all the same; `gisdsl planners remove` removes both.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import attrs

HOME_ENV = "GISDSL_PLANNERS_HOME"
MANIFEST = "manifest.json"
FORMAT = 1


def planners_home() -> Path:
    """The folder that holds installed planners (or pointers to them)."""
    env = os.environ.get(HOME_ENV)
    if env:
        return Path(env).expanduser()
    import platformdirs

    return Path(platformdirs.user_data_dir("gisdsl", appauthor=False)) / "planners"


def pointer_file(name: str, home: Path | None = None) -> Path:
    return (home or planners_home()) / f"{name}.location"


def install_folder(name: str, home: Path | None = None) -> Path:
    """Where `name` is installed: the folder a pointer names, else `<root>/<name>`."""
    home = home or planners_home()
    pointer = pointer_file(name, home)
    if pointer.is_file():
        try:
            text = pointer.read_text().strip()
        except OSError:
            text = ""
        if text:
            return Path(text)
    return home / name


@attrs.frozen
class Manifest:
    """What was installed, from what, and how. `paths` are absolute (the JSON keeps them
    relative to `folder`, so an install folder can be moved as a whole)."""

    name: str
    folder: Path
    repository: str
    ref: str
    commit: str
    archive: str
    archive_sha256: str
    tree_sha256: str
    license: str
    recipe_version: int
    paths: dict
    compiler: str = ""
    compiler_version: str = ""
    flags: dict = attrs.field(factory=dict)
    patches: tuple = ()
    build_seconds: float = 0.0  # wall time
    build_cpu_seconds: float = 0.0  # CPU time of the compile (load-independent)
    jobs: int = 0
    installed_at: str = ""
    source: str = ""
    verified_by: str = ""
    gisdsl_version: str = ""
    python: str = ""

    def to_json(self) -> dict:
        data = attrs.asdict(self, recurse=False)
        data["format"] = FORMAT
        data["folder"] = str(self.folder)
        data["paths"] = {k: os.path.relpath(v, self.folder) for k, v in self.paths.items()}
        data["patches"] = list(self.patches)
        return data

    @classmethod
    def from_json(cls, data: dict, folder: Path) -> "Manifest":
        fields = {a.name for a in attrs.fields(cls)}
        kept = {k: v for k, v in data.items() if k in fields}
        kept["folder"] = folder
        kept["paths"] = {k: (folder / v).resolve() for k, v in data.get("paths", {}).items()}
        kept["patches"] = tuple(data.get("patches", ()))
        return cls(**kept)

    def write(self, folder: Path | None = None) -> Path:
        target = (folder or self.folder) / MANIFEST
        target.write_text(json.dumps(self.to_json(), indent=2, sort_keys=True) + "\n")
        return target

    def matches(self, pin, recipe_version: int) -> bool:
        """Whether this install is of that pin by that recipe revision (then a rebuild
        would make the same thing)."""
        return (self.commit == pin.commit and self.tree_sha256 == pin.tree_sha256
                and self.recipe_version == recipe_version)

    def missing_files(self) -> list[str]:
        return [k for k, p in self.paths.items() if not Path(p).exists()]


def read_manifest(folder: Path) -> Manifest | None:
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or not data.get("name"):
        return None
    try:
        return Manifest.from_json(data, folder)
    except (TypeError, ValueError):
        return None


def installed(name: str) -> Manifest | None:
    """The manifest of an installed planner, or None when `name` is not installed (or its
    install is broken: a file it lists is gone)."""
    manifest = read_manifest(install_folder(name))
    if manifest is None or manifest.name != name or manifest.missing_files():
        return None
    return manifest


__all__ = ["Manifest", "installed", "planners_home", "install_folder", "pointer_file",
           "read_manifest", "HOME_ENV", "MANIFEST"]
