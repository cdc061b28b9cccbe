"""The simulation tables in a results file: they join a campaign's file without touching its
runs, keep their own schema version, and refuse a file of a newer one."""

from __future__ import annotations

import sqlite3

import pytest

from gisdsl.campaign.store import Run, Store
from gisdsl.simulate.store import SIM_COLUMNS, SIM_SCHEMA_VERSION, SimulationStore


def test_a_campaign_file_gets_the_simulation_tables_and_keeps_its_runs(tmp_path):
    from gisdsl.campaign.store import CampaignInfo

    db = tmp_path / "r.sqlite"
    with Store(db) as store:
        store.open_campaign(CampaignInfo("c1", "site", "s.gis", "h", {"planners": ["p"]}, 1,
                                         "now"))
        store.add("c1", Run("s1", 1, 0, "p", 7, "solved", 1.0))
    with SimulationStore(db) as store:
        assert store.count("c1") == 1 and store.simulations() == []
        version = store.db.execute("SELECT version FROM sim_schema").fetchone()[0]
        columns = [r[1] for r in store.db.execute("PRAGMA table_info(sim_run)")]
    assert version == SIM_SCHEMA_VERSION
    assert columns == ["simulation", *SIM_COLUMNS]
    with SimulationStore(db) as store:  # opening it again changes nothing
        assert store.db.execute("SELECT COUNT(*) FROM sim_schema").fetchone()[0] == 1
    with Store(db) as store:  # and the campaign side still reads it
        assert [r.situation for r in store.runs("c1")] == ["s1"]


def test_a_file_with_newer_simulation_tables_is_refused_not_damaged(tmp_path):
    db = tmp_path / "r.sqlite"
    SimulationStore(db).close()
    with sqlite3.connect(db) as con:
        con.execute("UPDATE sim_schema SET version = ?", (SIM_SCHEMA_VERSION + 1,))
    with pytest.raises(sqlite3.DatabaseError, match="newer than this gisdsl"):
        SimulationStore(db)
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT version FROM sim_schema").fetchone()[0] == SIM_SCHEMA_VERSION + 1
