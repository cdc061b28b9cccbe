"""From a `.gis` file to a campaign: the site's situations and problems (the situations
stage), its domain (the emitter) and the planner tasks (the planners stage), wired together.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Sequence

import attrs

from gisdsl.campaign.run import DEFAULT_PORTFOLIO, Campaign, CampaignConfig

if TYPE_CHECKING:
    from gisdsl.check import Site


ALL_PLANNERS = "all"


def choose_planners(names: Sequence[str] | None, with_left_out: bool = False):
    """The planners named (every one must exist and be runnable here), every available one
    for `all` (the portfolio, a composite of them, only when named), or the available ones
    of the default portfolio. ValueError says what is
    wrong. With `with_left_out`, also the (name, why) of the ones `all` leaves out."""
    from gisdsl.planners import backends

    known = backends()
    left_out: list[tuple[str, str]] = []
    if names is not None and ALL_PLANNERS in names:
        if len(names) > 1:
            raise ValueError("`all` stands alone: --planners all, or a list of planners")
        chosen = []
        from gisdsl.planners.interface import Composite

        for name, backend in known.items():  # registration order: the built-in ones first
            ok, reason = backend.available()
            if isinstance(backend, Composite):  # the others again, at once: named, it runs
                left_out.append((name, "a portfolio of the others; name it to run it"))
                continue
            (chosen.append(name) if ok else left_out.append((name, reason)))
        if not chosen:
            raise ValueError("no planner is available here")
        chosen = tuple(chosen)
    elif names is None:
        chosen = tuple(p for p in DEFAULT_PORTFOLIO if p in known and known[p].available()[0])
        if not chosen:
            raise ValueError(f"none of the default planners ({', '.join(DEFAULT_PORTFOLIO)}) "
                             "is available here")
    else:
        chosen = tuple(dict.fromkeys(_named(name, known) for name in names))
    return (chosen, tuple(left_out)) if with_left_out else chosen


def _named(name: str, known) -> str:
    """The planner `name` in its one written form (a portfolio's members each once), once
    it is known and available here; ValueError otherwise."""
    from gisdsl.planners import UnknownPlanner, get_backend

    try:
        backend = get_backend(name)
    except UnknownPlanner as exc:
        if exc.reason:
            raise ValueError(str(exc)) from None
        from gisdsl.diagnostics import did_you_mean

        guess = did_you_mean(name, known)
        raise ValueError(f"unknown planner {name!r}"
                         + (f" (did you mean {guess!r}?)" if guess else "")
                         + f"; known: {', '.join(sorted(known))}") from None
    ok, reason = backend.available()
    if not ok:
        raise ValueError(f"planner {name!r} is not available here: {reason}")
    return backend.name


def resolved(planners: Sequence[str], site: Site) -> tuple[str, ...]:
    """The planners of a campaign or a simulation as stored and hashed: `portfolio` as the
    members it runs on this site here (`portfolio.resolved_name`), each planner once."""
    from gisdsl.emit.pddl import domain_model
    from gisdsl.planners.portfolio import resolved_name

    numeric = domain_model(site).numeric_fluents
    return tuple(dict.fromkeys(resolved_name(p, numeric) for p in planners))


class SiteSource:
    """The situations of a site for one configuration: `scenes` random scenes (fewer when
    the site has fewer distinct ones) times the step-set pairs of each n_ps, or a uniform
    sample of `sample` of them, or `per_nps` of each n_ps (a stratified sample)."""

    def __init__(self, site: Site, nps: Sequence[int], scenes: int, seed: int,
                 sample: int | None = None, per_nps: int | None = None,
                 published: bool = False):
        from gisdsl.situations.graph import process_graph
        from gisdsl.situations.problems import SituationSet
        from gisdsl.situations.scenes import draw_scenes

        self.site = site
        self.scene_set = draw_scenes(site, scenes, seed)
        self.set = SituationSet(process_graph(site.scenario), nps, len(self.scene_set))
        self.sample, self.per_nps, self.seed = sample, per_nps, seed
        self.published = published
        self._drawn = None

    @property
    def scenes_short(self) -> bool:
        return self.scene_set.short

    def situations(self):
        if self.sample is None and self.per_nps is None:
            return iter(self.set)
        if self._drawn is None:
            self._drawn = (self.set.sample(self.sample, self.seed) if self.sample is not None
                           else self.set.sample_per_nps(self.per_nps, self.seed))
        return iter(self._drawn)

    def count(self) -> int:
        if self.per_nps is not None:
            return sum(self.drawn_by_nps().values())
        size = self.set.size
        return size if self.sample is None else min(self.sample, size)

    def drawn_by_nps(self) -> dict[int, int]:
        """The situations a stratified sample plans at each n_ps: `per_nps`, or all of a
        stratum that has fewer (nothing for another campaign)."""
        if self.per_nps is None:
            return {}
        return {n: min(self.per_nps, size) for n, size in self.population_by_nps().items()}

    def short_strata(self) -> dict[int, int]:
        """The n_ps (and their sizes) with fewer situations than the stratified sample asks
        for: all of them are planned."""
        if self.per_nps is None:
            return {}
        return {n: size for n, size in self.population_by_nps().items() if size < self.per_nps}

    def population(self) -> int:
        return self.set.size

    def population_by_nps(self) -> dict[int, int]:
        """The situations at each n_ps: what a sample draws from (a report says that 250
        situations have n_ps = 10 when a sample of 20 drew none of them)."""
        counts = self.set.pair_counts()
        return {n: counts.get(n, 0) * self.set.scenes for n in self.set.nps}

    def problem(self, situation, time_scale: int | None = None,
                max_join: int | None = None) -> str:
        from gisdsl.situations.problems import situation_problem

        return situation_problem(self.site, situation, self.scene_set, time_scale, max_join,
                                 self.published)


def _backends_of(names: Sequence[str]) -> dict:
    """The backend of each planner named that exists here (`portfolio:A+B` included); a
    missing one is left to its runs to report (`unavailable`)."""
    from gisdsl.planners import UnknownPlanner, get_backend

    found = {}
    for name in names:
        try:
            found[name] = get_backend(name)
        except UnknownPlanner:
            continue
    return found


def make_task(domains: dict[str, tuple] | None = None, **fields):
    """A run's task; a composite planner's (the portfolio's) also carries the site's domain
    in its members' forms (`domains`, by planner)."""
    from gisdsl.planners import PlanTask

    return PlanTask(**fields, domains=(domains or {}).get(fields["planner"], ()))


def prepare(site: Site, config: CampaignConfig | None = None, *, path: str = "",
            **options) -> Campaign:
    """The campaign of a site for `config` (or the `CampaignConfig.of(**options)`): the form
    of each planner's PDDL (`planners.forms`), each form of the domain compiled once, the
    situations, and the task builder."""
    from gisdsl.emit.pddl import compile_problem, domain_model
    from gisdsl.planners.forms import domains_for, planner_forms, task_domains

    config = config or CampaignConfig.of(**options)
    config = attrs.evolve(config, planners=resolved(config.planners, site))
    known = _backends_of(config.planners)
    forms = planner_forms(site, {p: known[p].capabilities for p in config.planners if p in known})
    domains = domains_for(site, forms.values(), config.published)
    source = SiteSource(site, config.nps, config.scenes, config.seed, config.sample,
                        config.sample_per_nps, config.published)
    # every plan VAL accepts is replayed by the floor check, with the site's action kinds
    from gisdsl.planners.floor import roles_of

    members = {p: task_domains(site, known[p], published=config.published)
               for p in config.planners if p in known}
    tasks = functools.partial(make_task, families=tuple(sorted(site.families.items())),
                              domains={p: d for p, d in members.items() if d},
                              numeric_fluents=domain_model(site).numeric_fluents,
                              roles=roles_of(site.scenario))
    return Campaign(source, domains[(None, None)], compile_problem(site, published=config.published),
                    config, tasks, site=site.scenario.name, path=str(path), domains=domains,
                    forms=forms)
