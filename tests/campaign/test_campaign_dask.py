"""A small campaign on a real dask.distributed LocalCluster equals the local pool's."""

import pytest

from hybridverify.campaign import recover, run_campaign

pytest.importorskip("distributed")

from campaign_helpers import comparable  # noqa: E402


def test_dask_local_cluster_matches_the_local_pool(tmp_path, small_spec):
    local = run_campaign("problem3", small_spec, out=tmp_path / "local", jobs=2, maps=False)
    dask = run_campaign("problem3", small_spec, out=tmp_path / "dask", jobs=2, maps=False,
                        executor="dask")
    assert "dask" in dask.summary["executor"] and "2 workers" in dask.summary["executor"]
    a, _ = recover(tmp_path / "local" / "results.csv")
    b, _ = recover(tmp_path / "dask" / "results.csv")
    assert len(a) == len(b) == 4
    assert comparable(a) == comparable(b)
    assert dask.summary["outcomes"] == local.summary["outcomes"]
