"""A sweep and a Monte Carlo on a Dask cluster give what this machine gives: the same files
with the same messages byte for byte, the same index rows in plan order, the statistics bit
for bit; and the index says which worker ran each run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from diffobs.core import cluster_target, load_experiment, run_experiment, run_monte_carlo
from mcap.reader import make_reader

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
MC = """\
name: mc
duration: 2
integrator: {method: rk4, dt: 1.0e-3}
checks: []
monte_carlo:
  runs: 24
  keep: 2
  vary:
    observer.a1: {uniform: [5, 9]}
    initial.theta_hat: {normal: [0.6, 0.1]}
"""


def messages(path: Path) -> list[tuple[str, int, bytes]]:
    with open(path, "rb") as stream:
        return [
            (channel.topic, m.log_time, m.data)
            for _, channel, m in make_reader(stream).iter_messages(log_time_order=False)
        ]


def index(folder: Path) -> dict:
    return json.loads((folder / "index.json").read_text())


def _compare(local: Path, remote: Path) -> None:
    a, b = index(local), index(remote)
    assert a["runs"] == b["runs"]
    assert (local / "index.csv").read_text() == (remote / "index.csv").read_text()
    files = sorted(p.name for p in local.glob("*.mcap"))
    assert files == sorted(p.name for p in remote.glob("*.mcap")) and files
    for name in files:
        assert messages(local / name) == messages(remote / name), name
    assert not list(remote.glob("*.part")) and not list(remote.glob(".diffobs-probe*"))


def test_a_sweep_gives_the_local_files_and_index(tmp_path, cluster):
    experiment = load_experiment(EXPERIMENTS / "noise_sweep.yaml", ["duration=2"])
    run_experiment(experiment, tmp_path / "local")
    target = cluster_target(None, str(cluster.file))
    result = run_experiment(experiment, tmp_path / "remote", target=target)
    local, remote = tmp_path / "local" / "noise-sweep", tmp_path / "remote" / "noise-sweep"
    _compare(local, remote)
    assert result.exit_code == 0
    record = index(remote)["cluster"]
    assert record["scheduler"] == cluster.address
    assert set(record["workers"]) == {str(i) for i in range(6)}
    assert set(record["workers"].values()) <= set(_worker_addresses(cluster))
    with open(remote / "base__noise.std=0.01.mcap", "rb") as stream:
        metadata = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    where = metadata["diffobs.provenance"]
    assert where["scheduler"] == cluster.address and where["worker"] == record["workers"]["1"]


def test_a_monte_carlo_gives_the_local_statistics_bit_for_bit(tmp_path, cluster):
    (tmp_path / "mc.yaml").write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n" + MC)
    experiment = load_experiment(tmp_path / "mc.yaml")
    local = run_monte_carlo(experiment, tmp_path / "local")
    target = cluster_target(None, str(cluster.file))
    remote = run_experiment(experiment, tmp_path / "remote", target=target)
    assert local.statistics is not None and remote.statistics is not None
    assert messages(local.statistics) == messages(remote.statistics)
    _compare(local.folder, remote.folder)
    assert len(index(remote.folder)["cluster"]["workers"]) == 24


def test_the_scheduler_named_by_the_environment(tmp_path, cluster, monkeypatch):
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", cluster.address)
    import dask.config

    dask.config.refresh()
    try:
        target = cluster_target(None, None)
        assert target is not None and target.address == cluster.address
    finally:
        monkeypatch.delenv("DASK_SCHEDULER_ADDRESS")
        dask.config.refresh()
    assert cluster_target(None, None) is None


def _worker_addresses(cluster) -> list[str]:
    from distributed import Client

    with Client(scheduler_file=str(cluster.file), timeout="30s") as client:
        return list(client.scheduler_info()["workers"])


@pytest.mark.parametrize("value", ["local:0", "nowhere"])
def test_a_bad_scheduler_is_refused(value):
    from diffobs.core.cluster.connect import ClusterError

    with pytest.raises(ClusterError):
        cluster_target(value, None)


def test_a_worker_that_plans_other_runs_is_refused(tmp_path, cluster):
    """The source a worker plans from gives other draws (another seed) than the client's
    plan: the first run that comes back is refused, in one line, exit 1."""
    import dataclasses

    from diffobs.core.cluster.connect import ClusterError
    from diffobs.core.spec.load import read_document

    (tmp_path / "mc.yaml").write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n" + MC)
    experiment = load_experiment(tmp_path / "mc.yaml")
    other = read_document(tmp_path / "mc.yaml", ["seed=2"])
    assert other.data["seed"] != experiment.base.spec.seed
    tampered = dataclasses.replace(experiment, document=other)
    with pytest.raises(ClusterError) as caught:
        run_experiment(
            tampered, tmp_path / "remote", target=cluster_target(None, str(cluster.file))
        )
    assert caught.value.exit_code == 1
    assert str(caught.value).startswith("a worker planned run ")
    assert "is the same diffobs installed on every worker?" in str(caught.value)
