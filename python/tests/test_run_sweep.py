"""cellflow.run and cellflow.sweep: the command line's runs, from Python."""

import json
from pathlib import Path

import numpy as np
import pytest

import cellflow
from conftest import REPO


def test_run_writes_the_cli_outputs_and_returns_the_summary(tmp_path, cluster_n4):
    out = tmp_path / "n4"
    summary = cellflow.run(cluster_n4, t_end=1.0, out=out)
    for name in ["timeseries.csv", "clusters.csv", "summary.json", "final.ron", "events.csv"]:
        assert (out / name).is_file(), name
    assert summary == json.loads((out / "summary.json").read_text())
    assert summary["final_time"] == pytest.approx(1.0)
    assert summary["error"] is None and not summary["interrupted"]
    assert len(summary["cells"]) == 4 and summary["clusters"][0]["velocity"][0] > 0.0
    # final.ron continues the run.
    sim = cellflow.Simulation.from_file(out / "final.ron")
    assert sim.time == pytest.approx(1.0) and sim.steps == summary["steps"]


def test_run_without_out_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    summary = cellflow.run(t_end=0.05)
    assert summary["scene"] and list(tmp_path.iterdir()) == []


def test_a_run_that_stops_early_raises_with_its_summary(tmp_path):
    with pytest.raises(cellflow.StepError) as info:
        cellflow.run(t_end=5.0, set={"integrator.dt": 0.2}, out=tmp_path / "o")
    e = info.value
    assert e.summary["error"] and e.summary["steps"] == e.step
    assert str(e).startswith("the run stopped early: ")
    assert (tmp_path / "o" / "final.ron").is_file(), "the last good state is kept"


def test_sweep_runs_on_threads_resumes_and_shards(tmp_path):
    spec = REPO / "sweeps" / "fig2c_speed_vs_mu.sweep.ron"
    result = cellflow.sweep(spec, out=tmp_path / "s", threads=2, quick=True)
    assert result["ran"] == result["jobs"] and result["failed"] == 0
    assert all(e["passed"] for e in result["expectations"]), result["expectations"]
    table = result["table"]
    mu, vx = table["params.mu"], table["vx"]
    assert isinstance(mu, np.ndarray) and mu.dtype == np.float64
    assert np.all(np.diff(vx[np.argsort(mu)]) < 0), "speed falls with mu (Eq. 5)"
    assert Path(result["table_path"]).is_file()
    again = cellflow.sweep(spec, out=tmp_path / "s", threads=1, quick=True)
    assert again["ran"] == 0 and again["skipped"] == result["jobs"]
    np.testing.assert_array_equal(again["table"]["vx"], vx)
    shard = cellflow.sweep(spec, out=tmp_path / "t", quick=True, shard="1/2")
    assert shard["ran"] == result["jobs"] // 2 and shard["expectations"] == []
    assert shard["table_path"].endswith("results.shard-1-of-2.csv")
