"""The results of campaigns in one SQLite file, so that a campaign survives being killed.

A campaign is its configuration plus the fingerprint of the compiled model; its id is a hash
of both, so rows of a changed site or of another configuration never mix. Each finished run
is committed as it arrives (WAL mode): a `kill -9` loses at most the runs that were still
being planned. Only the main process writes; workers only plan.
"""

from __future__ import annotations

import csv
import json
import sqlite3
from pathlib import Path
from typing import IO, Iterable, Iterator, Sequence

import attrs

# 2: run.cpu_time and campaign.population_by_nps (added to a file of version 1 on
# opening; NULL in its old rows). 3: n_actions is QoI 3, every action of the plan
# (update_type* included; see planners.plans.Plan.n_actions), n_updates the update_type*
# alone. Versions 1 and 2 stored the agents' actions alone in n_actions and update_type* +
# join_type* in n_updates; such a file is recounted from its stored plans when it is opened
# (`_recount`). (Both changes came in one release; a file of version 2 was written by a
# development snapshot between them.) 4: the table found_plan, every improving plan of a
# run (a file of version 3 gets it, empty, on opening: its runs keep their one plan).
SCHEMA_VERSION = 4

_SCHEMA = ("""
CREATE TABLE IF NOT EXISTS campaign (
    id TEXT PRIMARY KEY,
    site TEXT NOT NULL,          -- the scenario's name
    source TEXT NOT NULL,        -- the .gis file the campaign was started from
    model_hash TEXT NOT NULL,    -- sha256 of the compiled domain and main problem
    config TEXT NOT NULL,        -- JSON of the configuration (see campaign.run.CampaignConfig)
    total INTEGER NOT NULL,      -- the number of runs the campaign is made of
    population INTEGER,          -- the situations of the whole site (a sample draws from them)
    created TEXT NOT NULL,
    population_by_nps TEXT       -- JSON {n_ps: situations}: what a sample drew from at each n_ps
);
{run_table}
CREATE INDEX IF NOT EXISTS run_by_cell ON run (campaign, planner, n_ps);
{found_plan_table}
""")

def _column(sql: str, position: int, comment: str = "", added: bool = False, **field):
    """A field of `Run` that is a column of the `run` table and of the CSV: its SQL type,
    its place among the columns, the comment the schema shows, and whether files of
    schema 1 lack it (they get it on opening)."""
    return attrs.field(metadata={"sql": sql, "position": position, "comment": comment,
                                 "added": added}, **field)


@attrs.frozen
class Run:
    """One planner on one situation: what it answered and what VAL said of its plan. Its
    fields are the run columns: the SQL schema and the CSV are derived from them."""

    situation: str = _column("TEXT NOT NULL", 0)
    n_ps: int = _column("INTEGER NOT NULL", 1)
    scene: int = _column("INTEGER NOT NULL", 2)
    planner: str = _column("TEXT NOT NULL", 3)
    seed: int = _column("INTEGER NOT NULL", 4)
    status: str = _column("TEXT NOT NULL", 5)
    wall_time: float | None = _column("REAL", 6, default=None)
    makespan: float | None = _column("REAL", 8, default=None)
    n_actions: int | None = _column("INTEGER", 9, default=None)
    n_updates: int | None = _column("INTEGER", 10, default=None)
    val_ok: bool | None = _column("INTEGER", 11, "1 VAL accepted the plan, 0 it rejected it, "
                                  "NULL no plan", default=None)
    val_reason: str | None = _column("TEXT", 12, default=None)
    plan: str | None = _column("TEXT", 13, default=None)
    message: str | None = _column("TEXT", 14, "why a run failed (the planner's stderr tail, "
                                  "an exception)", default=None)
    # last among the fields, so that positional rows of schema 1 still fit
    cpu_time: float | None = _column("REAL", 7, "CPU seconds of the planner's whole process "
                                     "tree", added=True, default=None)
    floor_ok: bool | None = _column("INTEGER", 15, "1 the floor check accepted the plan, 0 it "
                                    "rejected it (status impossible), NULL not checked",
                                    added=True, default=None)
    floor_reason: str | None = _column("TEXT", 16, "the first action that breaks the floor",
                                       added=True, default=None)

    @property
    def key(self) -> tuple[str, str]:
        return (self.situation, self.planner)

    def as_json(self) -> dict:
        return attrs.asdict(self)

    @classmethod
    def from_row(cls, row: sqlite3.Row | tuple) -> "Run":
        values = dict(zip(RUN_COLUMNS, tuple(row)))
        for flag in ("val_ok", "floor_ok"):
            if values.get(flag) is not None:
                values[flag] = bool(values[flag])
        return cls(**values)


def _run_fields() -> list:
    return sorted(attrs.fields(Run), key=lambda f: f.metadata["position"])


RUN_COLUMNS = tuple(f.name for f in _run_fields())
# Columns added after the first schema, with their SQL type: an older file gets them on
# opening (ALTER TABLE ... ADD COLUMN keeps every row; the new column is NULL in them).
ADDED_COLUMNS = tuple(("run", f.name, f.metadata["sql"]) for f in _run_fields()
                      if f.metadata["added"]) + (("campaign", "population_by_nps", "TEXT"),)


SQL_KEYWORDS = frozenset({"index"})  # column names that must be quoted


def column_name(name: str) -> str:
    return f'"{name}"' if name.lower() in SQL_KEYWORDS else name


def table_sql(table: str, parent: str, fields, key: tuple[str, ...]) -> str:
    """CREATE TABLE for rows of an attrs class whose fields are `_column`s (in `fields`
    order), after the `parent` column that names the row's campaign (or simulation)."""
    lines = [f"CREATE TABLE IF NOT EXISTS {table} (", f"    {parent},"]
    for f in fields:
        comment = f"  -- {f.metadata['comment']}" if f.metadata["comment"] else ""
        lines.append(f"    {column_name(f.name)} {f.metadata['sql']},{comment}")
    lines += [f"    PRIMARY KEY ({', '.join(map(column_name, key))})", ");"]
    return "\n".join(lines)


def by_prefix(found: list, ident: str):
    """The one of `found` (things with an `id`) whose id is `ident`, or else the only one
    whose id starts with it (as git takes short hashes); None otherwise."""
    found = [c for c in found if c.id.startswith(ident)]
    exact = [c for c in found if c.id == ident]
    if exact:
        return exact[0]
    return found[0] if len(found) == 1 else None


@attrs.frozen
class FoundPlanRow:
    """One plan of a run's plan stream (`planners.FoundPlan`): every plan that improved on
    the ones before it, in the order found, with when it was found and what VAL and the
    floor check said of it. The run's own row keeps the plan that counts (the best valid
    one) and its text; these rows keep the way there, for the anytime profile. A run of a
    file from before version 4 has none."""

    situation: str = _column("TEXT NOT NULL", 0)
    planner: str = _column("TEXT NOT NULL", 1)
    rank: int = _column("INTEGER NOT NULL", 2, "the plan's place in the stream, from 0")
    time: float | None = _column("REAL", 3, "seconds after the planner started (NULL: the "
                                 "backend cannot tell)", default=None)
    makespan: float | None = _column("REAL", 4, default=None)
    n_actions: int | None = _column("INTEGER", 5, default=None)
    val_ok: bool | None = _column("INTEGER", 6, "1 VAL accepted it, 0 it rejected it, NULL "
                                  "not validated", default=None)
    floor_ok: bool | None = _column("INTEGER", 7, "1 the floor check accepted it, 0 it "
                                    "rejected it, NULL not checked", default=None)
    valid: bool | None = _column("INTEGER", 8, "1 it counts as a valid plan (VAL and the "
                                 "floor check), 0 it does not, NULL not judged", default=None)

    def as_json(self) -> dict:
        return attrs.asdict(self)


def _found_fields() -> list:
    return sorted(attrs.fields(FoundPlanRow), key=lambda f: f.metadata["position"])


FOUND_COLUMNS = tuple(f.name for f in _found_fields())
_FLAGS = ("val_ok", "floor_ok", "valid")

_SCHEMA = _SCHEMA.replace("{run_table}", table_sql(
    "run", "campaign TEXT NOT NULL REFERENCES campaign(id)", _run_fields(),
    ("campaign", "situation", "planner"))).replace("{found_plan_table}", table_sql(
        "found_plan", "campaign TEXT NOT NULL REFERENCES campaign(id)", _found_fields(),
        ("campaign", "situation", "planner", "rank")))


@attrs.frozen
class CampaignInfo:
    id: str
    site: str
    source: str
    model_hash: str
    config: dict
    total: int
    created: str
    population: int | None = None
    stored: int = 0
    population_by_nps: dict[int, int] | None = None  # situations of the site at each n_ps

    @property
    def complete(self) -> bool:
        return self.stored >= self.total

    def as_json(self) -> dict:
        return {**attrs.asdict(self), "complete": self.complete}


class Store:
    """One results file. Open it with `Store(path)`; close it (or use `with`).

    `Store(path, readonly=True)` only reads (what `gisdsl results` does): the file is
    opened read-only, so a file on a read-only file system, or one the user may not write,
    can be read, and nothing in it ever changes. When its folder takes no new files either
    (a WAL file needs its `-shm` beside it), it is opened as immutable. A file of an older
    schema is upgraded in a copy in memory, never in place."""

    def __init__(self, path: str | Path, readonly: bool = False):
        self.path = Path(path)
        self.readonly = readonly
        if readonly:
            self.db = _open_readonly(self.path)
            if self._current():
                return
            memory = sqlite3.connect(":memory:", isolation_level=None)
            self.db.backup(memory)
            self.db.close()
            self.db = memory
        else:
            if str(path) != ":memory:":
                self.path.parent.mkdir(parents=True, exist_ok=True)
            self.db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            self.db.execute("PRAGMA journal_mode=WAL")
            # In WAL mode NORMAL survives a killed process (only a power cut may lose the
            # last commits), and it keeps a commit per run cheap.
            self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.executescript(_SCHEMA)
        self._upgrade()

    def _current(self) -> bool:
        """The file has this version's tables and schema: nothing to add for reading."""
        tables = {row[0] for row in self.db.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        version = self.db.execute("PRAGMA user_version").fetchone()[0]
        return {"campaign", "run", "found_plan"} <= tables and version >= SCHEMA_VERSION

    def _upgrade(self) -> None:
        """Bring a file of an older schema up to this one, in one transaction: a second
        process opening the same old file waits, then finds nothing left to do."""
        self.db.execute("BEGIN IMMEDIATE")
        try:
            version = self.db.execute("PRAGMA user_version").fetchone()[0]
            if version < SCHEMA_VERSION:
                self._migrate()
                if version < 3:
                    self._recount()
                self.db.execute(f"PRAGMA user_version={SCHEMA_VERSION}")
            self.db.execute("COMMIT")
        except BaseException:
            self.db.execute("ROLLBACK")
            raise

    def _migrate(self) -> None:
        """Add the columns a file written by an older gisdsl lacks; no row is touched."""
        for table, column, kind in ADDED_COLUMNS:
            have = {row[1] for row in self.db.execute(f"PRAGMA table_info({table})")}
            if column not in have:
                self.db.execute(f"ALTER TABLE {table} ADD COLUMN {column} {kind}")

    def _recount(self) -> None:
        """n_actions and n_updates of every stored plan, counted as this version counts
        them (idempotent), inside `_upgrade`'s transaction."""
        from gisdsl.planners.plans import PlanParseError, parse_plan

        rows = self.db.execute("SELECT rowid, plan FROM run WHERE plan IS NOT NULL").fetchall()
        counts = []
        for rowid, text in rows:
            try:
                plan = parse_plan(text)
            except PlanParseError:
                continue  # not a plan this version reads: keep the row as it was
            if plan is not None:
                counts.append((plan.n_actions, plan.n_updates, rowid))
        self.db.executemany("UPDATE run SET n_actions = ?, n_updates = ? WHERE rowid = ?",
                            counts)

    def close(self) -> None:
        self.db.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---- campaigns ------------------------------------------------------------------
    def open_campaign(self, info: CampaignInfo) -> CampaignInfo:
        """Record a campaign unless it is already there; return what the store holds."""
        self.db.execute(
            "INSERT OR IGNORE INTO campaign (id, site, source, model_hash, config, total, created,"
            " population, population_by_nps) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (info.id, info.site, info.source, info.model_hash,
             json.dumps(info.config, sort_keys=True), info.total, info.created, info.population,
             None if info.population_by_nps is None else
             json.dumps({str(k): v for k, v in sorted(info.population_by_nps.items())})))
        found = self.campaign(info.id)
        assert found is not None
        return found

    def campaigns(self) -> list[CampaignInfo]:
        rows = self.db.execute(
            "SELECT c.id, c.site, c.source, c.model_hash, c.config, c.total, c.created,"
            " c.population, (SELECT COUNT(*) FROM run r WHERE r.campaign = c.id),"
            " c.population_by_nps FROM campaign c ORDER BY c.created, c.id").fetchall()
        return [CampaignInfo(r[0], r[1], r[2], r[3], json.loads(r[4]), r[5], r[6], r[7], r[8],
                             None if r[9] is None else
                             {int(k): v for k, v in json.loads(r[9]).items()})
                for r in rows]

    def campaign(self, ident: str) -> CampaignInfo | None:
        """A campaign by its id or by a unique prefix of it (as git takes short hashes)."""
        return by_prefix(self.campaigns(), ident)

    # ---- runs -----------------------------------------------------------------------
    def done(self, campaign: str) -> set[tuple[str, str]]:
        """The (situation, planner) pairs already stored: a resumed campaign skips them."""
        return {(s, p) for s, p in self.db.execute(
            "SELECT situation, planner FROM run WHERE campaign = ?", (campaign,))}

    def add(self, campaign: str, run: Run, found: Sequence[FoundPlanRow] = ()) -> bool:
        """Commit one run at once, with the plans of its stream (`found`), in one
        transaction; False when it was stored already (never a duplicate)."""
        values = [getattr(run, c) for c in RUN_COLUMNS]
        values[RUN_COLUMNS.index("val_ok")] = None if run.val_ok is None else int(run.val_ok)
        self.db.execute("BEGIN IMMEDIATE")
        try:
            added = self._insert("run", "campaign", RUN_COLUMNS, campaign, values)
            for row in found if added else ():
                self._insert("found_plan", "campaign", FOUND_COLUMNS, campaign,
                             [_flag(getattr(row, c)) if c in _FLAGS else getattr(row, c)
                              for c in FOUND_COLUMNS])
            self.db.execute("COMMIT")
        except BaseException:
            self.db.execute("ROLLBACK")
            raise
        return added

    def found_plans(self, campaign: str) -> dict[tuple[str, str], tuple[FoundPlanRow, ...]]:
        """The stored plan streams of a campaign's runs, by (situation, planner), each in
        the order found; a run without stored plans (an older file's) is not a key."""
        found: dict[tuple[str, str], list[FoundPlanRow]] = {}
        for row in self.db.execute(
                f"SELECT {', '.join(map(column_name, FOUND_COLUMNS))} FROM found_plan WHERE "
                "campaign = ? ORDER BY situation, planner, rank", (campaign,)):
            values = dict(zip(FOUND_COLUMNS, row))
            for flag in _FLAGS:
                if values[flag] is not None:
                    values[flag] = bool(values[flag])
            plan = FoundPlanRow(**values)
            found.setdefault((plan.situation, plan.planner), []).append(plan)
        return {key: tuple(plans) for key, plans in found.items()}

    def best_makespans(self, info: CampaignInfo) -> dict[str, float]:
        """C* of the IPC quality score: per situation of `info`, the shortest makespan of a
        solved run (VAL and the floor check accepted its plan) of any planner in any
        campaign of this file that plans the same problems: the same compiled model
        (`model_hash`) and the same scenes (`seed`, `scenes`), whose situation ids then
        name the same problems."""
        same = [c.id for c in self.campaigns() if c.model_hash == info.model_hash
                and c.config.get("seed") == info.config.get("seed")
                and c.config.get("scenes") == info.config.get("scenes")]
        best: dict[str, float] = {}
        for ident in same:
            for situation, makespan in self.db.execute(
                    "SELECT situation, MIN(makespan) FROM run WHERE campaign = ? AND status = "
                    "'solved' AND makespan IS NOT NULL GROUP BY situation", (ident,)):
                best[situation] = min(makespan, best.get(situation, makespan))
        return best

    def runs(self, campaign: str, plans: bool = True) -> list[Run]:
        """Every stored run of a campaign, in a fixed order (n_ps, situation, planner);
        `plans=False` leaves the plan texts out (what the tables need is much smaller)."""
        columns = [c if plans or c != "plan" else "NULL" for c in RUN_COLUMNS]
        return [Run.from_row(r) for r in self.db.execute(
            f"SELECT {', '.join(columns)} FROM run WHERE campaign = ?"
            " ORDER BY n_ps, situation, planner", (campaign,))]

    def tally(self, campaign: str) -> list[tuple[str, str, int]]:
        """(planner, status, runs) of the stored runs: what a resumed progress bar starts at."""
        return self._tally("run", "campaign", "status", campaign)

    def count(self, campaign: str) -> int:
        return self._count("run", "campaign", campaign)

    def _tally(self, table: str, parent: str, status: str, ident: str) -> list[tuple[str, str, int]]:
        """(planner, status, rows) of one campaign's (or simulation's) rows in `table`."""
        return self.db.execute(
            f"SELECT planner, {status}, COUNT(*) FROM {table} WHERE {parent} = ?"
            f" GROUP BY planner, {status} ORDER BY planner, {status}", (ident,)).fetchall()

    def _insert(self, table: str, parent: str, columns: Sequence[str], ident: str,
                values: Sequence[object]) -> bool:
        """One row of a campaign's (or simulation's) `table`; False when it was there already
        (a resumed run written twice keeps the first)."""
        cur = self.db.execute(
            f"INSERT OR IGNORE INTO {table} ({parent}, {', '.join(map(column_name, columns))})"
            f" VALUES (?{', ?' * len(columns)})", (ident, *values))
        return cur.rowcount == 1

    def _count(self, table: str, parent: str, ident: str) -> int:
        return self.db.execute(f"SELECT COUNT(*) FROM {table} WHERE {parent} = ?",
                               (ident,)).fetchone()[0]


def _flag(value: bool | None) -> int | None:
    return None if value is None else int(value)


def _open_readonly(path: Path) -> sqlite3.Connection:
    """A connection that only reads `path`: `mode=ro`, or `immutable=1` when SQLite cannot
    open it so (a WAL file in a folder that takes no `-shm` file: a read-only file system)."""
    if not path.is_file():
        raise sqlite3.OperationalError(f"no such file: {path}")
    uri = path.absolute().as_uri()  # percent-encoded: a `?` or `#` in the path stays a path
    try:
        return _read_once(sqlite3.connect(f"{uri}?mode=ro", uri=True, isolation_level=None))
    except sqlite3.OperationalError:
        return _read_once(sqlite3.connect(f"{uri}?immutable=1", uri=True, isolation_level=None))


def _read_once(db: sqlite3.Connection) -> sqlite3.Connection:
    """SQLite opens a file lazily: its first read tells whether it can."""
    try:
        db.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
    except sqlite3.Error:
        db.close()
        raise
    return db


def write_csv(runs: Iterable[Run], out: IO[str], campaign: str | None = None,
              header: bool = True) -> int:
    """The rows as CSV, one run a line, after a header; returns how many were written."""
    return _write_rows(runs, RUN_COLUMNS, out, campaign, header)


def write_found_csv(found: Iterable[FoundPlanRow], out: IO[str], campaign: str | None = None,
                    header: bool = True) -> int:
    """The plan streams as CSV (the table found_plan: every improving plan of a run, in the
    order found, with the run's situation and planner), written as `write_csv` writes the
    runs; returns how many were written."""
    return _write_rows(found, FOUND_COLUMNS, out, campaign, header)


def _write_rows(rows: Iterable, columns: Sequence[str], out: IO[str], campaign: str | None,
                header: bool) -> int:
    """One row a line, its `columns` (None as an empty field), after the campaign's id
    when one is given."""
    writer = csv.writer(out, lineterminator="\n")
    first = (campaign,) if campaign is not None else ()
    if header:
        writer.writerow((("campaign",) if campaign is not None else ()) + tuple(columns))
    n = 0
    for row in rows:
        writer.writerow(first + tuple("" if v is None else v
                                      for v in (getattr(row, c) for c in columns)))
        n += 1
    return n


def iter_runs(path: str | Path, campaign: str) -> Iterator[Run]:
    with Store(path) as store:
        yield from store.runs(campaign)
