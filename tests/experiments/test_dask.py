"""A small experiment on a Dask LocalCluster gives the local run's numbers."""

from __future__ import annotations

import pytest

from gaitopt.cli import main

from .test_cli import dump

distributed = pytest.importorskip("distributed")


def test_dask_local_cluster_equals_local_run(synthetic_toml, tmp_path):
    local = tmp_path / "local.sqlite"
    assert (
        main(["experiment", str(synthetic_toml), "--db", str(local), "--workers", "1", "--quiet"])
        == 0
    )
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        db = tmp_path / "dask.sqlite"
        args = [
            "experiment",
            str(synthetic_toml),
            "--db",
            str(db),
            "--quiet",
            "--scheduler",
            cluster.scheduler_address,
        ]
        assert main(args) == 0
        assert cluster.scheduler.transition_counter > 100  # the trials did go through Dask
    assert dump(db) == dump(local)
