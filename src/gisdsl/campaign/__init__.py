"""Campaigns: every situation of a site planned by a portfolio of planners, stored as it
comes, resumable, on local worker processes or on Dask.

    from gisdsl.campaign import prepare, Store, LocalExecutor
    from gisdsl.check import load
    site = load("examples/product_a.gis")
    campaign = prepare(site, planners=("kairos", "lpg"), nps=(1, 2), scenes=2, seed=1,
                       timeout=10)
    with Store("results.sqlite") as store:
        stats = campaign.run(store, LocalExecutor(2))
        runs = store.runs(campaign.id)
"""

from gisdsl.campaign.executors import (DaskExecutor, ExecutorUnavailable, LocalExecutor,
                                       Reply, WorkersFailing, make_executor)
from gisdsl.campaign.run import (DEFAULT_PORTFOLIO, Campaign, CampaignConfig, RunKey, RunStats,
                                 campaign_id, model_hash, run_seed)
from gisdsl.campaign.sites import SiteSource, choose_planners, prepare
from gisdsl.campaign.store import CampaignInfo, Run, Store, write_csv

__all__ = ["Campaign", "CampaignConfig", "CampaignInfo", "DaskExecutor", "DEFAULT_PORTFOLIO",
           "ExecutorUnavailable", "LocalExecutor", "Reply", "Run", "RunKey", "RunStats",
           "SiteSource", "Store", "WorkersFailing", "campaign_id", "choose_planners",
           "make_executor", "model_hash", "prepare", "run_seed", "write_csv"]
