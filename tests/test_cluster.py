"""``--scheduler tcp://HOST:PORT``: trials on a Dask cluster give the same results as a local run."""

from __future__ import annotations

import pytest

from plansys.cli.main import main

distributed = pytest.importorskip(
    "distributed", reason="the optional extra plansys[cluster] is not installed"
)


def _experiment(out, *extra):
    argv = [
        "experiment",
        "approach",
        "--mission",
        "both",
        "--controller",
        "teb",
        "--trials",
        "2",
        "--seed",
        "5",
    ]
    argv += ["--dwb-grid", "12x24", "--deliberation", "zero-cost", "--quiet", "--no-plots", "--out", str(out)]
    assert main([*argv, *extra]) == 0
    return (out / "summary.json").read_text()


def test_a_loopback_cluster_gives_the_local_results(tmp_path):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        remote = _experiment(tmp_path / "cluster", "--scheduler", cluster.scheduler_address)
    local = _experiment(tmp_path / "local", "--jobs", "1")
    assert remote == local


def test_an_unreachable_scheduler_is_a_clear_error(capsys):
    code = main(["experiment", "approach", "--trials", "1", "--scheduler", "tcp://127.0.0.1:9", "--quiet"])
    assert code == 2
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in capsys.readouterr().err


def test_a_scheduler_address_must_be_tcp(capsys):
    assert main(["experiment", "approach", "--trials", "1", "--scheduler", "127.0.0.1:8786"]) == 2
    assert "tcp://HOST:PORT" in capsys.readouterr().err
