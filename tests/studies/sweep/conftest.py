"""One local dask cluster (two worker processes) shared by the sweep tests that need workers but not the embedded
start-up: starting a cluster costs seconds, running points on a warm one a fraction of that."""
from __future__ import annotations

import logging

import pytest


@pytest.fixture(scope="session")
def cluster_address():
    from distributed import LocalCluster

    from dcsim.foundations.parallel import main_not_reimported

    with main_not_reimported():
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.CRITICAL)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()
