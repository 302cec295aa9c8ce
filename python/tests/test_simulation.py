"""The Simulation API: building, stepping, reading as numpy arrays, editing, saving."""

import numpy as np
import pytest

import cellflow
from conftest import SCENES


def test_from_file_applies_overrides_and_steps_to_the_end_time(round_cell):
    sim = cellflow.Simulation.from_file(round_cell, set={"params.mu": 0.1, "integrator.dt": 2e-4})
    assert sim.time == 0.0 and sim.steps == 0
    assert sim.dt == pytest.approx(2e-4)
    sim.run_until(0.5)
    assert sim.time == pytest.approx(0.5)
    assert sim.steps == 2500
    sim.step(10)
    assert sim.steps == 2510
    sim.step()
    assert sim.steps == 2511
    assert sim.time == pytest.approx(0.5 + 11 * 2e-4)


def test_node_arrays_have_one_row_per_node_and_are_copies(round_cell):
    sim = cellflow.Simulation.from_file(round_cell)
    sim.run_until(0.2)
    pos, vel, ids = sim.positions(), sim.velocities(), sim.node_ids()
    n = len(ids)
    assert pos.shape == (n, 2) and pos.dtype == np.float64
    assert vel.shape == (n, 2) and vel.dtype == np.float64
    assert ids.shape == (n,) and ids.dtype == np.uint32
    assert len(set(ids.tolist())) == n, "node ids are unique"
    # The cell's ring names exactly the nodes there are.
    (cell,) = sim.cells()
    assert sorted(cell["nodes"].tolist()) == sorted(ids.tolist())
    assert cell["nodes"].dtype == np.uint32
    # Writing to a copy changes nothing in the simulation.
    pos[:] = 0.0
    assert np.abs(sim.positions()).max() > 0.5
    # Velocities are those of the last step: the displacement over dt.
    before, dt = sim.positions(), sim.dt
    sim.step()
    assert sim.node_ids().tolist() == ids.tolist(), "no remesh edit in this step"
    np.testing.assert_allclose(sim.velocities(), (sim.positions() - before) / dt, rtol=1e-9, atol=1e-12)


def test_cells_and_clusters_agree_with_the_positions(cluster_n4):
    sim = cellflow.Simulation.from_file(cluster_n4)
    sim.run_until(0.3)
    cells = sim.cells()
    assert [c["id"] for c in cells] == sorted(c["id"] for c in cells)
    pos = dict(zip(sim.node_ids().tolist(), sim.positions()))
    for c in cells:
        ring = np.array([pos[i] for i in c["nodes"].tolist()])
        x, y = ring[:, 0], ring[:, 1]
        area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        assert area == pytest.approx(c["area"], rel=1e-12), "rings are counter-clockwise"
        perimeter = np.sum(np.linalg.norm(ring - np.roll(ring, -1, axis=0), axis=1))
        assert perimeter == pytest.approx(c["perimeter"], rel=1e-12)
        assert c["centroid"].shape == (2,) and c["velocity"].shape == (2,)
        assert c["cluster"] == 0
    (cluster,) = sim.clusters()
    assert sorted(cluster["cells"].tolist()) == [c["id"] for c in cells]
    areas = np.array([c["area"] for c in cells])
    centroids = np.array([c["centroid"] for c in cells])
    assert cluster["centroid"] == pytest.approx((areas[:, None] * centroids).sum(0) / areas.sum())
    assert cluster["velocity"][0] > 0.0, "the cluster migrates along +x"
    assert isinstance(cluster["omega"], float)


def test_cell_table_columns_match_the_cell_dicts(cluster_n4):
    sim = cellflow.Simulation.from_file(cluster_n4)
    sim.step(50)
    table, cells = sim.cell_table(), sim.cells()
    lengths = {name: len(col) for name, col in table.items()}
    assert set(lengths.values()) == {len(cells)}
    assert table["id"].dtype == np.uint32 and table["area"].dtype == np.float64
    for k, c in enumerate(cells):
        assert table["id"][k] == c["id"]
        assert table["n_nodes"][k] == len(c["nodes"])
        assert table["area"][k] == c["area"]
        assert (table["centroid_x"][k], table["centroid_y"][k]) == tuple(c["centroid"])
        assert (table["velocity_x"][k], table["velocity_y"][k]) == tuple(c["velocity"])
        assert table["polarity"][k] == c["polarity"]


def test_set_applies_from_the_next_step():
    sim = cellflow.Simulation.default()
    sim.step(20)
    before = sim.clusters()[0]["velocity"][0]
    sim.set("tension.a", 0.0)  # no polarity: the cluster stops migrating
    sim.step(2000)
    after = sim.clusters()[0]["velocity"][0]
    assert abs(after) < 0.1 * abs(before)
    sim.set("integrator.dt", 5e-5)
    assert sim.dt == pytest.approx(5e-5)


def test_a_saved_state_continues_the_run(tmp_path, round_cell):
    whole = cellflow.Simulation.from_file(round_cell)
    whole.run_until(1.0)
    half = cellflow.Simulation.from_file(round_cell)
    half.run_until(0.5)
    half.save(tmp_path / "state.ron")
    assert "version" in half.to_ron()
    resumed = cellflow.Simulation.from_file(tmp_path / "state.ron")
    assert resumed.time == pytest.approx(0.5) and resumed.steps == half.steps
    resumed.run_until(1.0)
    assert resumed.steps == whole.steps
    assert resumed.node_ids().tolist() == whole.node_ids().tolist()
    np.testing.assert_allclose(resumed.positions(), whole.positions(), rtol=0, atol=1e-9)


def test_from_ron_and_default_build_simulations(round_cell):
    sim = cellflow.Simulation.from_ron(round_cell.read_text())
    assert len(sim.cells()) == 1
    default = cellflow.Simulation.default(t_end=1.0)
    assert len(default.cells()) == 4
    assert "cells" in repr(default)
    assert default.energy() > 0.0


def test_events_report_attachments():
    sim = cellflow.Simulation.from_file(SCENES / "contact_head_on.ron")
    assert sim.events() == []
    assert len(sim.clusters()) == 2
    sim.run_until(2.0)
    events = sim.events()
    assert events, "the two cells meet at t ~ 1.3 and attach"
    first = events[0]
    assert first["kind"] == "attachment"
    assert sorted(first["cells"].tolist()) == [0, 1]
    assert 0.5 < first["time"] < 2.0 and first["step"] > 0
    assert first["nodes"].dtype == np.uint32
    assert len(sim.clusters()) == 1


def test_threads_are_settable_and_change_no_bit(cluster_n4):
    default = cellflow.Simulation.from_file(cluster_n4)
    assert default.threads >= 1
    one = cellflow.Simulation.from_file(cluster_n4)
    one.threads = 1
    assert one.threads == 1
    two = cellflow.Simulation.from_file(cluster_n4)
    two.threads = 2
    for sim in (one, two):
        sim.step(200)
    assert np.array_equal(one.positions(), two.positions())
    with pytest.raises(ValueError, match="--threads"):
        one.threads = 0
    assert one.threads == 1
