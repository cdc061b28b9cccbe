"""`gisdsl planners install NAME...` and `gisdsl planners remove NAME`: build the published
study's planners from their pinned sources (see gisdsl.planners.install).

Exit codes of `install`: 0 every planner installed (or already there), 1 a build failed
(its log is kept, nothing half-installed), 2 refused before building (an unknown name, a
missing prerequisite, a source that cannot be found or does not match its pin).
"""

from __future__ import annotations

import os
import sys
import time

import click

from gisdsl.cli.output import console, fail, guarded, json_option, print_json

EXIT_BUILD_FAILED = 1


class _Stages:
    """The progress display: a live line per planner naming its stage on a terminal, one
    plain line per stage otherwise (CI logs)."""

    def __init__(self, quiet: bool):
        self.err = console(stderr=True)
        self.live = self.err.is_terminal and not quiet
        self.quiet = quiet
        self.progress = None
        self.tasks: dict[str, int] = {}
        self.stage_of: dict[str, str] = {}
        self.started: dict[str, float] = {}
        self.quarter_of: dict[tuple[str, str], int] = {}

    def __enter__(self):
        if self.live:
            from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

            self.progress = Progress(SpinnerColumn(), TextColumn("[bold]{task.fields[name]}[/]"),
                                     TextColumn("{task.description}"), TimeElapsedColumn(),
                                     console=self.err, transient=False)
            self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        if self.progress is not None:
            self.progress.__exit__(*exc)

    def __call__(self, name: str, stage: str | None, detail: str | None = None) -> None:
        if stage is not None:
            self.stage_of[name] = stage
        stage = self.stage_of.get(name, "")
        text = stage + (f" [{detail}]" if detail else "")
        if self.progress is not None:
            if name not in self.tasks:
                self.tasks[name] = self.progress.add_task(text, name=name, total=None)
            self.progress.update(self.tasks[name], description=text)
        elif not self.quiet:
            if detail is not None:  # a plain log gets a line per quarter of the compile
                quarter = _quarter(detail)
                if quarter is None or quarter <= self.quarter_of.get((name, stage), 0):
                    return
                self.quarter_of[(name, stage)] = quarter
            self.started.setdefault(name, time.monotonic())
            elapsed = time.monotonic() - self.started[name]
            click.echo(f"{name}: {text} ({elapsed:.0f} s)", err=True)

    def done(self, name: str, text: str) -> None:
        if self.progress is not None and name in self.tasks:
            self.progress.update(self.tasks[name], description=text, total=1, completed=1)


def _quarter(detail: str) -> int | None:
    """25, 50, 75 or 100 for a "NN%" progress text (the last quarter reached)."""
    if not detail.endswith("%") or not detail[:-1].isdigit():
        return None
    return int(detail[:-1]) // 25 * 25 or None


@click.command("install")
@click.argument("names", nargs=-1, required=True, metavar="NAME...")
@click.option("--source", type=str, default=None,
              help="A source archive, or a folder of archives, instead of downloading from "
                   "upstream (default: $GISDSL_PLANNER_SOURCES, else download).")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None,
              help="Parallel compile jobs (default: the number of cores).")
@click.option("--force", is_flag=True, help="Rebuild even when the same pin is installed.")
@click.option("--prefix", type=click.Path(file_okay=False), default=None,
              help="Install into DIR/NAME instead of the per-user data folder "
                   "(it is found through a pointer left in $GISDSL_PLANNERS_HOME).")
@json_option
@guarded
def install(names, source, jobs, force, prefix, as_json):
    """Build planners (popf, optic, tfd, nextflap) from their pinned upstream commits."""
    from gisdsl.planners import reset
    from gisdsl.planners.install import RecipeMissing, get_recipe, planners_home
    from gisdsl.planners.install.installer import InstallError, SourceError, install as run

    recipes = []
    for name in dict.fromkeys(names):
        try:
            recipes.append(get_recipe(name))
        except RecipeMissing as exc:
            fail(str(exc), as_json=as_json)
    if source is not None and not os.path.exists(source):
        fail(f"--source {source}: no such file or folder",
             hint="give a source archive or a folder of archives (e.g. ../shared/planner-src)",
             as_json=as_json)
    stages = _Stages(quiet=as_json)
    try:
        with stages:
            results = run(recipes, source=source, jobs=jobs, force=force, prefix=prefix,
                          on_stage=stages)
            for r in results:
                stages.done(r.name, r.action)
    except InstallError as exc:
        if as_json:
            print_json({"ok": False, "error": "missing-prerequisites", "message": str(exc),
                        "missing": [p.describe() for p in getattr(exc, "missing", [])],
                        "commands": getattr(exc, "commands", {})})
            sys.exit(2)
        click.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except SourceError as exc:
        fail(str(exc), hint="--source PATH takes an archive or a folder of archives "
                            "(or set GISDSL_PLANNER_SOURCES)", as_json=as_json)
    reset()  # the backends look their installs up again
    failed = [r for r in results if r.action == "failed"]
    if as_json:
        print_json({"ok": not failed, "home": str(planners_home()),
                    "planners": [r.to_json() for r in results]})
    else:
        out = console()
        for r in results:
            if r.action == "installed":
                out.print(f"{r.name}: installed in {r.folder} ({r.seconds:.0f} s; build log "
                          f"{r.log})")
            elif r.action == "skipped":
                out.print(f"{r.name}: {r.message}")
            else:
                click.echo(f"{r.name}: build failed: {r.message}", err=True)
                if r.log_tail:
                    click.echo("  last lines of the build log:", err=True)
                    for line in r.log_tail.splitlines():
                        click.echo(f"    {line}", err=True)
                click.echo(f"  the whole log: {r.log}", err=True)
                click.echo(f"  nothing of {r.name} was installed", err=True)
    if failed:
        sys.exit(EXIT_BUILD_FAILED)


@click.command("remove")
@click.argument("names", nargs=-1, required=True, metavar="NAME...")
@json_option
@guarded
def remove(names, as_json):
    """Remove installed planners."""
    from gisdsl.planners import reset
    from gisdsl.planners.install.installer import InstallError, remove as run

    done = []
    for name in dict.fromkeys(names):
        try:
            folder = run(name)
        except InstallError as exc:
            fail(str(exc), hint="`gisdsl planners` lists the planners and whether each is "
                                "installed", as_json=as_json)
        done.append({"name": name, "removed": folder is not None,
                     "folder": str(folder) if folder else None})
    reset()
    if as_json:
        print_json({"ok": True, "planners": done})
        return
    for d in done:
        if d["removed"]:
            console().print(f"{d['name']}: removed {d['folder']}")
        else:
            click.echo(f"{d['name']}: was not installed (nothing removed)", err=True)


SUBCOMMANDS = [install, remove]
