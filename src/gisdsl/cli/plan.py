"""`gisdsl plan FILE.gis` (or `--domain D --problem P`): solve, validate with VAL, show the
plan; `gisdsl planners`: which planner backends are here, and what they can do.

Exit codes of `plan`: 0 a valid plan, 1 no valid plan (the status says why: a planner
failure is a result), 2 bad input (a missing file, an unknown planner, a file that is not
PDDL, an output path that cannot be written: all checked before planning).
"""

from __future__ import annotations

import sys
from pathlib import Path

import click
from rich.table import Table
from rich.text import Text

from gisdsl.cli.output import (check_writable, clock_option, console, fail, gpp_option, guarded,
                               io_hint, json_option, load_site, memory_option, planners_option,
                               print_diagnostics, print_json, seed_option, timeout_option)
from gisdsl.diagnostics import plural
from gisdsl.files import replacing, write_file

EXIT_NO_PLAN = 1
# what matplotlib writes here (no .jpg: it needs Pillow; the same set as `gisdsl graph`
# draws with matplotlib, which adds .dot for graphviz text)
GANTT_SUFFIXES = (".png", ".svg", ".pdf")


def _check_output(path: str | None, what: str, as_json: bool,
                  suffixes: tuple[str, ...] | None = None) -> None:
    """Bad input (exit 2) before planning: an output file that cannot be written."""
    if not path:
        return
    hint = f"name a {', '.join(suffixes[:-1])} or {suffixes[-1]} file" if suffixes else None
    if suffixes and Path(path).suffix.lower() not in suffixes:
        suffix = Path(path).suffix or "no suffix"
        fail(f"cannot write {path}: the {what} is drawn as {', '.join(suffixes[:-1])} or "
             f"{suffixes[-1]} (by its suffix), not {suffix}", hint=hint, as_json=as_json)
    check_writable(path, as_json, create=True,
                   hint="give a path in an existing folder you may write to")


def _write_output(path: str, write, as_json: bool) -> None:
    """Write after planning (checked before, but the disk may have changed meanwhile)."""
    try:
        Path(path).expanduser().parent.mkdir(parents=True, exist_ok=True)
        write(Path(path).expanduser())
    except OSError as exc:
        fail(f"cannot write {path}: {exc.strerror or exc}", hint=io_hint(exc), as_json=as_json)


def _draw_whole(draw, plan, path: Path, **options) -> None:
    """A chart drawn beside its file, then put in its place (`gisdsl.files`); its texts (a
    file's name in the title) as written, never as mathtext."""
    from gisdsl.report.figures import plain_text

    with replacing(path) as (tmp,), plain_text():
        draw(plan, tmp, **options)


def _check_pddl(path: str, text: str, kind: str, as_json: bool) -> None:
    """Bad input (exit 2, located) unless the file reads as a PDDL `kind` (domain or
    problem), with the one reader of PDDL."""
    from gisdsl.diagnostics import GisError
    from gisdsl.emit.reader import read_domain, read_problem

    try:
        (read_domain if kind == "domain" else read_problem)(text, path)
    except GisError as exc:
        d = exc.diagnostics[0]
        hint = d.hint
        if path.lower().endswith(".gis") and "not a PDDL" in d.message:
            hint = f"plan a .gis file as `gisdsl plan {path}`"
        where = f"{path}:{d.pos.line}:{d.pos.column}" if d.pos is not None else path
        fail(f"{where}: {d.message}", hint=hint, as_json=as_json)


def _read(path: str, what: str, as_json: bool) -> str:
    p = Path(path)
    if not p.is_file():
        fail(f"{what} `{path}` does not exist" if not p.exists() else f"{what} `{path}` is not a file",
             as_json=as_json)
    try:
        return p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        fail(f"cannot read {what} `{path}`: {exc}", as_json=as_json)
    raise AssertionError  # pragma: no cover - fail() exits


def _compile(file: str, capabilities, time_scale: int | None, as_json: bool,
             published: bool = False):
    """(the checked site (its `families`: the family of each action name, so that the Gantt
    chart and the table need no guess from a site's plan), the site compiled in the
    planner's form, the scenario's name and title) of a .gis file."""
    if not Path(file).exists():
        fail(f"file `{file}` does not exist", as_json=as_json)
    from gisdsl.planners.forms import compile_for

    site = load_site(file, as_json)
    scenario = site.scenario
    compiled = compile_for(site, capabilities, time_scale, published=published)
    name = scenario.name + (f" - {scenario.title}" if scenario.title else "")
    return site, compiled, name


def _agent_and_args(action, families) -> tuple[str, list[str]]:
    from gisdsl.vocabulary import Role, family_of

    family = family_of(action.name, families, len(action.args))
    agent_at = family.positions(Role.AGENT)
    return (", ".join(family.agents(action.args)),
            [a for k, a in enumerate(action.args) if k not in agent_at])


def timing(result) -> str:
    """`1.23 s` of wall time, with the CPU time of the process tree beside it when known."""
    text = f"{result.wall_time:.2f} s"
    if result.cpu_time is not None:
        text += f" (CPU {result.cpu_time:.2f} s{', --clock cpu' if result.clock == 'cpu' else ''})"
    return text


def _joins(plan) -> str:
    """The partial joins of the --max-join form, which the action count leaves out."""
    n = plan.n_joins if plan is not None else 0
    return f" + {plural(n, 'partial join')}" if n else ""


def print_result(result, families=None) -> None:
    from gisdsl.planners.results import Status

    out = console()
    head = f"{result.planner} {result.version}".strip()
    if result.status.is_solved:
        val = {True: f"valid ({result.validator})", None: "not validated"}.get(result.val_ok, "?")
        val += ", floor check passed" if result.floor_ok else ""
        out.print(Text.assemble(
            f"{head}: ", ("solved", "bold green"), f" in {timing(result)}, makespan "
            f"{result.makespan:.3f}, {plural(result.n_actions, 'action')} (of them "
            f"{plural(result.n_updates, 'activation')}){_joins(result.plan)}; plan {val}"
            + (f"; time scale {result.time_scale}" if result.time_scale else "")))
    else:
        limit = (f" (limit {result.memory_mb} MiB)" if result.status is Status.MEMORY
                 and result.memory_mb else "")
        out.print(Text.assemble(f"{head}: ", (result.status.value, "bold red"),
                                f" after {timing(result)}"
                                + (f": {result.message}" if result.message else "") + limit))
    from gisdsl.cli.improvements import print_improvements

    print_improvements(result, out)
    if result.plan is None or not result.plan.actions:
        return
    table = Table(show_header=True, header_style="bold", box=None)
    for column, justify in (("start", "right"), ("duration", "right"), ("agent", "left"),
                            ("action", "left"), ("arguments", "left")):
        table.add_column(column, justify=justify)
    for action in result.plan.actions:
        agent, args = _agent_and_args(action, families)
        style = "dim" if action.is_update else None
        duration = "" if action.duration is None else f"{action.duration:.3f}"
        table.add_row(f"{action.start:.3f}", duration, agent, action.name, " ".join(args),
                      style=style)
    out.print(table)


def _check_inputs(file, domain_path, problem_path, as_json: bool) -> None:
    """A .gis file, or a domain and a problem: anything else fails with what to give."""
    if file and (domain_path or problem_path):
        fail("give either FILE.gis or --domain and --problem, not both", as_json=as_json)
    if not file and domain_path and not problem_path:
        fail("--domain is given but --problem is missing", hint="gisdsl plan --domain D.pddl "
             "--problem P.pddl", as_json=as_json)
    if not file and problem_path and not domain_path:
        fail("--problem is given but --domain is missing", hint="gisdsl plan --domain D.pddl "
             "--problem P.pddl", as_json=as_json)
    if not file and not (domain_path and problem_path):
        fail("nothing to plan for: give FILE.gis, or --domain D and --problem P",
             hint="gisdsl plan examples/product_a.gis", as_json=as_json)


@click.command("plan")
@click.argument("file", required=False, type=click.Path())
@click.option("--domain", "domain_path", type=click.Path(), help="A hand-written PDDL domain.")
@click.option("--problem", "problem_path", type=click.Path(), help="A hand-written PDDL problem.")
@click.option("--planner", default="kairos", show_default=True,
              help="A backend of `gisdsl planners`; `portfolio`: every installed one at once; "
                   "`portfolio:A+B`: A and B at once.")
@planners_option
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Cores a portfolio's planners share [default: the cores].")
@timeout_option
@seed_option
@click.option("--time-scale", type=click.IntRange(min=1), default=None,
              help="Scale for planners that take whole-number durations only (default: the "
                   "smallest power of ten that makes every duration whole).")
@click.option("--anytime", is_flag=True,
              help="Let an anytime planner improve its plan until the timeout (default: first "
                   "plan; a portfolio's planners always do, where they can).")
@memory_option
@clock_option
@gpp_option
@click.option("--gantt", "gantt_path", type=click.Path(dir_okay=False),
              help="Draw the plan as a Gantt chart: a .png, .svg or .pdf file.")
@click.option("--output", "-o", "plan_out", type=click.Path(dir_okay=False),
              help="Write the plan as IPC plan lines (6 decimals) to this file.")
@click.option("--explain", "explain", is_flag=True,
              help="When the planner ends unsolvable or at the timeout, say why no plan "
                   "exists as `gisdsl explain` does (FILE.gis only).")
@json_option
@guarded
def plan(file, domain_path, problem_path, planner, planners, jobs, timeout, seed,
         time_scale, anytime, memory_mb, clock, gpp, gantt_path, plan_out,
         explain, as_json) -> None:
    """Solve FILE.gis (or --domain D --problem P) with a planner and check the plan with VAL."""
    from gisdsl.planners import run_task
    from gisdsl.planners.interface import Composite

    _check_inputs(file, domain_path, problem_path, as_json)
    planner, members = _portfolio(planner, planners, as_json)
    if explain and not file:
        fail("--explain needs FILE.gis: it says why in the site's words",
             hint="gisdsl plan FILE.gis --explain, or gisdsl explain FILE.gis", as_json=as_json)
    backend = _backend(planner, clock, anytime, as_json)
    if jobs is not None and not isinstance(backend, Composite):
        fail(f"--jobs is the cores a portfolio's planners share; {planner} alone runs on one",
             hint="give --planner portfolio, --planner portfolio:A+B or --planners A,B with "
                  "--jobs", as_json=as_json)
    _check_output(plan_out, "plan", as_json)
    _check_output(gantt_path, "Gantt chart", as_json, GANTT_SUFFIXES)
    task, families, name, source = _task(file, domain_path, problem_path, backend, as_json,
                                         gpp == "published", members=members, jobs=jobs,
                                         timeout=timeout, seed=seed, memory_mb=memory_mb,
                                         anytime=anytime, clock=clock, time_scale=time_scale)
    result = run_task(task)
    if plan_out and result.plan is not None:
        _write_output(plan_out, lambda p: write_file(p, result.plan.to_text()), as_json)
    drawn = None
    if gantt_path and result.plan is not None and result.plan.actions:
        from gisdsl.planners.gantt import draw_gantt

        title = f"{name}\n{result.planner}, makespan {result.makespan:.3f}"
        _write_output(gantt_path, lambda p: _draw_whole(draw_gantt, result.plan, p,
                                                        families=families, title=title), as_json)
        drawn = Path(gantt_path).expanduser()
    explained = _explained(file, result, gpp) if explain else None
    if as_json:
        from gisdsl.cli.improvements import improvements_json

        print_json({"ok": result.solved, "source": source, **improvements_json(result),
                    "result": result.as_json(), "gantt": str(drawn) if drawn else None,
                    **({"explain": explained.as_json() if explained else None}
                       if explain else {})})
    else:
        print_result(result, families)
        if drawn:
            console().print(f"gantt chart: {drawn}")
        if explained is not None:
            from gisdsl.cli.explain import print_explanation

            print_explanation(explained)
    if not result.solved:
        sys.exit(EXIT_NO_PLAN)


def _task(file, domain_path, problem_path, backend, as_json: bool, published: bool, *,
          members: tuple[str, ...], time_scale: int | None, **settings):
    """(the PlanTask, the family of each action name or None, the problem's name, the
    source) for a .gis file or a hand-written domain and problem; a portfolio's task also
    carries the site's domain in its members' forms (`forms.member_domains`)."""
    from gisdsl.planners import PlanTask
    from gisdsl.planners.interface import Composite

    composite = isinstance(backend, Composite)
    families, scaled, domains, numeric, roles = None, None, (), None, None
    if file:
        site, compiled, name = _compile(file, backend.capabilities, time_scale, as_json,
                                        published)
        families = site.families
        domain, problem = compiled.domain, compiled.problem
        from gisdsl.planners.floor import roles_of

        numeric, roles = compiled.model.numeric_fluents, roles_of(site.scenario)
        if compiled.form.time_scale is not None:
            scaled = (compiled.scaled_domain, compiled.scaled_problem)
        from gisdsl.planners.forms import task_domains

        domains = task_domains(site, backend, members, published)
        source = file
    else:
        domain = _read(domain_path, "domain", as_json)
        problem = _read(problem_path, "problem", as_json)
        _check_pddl(domain_path, domain, "domain", as_json)
        _check_pddl(problem_path, problem, "problem", as_json)
        source = f"{domain_path} {problem_path}"
        name = Path(problem_path).stem
    whole = composite or backend.capabilities.whole_durations
    task = PlanTask(backend.name, domain, problem, scaled_domain=scaled[0] if scaled else None,
                    scaled_problem=scaled[1] if scaled else None,
                    time_scale=time_scale if whole else None, members=members, domains=domains,
                    families=tuple(sorted(families.items())) if families is not None else None,
                    numeric_fluents=numeric, roles=roles, **settings)
    return task, families, name, source


def _portfolio(planner: str, members_text: str | None, as_json: bool
               ) -> tuple[str, tuple[str, ...]]:
    """(the planner, a portfolio's members named by --planners): each member once, a known
    single planner (`all`: the portfolio's default members); bad input otherwise."""
    from gisdsl.planners import UnknownPlanner, backends
    from gisdsl.planners.portfolio import PORTFOLIO

    if members_text is None:
        return planner, ()
    if planner not in (PORTFOLIO, "kairos"):
        fail(f"--planners names a portfolio's planners; it does not go with --planner {planner}",
             hint="give --planner portfolio, or leave --planner out (--planners A,B is "
                  "--planner portfolio:A+B)", as_json=as_json)
    names = tuple(dict.fromkeys(n.strip() for n in members_text.split(",") if n.strip()))
    if names == ("all",):
        return PORTFOLIO, ()
    if "all" in names:
        fail("`all` stands alone: --planners all, or a list of planners", as_json=as_json)
    if not names:
        fail("--planners needs at least one planner", hint="--planners kairos,lpg,aries",
             as_json=as_json)
    known = backends()
    for name in names:
        if name == PORTFOLIO:
            fail("a portfolio cannot be a member of itself", hint="name single planners "
                 "(`gisdsl planners` lists them)", as_json=as_json)
        if name not in known:
            fail(str(UnknownPlanner(name, sorted(n for n in known if n != PORTFOLIO))),
                 hint="`gisdsl planners` lists them", as_json=as_json)
    return PORTFOLIO, names


# the statuses after which --explain explains: the planner said no plan, or ran out of time
EXPLAINED = ("unsolvable", "timeout")


def _explained(file: str, result, gpp: str):
    """`gisdsl explain` of the main problem, after a run that ended unsolvable or at the
    timeout; None after any other."""
    if result.status.value not in EXPLAINED:
        return None
    from gisdsl.check import load
    from gisdsl.explain import explain_problem

    return explain_problem(load(file), published=gpp == "published")


def _backend(planner: str, clock: str, anytime: bool, as_json: bool):
    """The backend named, once it is known to exist and to take the settings asked for (the
    rules are run_task's: `planners.task.settings_refused`)."""
    from gisdsl.planners import UnknownPlanner, get_backend

    try:
        backend = get_backend(planner)
    except UnknownPlanner as exc:
        from gisdsl.plugins import broken_plugins

        broken = ", ".join(f"`{p.name} {p.version}`" for p in broken_plugins())
        fail(str(exc), hint="`gisdsl planners` lists them" + (
            f"; plugins that failed to load may have brought it: {broken} (`gisdsl plugins` "
            f"says why)" if broken else ""), as_json=as_json)
    from gisdsl.planners.task import PlanTask, settings_refused

    refused = settings_refused(PlanTask(planner, "", "", anytime=anytime, clock=clock), backend)
    if refused is not None:  # what run_task would refuse is bad input here, told at once
        fail(refused, as_json=as_json)
    return backend


def _capabilities(caps: dict) -> str:
    words = []
    if caps.get("whole_durations"):
        words.append("whole-number durations only")
    if caps.get("anytime"):
        words.append("anytime")
    words.append("numeric fluents" if caps.get("numeric_fluents") else "no numeric fluents")
    if caps.get("max_arguments"):
        words.append(f"predicates of at most {caps['max_arguments']} arguments (partial joins)")
    return ", ".join(words)


class _PlannersGroup(click.Group):
    """`gisdsl planners` lists the backends; `install` and `remove` load their module only
    when they run."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return ["install", "remove"]

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        from gisdsl.cli.install import SUBCOMMANDS

        return next((c for c in SUBCOMMANDS if c.name == name), None)


@click.group("planners", cls=_PlannersGroup, invoke_without_command=True)
@json_option
@click.pass_context
@guarded
def planners(ctx: click.Context, as_json: bool) -> None:
    """The planner backends: available or not (and why), version, capabilities.

    `gisdsl planners install NAME...` builds popf, optic, tfd or nextflap."""
    if ctx.invoked_subcommand is not None:
        return
    from gisdsl.plugins import load_problems
    from gisdsl.planners import DEFAULT_PLANNER, backends, planner_problems

    infos = [b.describe() for b in backends().values()]
    problems = load_problems() + planner_problems()  # a broken plugin may be a missing planner
    if as_json:
        print_json({"default": DEFAULT_PLANNER, "planners": infos,
                    "problems": [d.as_json() for d in problems]})
        return
    out = console()
    table = Table(show_header=True, header_style="bold")
    for column in ("planner", "available", "version", "capabilities"):
        table.add_column(column)
    table.add_column("where / why not", overflow="fold")
    for info in infos:
        name = info["name"] + (" (default)" if info["name"] == DEFAULT_PLANNER else "")
        table.add_row(name, Text("yes", "green") if info["available"] else Text("no", "red"),
                      info["version"] or "-", _capabilities(info["capabilities"]), info["reason"])
    out.print(table)
    if problems:
        print_diagnostics(problems)


COMMANDS = [plan, planners]
