"""The planners gisdsl ships with, registered through the same hook as any plugin.

- `kairos` (the default): the native binary of kairos-planner.
- `lpg`: the static LPG-td 1.4 binary inside up-lpg, run directly (its unified-planning
  wrapper misreads LPG's `[1.0000])` plan lines).
- `aries`: the up-aries server binary in its `solve` mode, on the time-scaled PDDL (Aries
  takes only whole-number durations), converted to unified-planning's protobuf first.
- `popf`, `optic` (planners/popf.py): built from pinned sources by `gisdsl planners install`.
- every `[planners.NAME]` of gisdsl-planners.toml, as an external command.

Measured on GPP problems, see docs/planners.md.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path

from gisdsl.hooks import hookimpl
from gisdsl.planners.interface import Capabilities, PrepareError, ProcessBackend, read_plan
from gisdsl.planners.results import Reading, SolveResult, Status
from gisdsl.planners.command import config_backends
from gisdsl.planners.isolate import Finished, last_line
from gisdsl.planners.packaged import (CachedLookup, dist_version, executable_file, first_line,
                                      package_dir)
from gisdsl.planners.plans import Plan
from gisdsl.planners.validate import pddl_reader, up_lock


# --------------------------------------------------------------------------- kairos

KAIROS_EXIT = {
    10: (Status.UNSOLVABLE, "kairos proved that no plan exists"),
    11: (Status.TIMEOUT, "kairos ran out of time"),
    12: (Status.MEMORY, "kairos ran out of memory"),
    13: (Status.ERROR, "kairos does not support a feature of this PDDL"),
    14: (Status.ERROR, "kairos gave up: no plan found, and none of its engines could prove "
                       "that there is none"),
    2: (Status.ERROR, "kairos rejects the input"),
    1: (Status.CRASHED, "kairos had an internal error"),
}


class KairosBackend(CachedLookup, ProcessBackend):
    """`kairos DOMAIN PROBLEM --timeout S --no-anytime --threads 1 --seed N`."""

    name = "kairos"
    capabilities = Capabilities(whole_durations=False, anytime=True, numeric_fluents=True)
    description = "Kairos temporal/numeric planner (kairos-planner), native binary"

    def __init__(self, threads: int = 1):
        self.threads = threads

    def locate(self) -> str | None:
        beside = executable_file(Path(sys.executable).parent / "kairos")
        if beside:
            return beside
        on_path = shutil.which("kairos")
        if on_path:
            return on_path
        try:  # the script the wheel installed, wherever its scripts folder is
            dist = importlib.metadata.distribution("kairos-planner")
            for file in dist.files or ():
                if file.name == "kairos" and "bin" in file.parts:
                    found = executable_file(dist.locate_file(file))
                    if found:
                        return found
        except importlib.metadata.PackageNotFoundError:
            pass
        return None

    def missing_reason(self) -> str:
        if dist_version("kairos-planner") is None:
            return "kairos-planner is not installed (pip install kairos-planner)"
        return "the kairos binary is neither beside the Python interpreter nor on PATH"

    def ask_version(self) -> str:
        try:
            done = subprocess.run([self.executable(), "--version"], capture_output=True,
                                  text=True, timeout=10)
            m = re.search(r"(\d+\.\d+[\w.]*)", done.stdout)
            if m:
                return m.group(1)
        except (OSError, subprocess.SubprocessError):
            pass
        return dist_version("kairos-planner") or "?"

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        argv = [self.executable(), str(domain), str(problem), "--timeout", f"{timeout:g}",
                "--anytime" if anytime else "--no-anytime", "--threads", str(self.threads),
                "--seed", str(seed)]
        if memory_mb:
            argv += ["--memory", str(int(memory_mb))]
        return argv

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        if run.returncode == 0:
            plan = read_plan(run.stdout)
            if plan is None and not re.search(r"^;\s*makespan\s*=\s*0", run.stdout, re.MULTILINE):
                return Reading(Status.ERROR, None, "kairos exited 0 without a plan")
            return Reading(Status.SOLVED, plan if plan is not None else Plan(()))
        status, message = KAIROS_EXIT.get(run.returncode, (Status.CRASHED, "kairos failed"))
        detail = _kairos_reason(run.stderr)
        message = f"{message} (exit {run.returncode})" + (f": {detail}" if detail else "")
        if status is Status.TIMEOUT and anytime:  # anytime: the best plan so far still counts
            plan = read_plan(run.stdout)
            if plan is not None:
                return Reading(Status.SOLVED, plan, "the best plan when the time ran out")
        return Reading(status, None, message)


def _kairos_reason(stderr: str) -> str:
    for line in stderr.splitlines():
        line = line.strip()
        if line.startswith(("error:", "note:")):
            return line[:300]
    return first_line(stderr)[:300]


# --------------------------------------------------------------------------- lpg

# Measured (LPG-td 1.4, up-lpg 0.1.3): with predicates of more than 8 arguments (the
# activation rules of joins of 4 or 5 parents) it segfaulted on examples/grippers_extended.gis,
# hence `max_arguments` and the partial joins. With 8 arguments at most it still segfaults,
# within 0.1 s, on sites a little bigger than the grippers: every compiled domain declares
# the collaboration family (the 11-parameter `collaborate`, the 8-argument
# `process_step_collaboration`), and with those a site of 46 objects ran, one more object of
# any type (unused) crashed it, and a small site (21 objects) crashed with 10 more. Without
# the collaboration family's action and predicate, 20 more objects did not crash it; removing
# any one action alone did not help. So: the size of the site together with the wide
# declarations, not an arity or a collaboration step alone (docs/planners.md).
LPG_SAFE_ARITY = 8


def max_predicate_arity(domain_text: str) -> int:
    """The largest number of parameters of a predicate declared in the domain."""
    text = re.sub(r";[^\n]*", "", domain_text)
    start = text.lower().find("(:predicates")
    if start < 0:
        return 0
    depth, end = 0, start
    for end in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[end], 0)
        if depth == 0:
            break
    block = text[start + len("(:predicates"):end]
    return max((len(re.findall(r"\?[^\s()]+", decl)) for decl in re.findall(r"\(([^()]*)\)", block)),
               default=0)


def max_action_parameters(domain_text: str) -> int:
    """The largest number of parameters of an action of the domain."""
    text = re.sub(r";[^\n]*", "", domain_text)
    return max((len(re.findall(r"\?[^\s()]+", params)) for params in
                re.findall(r":parameters\s*\(([^()]*)\)", text, re.IGNORECASE)), default=0)


def count_objects(problem_text: str) -> int:
    """How many objects a problem declares in its `(:objects ...)`."""
    text = re.sub(r";[^\n]*", "", problem_text)
    m = re.search(r"\(:objects([^()]*)\)", text, re.IGNORECASE)
    if not m:
        return 0
    return len([w for w in re.sub(r"-\s*[^\s()]+", " ", m.group(1)).split() if w])


def lpg_segfault_cause(domain_text: str, problem_text: str) -> str:
    """What is known about an LPG-td segfault on these files, honestly (see the measurements
    above LPG_SAFE_ARITY)."""
    arity = max_predicate_arity(domain_text)
    params = max_action_parameters(domain_text)
    objects = count_objects(problem_text)
    shape = (f"this domain has predicates of up to {arity} arguments and actions of up to "
             f"{params} parameters, and the problem {objects} objects")
    if arity > LPG_SAFE_ARITY:
        parents = (arity - 2) // 2
        return (f"{shape}; a predicate of {arity} arguments (the activation rule of a step with "
                f"{parents} parents) is wider than LPG-td reads: compile with --max-join 3 "
                f"(docs/planners.md)")
    return (f"{shape}; LPG-td 1.4 was seen to segfault at once on sites of more than a few "
            f"dozen objects when the domain has the wide collaboration family (11 parameters, "
            f"8 arguments; every compiled domain has it): likely the size of the site with "
            f"those wide declarations, not a collaboration step as such; use kairos "
            f"(docs/planners.md)")


class LpgBackend(CachedLookup, ProcessBackend):
    """`lpg -o DOMAIN -f PROBLEM -n 1 -seed N -cputime T -out plan.txt` (up-lpg's binary)."""

    name = "lpg"
    capabilities = Capabilities(whole_durations=False, anytime=True, numeric_fluents=True,
                                max_arguments=LPG_SAFE_ARITY)
    description = "LPG-td 1.4 (the static binary shipped by up-lpg), run directly"
    plan_file = "plan.txt"

    def locate(self) -> str | None:
        folder = package_dir("up_lpg")
        found = executable_file(folder / "lpg") if folder else None
        return found or shutil.which("lpg-td")

    def missing_reason(self) -> str:
        if package_dir("up_lpg") is None:
            return "up-lpg is not installed (pip install up-lpg), and no lpg-td on PATH"
        return "the lpg binary inside up_lpg is missing or not executable"

    def ask_version(self) -> str:
        text = ""
        try:
            done = subprocess.run([self.executable()], capture_output=True, text=True, timeout=10)
            text = done.stdout + done.stderr
        except (OSError, subprocess.SubprocessError):
            pass
        m = re.search(r"LPG-td-([\d.]+)", text)
        wrapper = dist_version("up-lpg")
        version = f"LPG-td {m.group(1)}" if m else "LPG-td"
        return version + (f" (up-lpg {wrapper})" if wrapper else "")

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        return [self.executable(), "-o", str(domain), "-f", str(problem),
                "-n", "1000" if anytime else "1", "-seed", str(seed),
                "-cputime", f"{timeout:g}", "-out", self.plan_file]

    def solve(self, domain_path, problem_path, timeout, seed, workdir, *, anytime=False,
              memory_mb=None) -> SolveResult:
        result = super().solve(domain_path, problem_path, timeout, seed, workdir,
                               anytime=anytime, memory_mb=memory_mb)
        if result.status is Status.CRASHED and "SIGSEGV" in result.message:
            result = result.with_plan(None, message=result.message + "; " + lpg_segfault_cause(
                Path(domain_path).read_text(errors="replace"),
                Path(problem_path).read_text(errors="replace")))
        return result

    def _best_plan_text(self, workdir: Path) -> str:
        # -out FILE: FILE holds the last plan, FILE_K.SOL the K-th (each better than the last)
        numbered = []
        for p in workdir.glob(self.plan_file + "_*.SOL"):
            m = re.search(r"_(\d+)\.SOL$", p.name)
            if m:
                numbered.append((int(m.group(1)), p))
        if numbered:
            return max(numbered)[1].read_text(errors="replace")
        exact = workdir / self.plan_file
        return exact.read_text(errors="replace") if exact.is_file() else ""

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        out = run.stdout + "\n" + run.stderr
        text = self._best_plan_text(Path(workdir))
        if "no solution" not in text:
            plan = read_plan(text)
            if plan is not None:
                return Reading(Status.SOLVED, plan)
        if "Goals of the planning problem can not be reached" in out:
            return Reading(Status.UNSOLVABLE, None,
                           "LPG: the goals cannot be reached (relaxed reachability)")
        if "Max time exceeded" in out:
            return Reading(Status.TIMEOUT, None, "LPG: max time exceeded (-cputime)")
        if "Problem size too large" in out:
            return Reading(Status.ERROR, None, "LPG: problem size too large for its compiled-in "
                           "limits (MAX_PLAN_LENGTH)")
        if re.search(r"syntax error|parse error|undeclared|unknown", out, re.IGNORECASE):
            line = next(ln for ln in out.splitlines()
                        if re.search(r"syntax error|parse error|undeclared|unknown", ln, re.I))
            return Reading(Status.ERROR, None, f"LPG rejects the input: {line.strip()[:200]}")
        if "search limit exceeded" in out:
            return Reading(Status.ERROR, None, "LPG gave up after its restarts without a plan")
        if run.returncode == 0:
            return Reading(Status.ERROR, None, "LPG exited 0 without a plan")
        return Reading(Status.CRASHED, None, f"LPG exited with code {run.returncode}: "
                       f"{last_line(out)}")


# --------------------------------------------------------------------------- aries

_ARIES_BINARIES = {
    ("Linux", "x86_64"): "up-aries_linux_amd64",
    ("Linux", "aarch64"): "up-aries_linux_arm64",
    ("Darwin", "x86_64"): "up-aries_macos_amd64",
    ("Darwin", "arm64"): "up-aries_macos_arm64",
}
_ARIES_STATUS = {
    "SOLVED_SATISFICING": (Status.SOLVED, ""),
    "SOLVED_OPTIMALLY": (Status.SOLVED, "optimal"),
    "UNSOLVABLE_PROVEN": (Status.UNSOLVABLE, "Aries proved that no plan exists"),
    "UNSOLVABLE_INCOMPLETELY": (Status.ERROR, "Aries gave up without a plan"),
    "TIMEOUT": (Status.TIMEOUT, "Aries ran out of time"),
    "MEMOUT": (Status.MEMORY, "Aries ran out of memory"),
    "UNSUPPORTED_PROBLEM": (Status.ERROR, "Aries does not support this problem"),
    "INTERNAL_ERROR": (Status.CRASHED, "Aries had an internal error"),
}


class AriesBackend(CachedLookup, ProcessBackend):
    """The up-aries binary: `up-aries solve --timeout T problem.bin`, where problem.bin is
    the time-scaled PDDL read by unified-planning and written as its protobuf. Aries has no
    seed option, and runs several search strategies in parallel threads."""

    name = "aries"
    # Measured (up-aries 0.5.0): a domain with `travel_time` (a numeric fluent, which
    # unified-planning reads as real-valued) fails with "Real types are not supported", even
    # on the time-scaled PDDL; run_task does not start it on such a domain.
    capabilities = Capabilities(whole_durations=True, anytime=False, numeric_fluents=False)
    description = ("Aries (up-aries), lifted constraint-based planner; whole-number "
                   "durations only, so it plans on the time-scaled PDDL")

    def locate(self) -> str | None:
        folder = package_dir("up_aries")
        binary = _ARIES_BINARIES.get((platform.system(), platform.machine()))
        if folder is None or binary is None:
            return None
        return executable_file(folder / "bin" / binary)

    def missing_reason(self) -> str:
        if package_dir("up_aries") is None:
            return "up-aries is not installed (pip install up-aries)"
        if (platform.system(), platform.machine()) not in _ARIES_BINARIES:
            return f"up-aries has no binary for {platform.system()} {platform.machine()}"
        return "the up-aries binary is missing or not executable"

    def ask_version(self) -> str:
        return dist_version("up-aries") or "?"

    def prepare(self, domain: Path, problem: Path, workdir: Path) -> tuple[Path, Path]:
        out = workdir / "problem.upp"
        try:
            with up_lock:
                from unified_planning.grpc.proto_writer import ProtobufWriter

                up_problem = pddl_reader().parse_problem(str(domain), str(problem))
                out.write_bytes(ProtobufWriter().convert(up_problem).SerializeToString())
        except Exception as exc:
            raise PrepareError(f"unified-planning cannot convert the PDDL for Aries: "
                               f"{type(exc).__name__}: {str(exc)[:300]}") from exc
        return out, problem

    def warm_up(self) -> None:
        with up_lock:
            import unified_planning.grpc.proto_writer  # noqa: F401

            pddl_reader()

    def solve(self, domain_path, problem_path, timeout, seed, workdir, *, anytime=False,
              memory_mb=None) -> SolveResult:
        # The conversion to protobuf is part of running Aries on PDDL: it counts in the wall
        # time (the one-off import of unified-planning does not).
        if self.available()[0]:
            try:
                self.warm_up()
            except Exception:  # a broken unified-planning shows up in prepare()
                pass
        return super().solve(domain_path, problem_path, timeout, seed, workdir,
                             anytime=anytime, memory_mb=memory_mb)

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        return [self.executable(), "-l", "error", "solve", "--timeout", f"{timeout:g}",
                str(domain)]

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        found = re.findall(r"\(([A-Z_]+)\)\s*$", run.stdout, re.MULTILINE)
        verdict = next((f for f in reversed(found) if f in _ARIES_STATUS), None)
        if verdict is None:
            error = first_line(run.stderr)
            if "panicked" in run.stderr:
                return Reading(Status.CRASHED, None, f"Aries panicked: {error[:300]}")
            if error.startswith("Error"):
                causes = _aries_causes(run.stderr)
                detail = error + (f" ({'; '.join(c[:200] for c in causes)})" if causes else "")
                hint = _aries_hint(run.stderr)
                return Reading(Status.ERROR, None, detail + (f"; {hint}" if hint else ""))
            return Reading(Status.CRASHED, None, f"Aries exited with code {run.returncode}"
                           + (f": {error[:300]}" if error else ""))
        status, message = _ARIES_STATUS[verdict]
        if status is Status.SOLVED:
            plan = read_plan(run.stdout)
            if plan is None:
                return Reading(Status.ERROR, None, "Aries reports a plan but printed none")
            return Reading(Status.SOLVED, plan, message)
        return Reading(status, None, message)


def _aries_causes(stderr: str) -> list[str]:
    """The lines of anyhow's "Caused by:" block (numbered `0: ...` or a single line), without
    the stack backtrace; the first and the last are kept when there are more."""
    block = stderr.split("Caused by:", 1)
    if len(block) < 2:
        return []
    lines = []
    for line in block[1].splitlines():
        line = line.strip()
        if line.startswith("Stack backtrace"):
            break
        if line:
            lines.append(re.sub(r"^\d+:\s*", "", line))
    return lines if len(lines) <= 2 else [lines[0], lines[-1]]


def _aries_hint(stderr: str) -> str:
    """Why Aries rejects the input, when it is one of the two causes measured: a duration
    that is not a whole number, or a numeric fluent (unified-planning reads them as real)."""
    if "Setting duration" in stderr and "Real" in stderr:
        return "Aries takes only whole-number durations: use a time scale (--time-scale)"
    if "Real types are not supported" in stderr:
        return ("Aries does not plan with real-valued numeric fluents (a site's travel block); "
                "use kairos or lpg")
    return ""


# --------------------------------------------------------------------------- registration

# The backends of `gisdsl planners install`, each in its own module, imported one at a time:
# one that fails to import (a bug, a broken install) leaves the others and the shipped ones.
INSTALLABLE = (("gisdsl.planners.popf", ("PopfBackend", "OpticBackend")),
               ("gisdsl.planners.tfd", ("TfdBackend",)),
               ("gisdsl.planners.nextflap", ("NextflapBackend",)))


class BrokenBuiltin(ImportError):
    """Built-in planner modules that failed to import, each with its error."""


def builtin_backends() -> list[ProcessBackend]:
    """The shipped backends, then the ones `gisdsl planners install` builds (listed whether
    installed or not, so that `gisdsl planners` says how to install them). `BrokenBuiltin`
    names the modules that failed to import (`.found` holds the backends that did)."""
    found: list[ProcessBackend] = [KairosBackend(), LpgBackend(), AriesBackend()]
    broken = []
    for module, names in INSTALLABLE:
        try:
            loaded = importlib.import_module(module)
        except Exception as exc:  # noqa: BLE001 - reported as planner-broken, never fatal
            broken.append(f"{module} ({', '.join(names)}): {type(exc).__name__}: {exc}")
            continue
        found += [getattr(loaded, name)() for name in names]
    if broken:
        error = BrokenBuiltin("built-in planner modules failed to import: " + "; ".join(broken))
        error.found = found
        raise error
    return found


@hookimpl
def gisdsl_planner_backends(register) -> None:
    """Registers every backend that loaded, then says which ones did not (`collect` keeps
    what was registered before a hook raised, and reports the error as planner-broken)."""
    try:
        shipped, broken = builtin_backends(), None
    except BrokenBuiltin as exc:
        shipped, broken = exc.found, exc
    for backend in [*shipped, *config_backends()]:
        register(backend)
    if broken is not None:
        raise broken


__all__ = ["KairosBackend", "LpgBackend", "AriesBackend", "builtin_backends",
           "max_predicate_arity", "max_action_parameters", "count_objects", "lpg_segfault_cause"]
