"""External planners run as a command: OPTIC, POPF, TFD, TFLAP, or any binary on PATH.

A command backend is a name and an argument template such as
`["optic", "-N", "{domain}", "{problem}"]`. It is declared in `gisdsl-planners.toml` (in the
current directory, or the file `GISDSL_PLANNERS` names) or registered by a plugin:

    [planners.optic-local]        # `optic` itself is the backend `gisdsl planners install` builds
    command = ["optic", "-N", "{domain}", "{problem}"]
    anytime_command = ["optic", "{domain}", "{problem}"]   # optional: with --anytime
    whole_durations = false       # true: give it the time-scaled PDDL
    numeric_fluents = true
    version = "2.0"               # or version_command = ["optic", "--version"]
    exit_codes = { 10 = "unsolvable" }
    patterns = { unsolvable = "Problem unsolvable", memory = "bad_alloc" }

Placeholders: {domain} {problem} (absolute paths), {timeout} (seconds, e.g. `10` or `2.5`),
{timeout_int} (rounded up), {seed}, {plan} (a file in the run's folder: the plan is read
from it, or from the files it starts, instead of stdout), {workdir}, {memory_mb}.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import tomllib
from functools import lru_cache
from pathlib import Path
from typing import Mapping, Sequence

from gisdsl.diagnostics import Diagnostic
from gisdsl.planners.interface import (STDOUT, Capabilities, PlanFiles, PrepareError,
                                       ProcessBackend)
from gisdsl.planners.results import Reading, Status
from gisdsl.planners.isolate import Finished, last_line

CONFIG_FILE = "gisdsl-planners.toml"
CONFIG_ENV = "GISDSL_PLANNERS"
PLAN_FILE = "plan.txt"
PLACEHOLDERS = ("domain", "problem", "timeout", "timeout_int", "seed", "plan", "workdir",
                "memory_mb")
_PLACEHOLDER_RE = re.compile(r"\{([a-z_]*)\}")
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_.+-]*$")
KEYS = {"command", "anytime_command", "whole_durations", "numeric_fluents", "version",
        "version_command", "exit_codes", "patterns", "description"}


class CommandBackend(ProcessBackend):
    """A planner run as `command` with placeholders filled in; its plan comes from stdout,
    or from the `{plan}` file when the command has one."""

    def __init__(self, name: str, command: Sequence[str], *,
                 anytime_command: Sequence[str] | None = None,
                 whole_durations: bool = False, numeric_fluents: bool = False,
                 version: str | None = None, version_command: Sequence[str] | None = None,
                 exit_codes: Mapping[int, str] | None = None,
                 patterns: Mapping[str, str] | None = None, description: str = "",
                 base_dir: str | os.PathLike | None = None, source: str | None = None):
        if not command:
            raise ValueError(f"planner `{name}`: the command is empty")
        self.name = name
        self.template = tuple(str(a) for a in command)
        self.anytime_template = tuple(str(a) for a in anytime_command) if anytime_command else None
        self.capabilities = Capabilities(whole_durations=bool(whole_durations),
                                         anytime=self.anytime_template is not None,
                                         numeric_fluents=bool(numeric_fluents))
        self._version = version
        self.version_command = tuple(version_command) if version_command else None
        self.exit_codes = {int(k): Status(v) for k, v in (exit_codes or {}).items()}
        self.patterns = {Status(k): re.compile(v, re.MULTILINE) for k, v in (patterns or {}).items()}
        self.description = description or f"external command: {' '.join(self.template)}"
        self.base_dir = Path(base_dir) if base_dir else None
        self.source = source  # where it was declared (for clash messages)
        for template in filter(None, (self.template, self.anytime_template)):
            for arg in template:
                for ph in _PLACEHOLDER_RE.findall(arg):
                    if ph not in PLACEHOLDERS:
                        raise ValueError(f"planner `{name}`: unknown placeholder {{{ph}}} in "
                                         f"{arg!r}; use {', '.join('{' + p + '}' for p in PLACEHOLDERS)}")
        self._exe: str | None | bool = False  # False: not looked up yet

    def executable(self) -> str | None:
        if self._exe is False:
            self._exe = self._find(self.template[0])
        return self._exe

    def _find(self, program: str) -> str | None:
        if "/" in program and self.base_dir is not None and not os.path.isabs(program):
            program = str(self.base_dir / program)
        return shutil.which(program)

    def missing_reason(self) -> str:
        program = self.template[0]
        if "/" in program:
            return f"{program} does not exist or is not executable"
        return f"`{program}` is not on PATH"

    @property
    def version(self) -> str:
        if self._version is None:
            self._version = self._ask_version()
        return self._version

    def _ask_version(self) -> str:
        if not self.version_command or not self.executable():
            return "?"
        try:
            done = subprocess.run(list(self.version_command), capture_output=True, text=True,
                                  timeout=5, start_new_session=True)
        except (OSError, subprocess.TimeoutExpired):
            return "?"
        first = (done.stdout.strip() or done.stderr.strip()).splitlines()
        return first[0].strip() if first else "?"

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb) -> list[str]:
        template = self.anytime_template if anytime and self.anytime_template else self.template
        values = {
            "domain": str(domain.resolve()), "problem": str(problem.resolve()),
            "timeout": f"{timeout:g}", "timeout_int": str(max(1, math.ceil(timeout))),
            "seed": str(seed), "plan": str((workdir / PLAN_FILE).resolve()),
            "workdir": str(workdir.resolve()), "memory_mb": str(memory_mb or 0),
        }
        argv = [_PLACEHOLDER_RE.sub(lambda m: values[m.group(1)], arg) for arg in template]
        exe = self.executable()
        if exe is None:
            raise PrepareError(self.missing_reason())
        argv[0] = exe
        return argv

    def _uses_plan_file(self, anytime: bool) -> bool:
        template = self.anytime_template if anytime and self.anytime_template else self.template
        return any("{plan}" in arg for arg in template)

    def plan_source(self, workdir: Path, anytime: bool) -> PlanFiles:
        return PlanFiles(self._plan_files) if self._uses_plan_file(anytime) else STDOUT

    def _plan_files(self, workdir: Path) -> list[Path]:
        """The files the `{plan}` placeholder names: the ones whose name starts with it, in
        the order written, then the file itself when it holds something (its final word)."""
        exact = workdir / PLAN_FILE
        others = sorted((p for p in workdir.glob(PLAN_FILE + "*") if p.is_file() and p != exact),
                        key=lambda p: (p.stat().st_mtime_ns, p.name))
        return others + ([exact] if exact.is_file() and exact.stat().st_size else [])

    def interpret(self, run: Finished, workdir: Path, timeout: float, anytime: bool) -> Reading:
        code = run.returncode
        mapped = self.exit_codes.get(code)
        if mapped is not None and mapped is not Status.SOLVED:
            return Reading(mapped, message=f"exit code {code} means {mapped.value}")
        plans = self.plans(run, workdir, anytime)
        if plans:
            return Reading(Status.SOLVED, plans,
                           "" if code == 0 else f"a plan, and exit code {code}")
        text = run.stdout + "\n" + run.stderr
        for status, pattern in self.patterns.items():
            if status is not Status.SOLVED and pattern.search(text):
                return Reading(status, message=f"the output matches /{pattern.pattern}/")
        if run.wall_time >= 0.98 * timeout:
            return Reading(Status.TIMEOUT, message=f"no plan after {run.wall_time:.1f} s")
        last = last_line(run.stderr) or last_line(run.stdout)
        if code == 0:
            return Reading(Status.ERROR, message="exited 0 without printing a plan"
                           + (f"; last line: {last}" if last else ""))
        return Reading(Status.CRASHED, message=f"exited with code {code}"
                       + (f": {last}" if last else ""))


# --------------------------------------------------------------------------- configuration

def config_path() -> Path | None:
    """The TOML that declares external planners: $GISDSL_PLANNERS, or ./gisdsl-planners.toml."""
    env = os.environ.get(CONFIG_ENV)
    if env:
        return Path(env)
    local = Path.cwd() / CONFIG_FILE
    return local if local.is_file() else None


def config_backends() -> list[CommandBackend]:
    path = config_path()
    return list(_load_config(str(path), _mtime(path))[0]) if path else []


def config_problems() -> list[Diagnostic]:
    path = config_path()
    return list(_load_config(str(path), _mtime(path))[1]) if path else []


def _mtime(path: Path) -> int | None:
    try:
        return path.stat().st_mtime_ns
    except OSError:
        return None


@lru_cache(maxsize=8)
def _load_config(path_str: str, mtime: int | None) -> tuple[tuple, tuple]:
    path = Path(path_str)
    problems: list[Diagnostic] = []

    def problem(message: str, hint: str | None = None) -> None:
        problems.append(Diagnostic("error", "planner-config", f"{path}: {message}", hint=hint))

    if mtime is None:
        problem("the planner configuration file does not exist",
                hint=f"unset {CONFIG_ENV} or point it at a TOML file")
        return (), tuple(problems)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        problem(f"cannot read it: {exc}")
        return (), tuple(problems)
    table = data.get("planners", {})
    if not isinstance(table, dict):
        problem("`planners` must be a table: [planners.NAME]")
        return (), tuple(problems)
    unknown_top = set(data) - {"planners"}
    if unknown_top:
        problem(f"unknown top-level keys {sorted(unknown_top)}", hint="declare [planners.NAME] tables")
    found: list[CommandBackend] = []
    for name, entry in table.items():
        where = f"[planners.{name}]"
        if not _NAME_RE.match(name):
            problem(f"{where}: a planner name is letters, digits, `_.+-`")
            continue
        if not isinstance(entry, dict):
            problem(f"{where} must be a table")
            continue
        extra = set(entry) - KEYS
        if extra:
            problem(f"{where}: unknown keys {sorted(extra)}", hint=f"known keys: {', '.join(sorted(KEYS))}")
            continue
        command = entry.get("command")
        if not (isinstance(command, list) and command and all(isinstance(a, str) for a in command)):
            problem(f"{where}: `command` must be a non-empty list of strings",
                    hint='command = ["optic", "{domain}", "{problem}"]')
            continue
        try:
            found.append(CommandBackend(
                name, command,
                anytime_command=entry.get("anytime_command"),
                whole_durations=bool(entry.get("whole_durations", False)),
                numeric_fluents=bool(entry.get("numeric_fluents", False)),
                version=str(entry["version"]) if "version" in entry else None,
                version_command=entry.get("version_command"),
                exit_codes={int(k): v for k, v in entry.get("exit_codes", {}).items()},
                patterns=entry.get("patterns", {}),
                description=str(entry.get("description", "")),
                base_dir=path.parent, source=str(path)))
        except (ValueError, TypeError, re.error) as exc:
            problem(f"{where}: {exc}", hint="statuses: " + ", ".join(s.value for s in Status))
    return tuple(found), tuple(problems)


__all__ = ["CommandBackend", "config_path", "config_backends", "config_problems",
           "CONFIG_FILE", "CONFIG_ENV"]
