"""Errors reach Python as exceptions with the CLI's located message and its parts."""

import math

import pytest

import cellflow


def test_a_wrong_value_in_a_file_is_located(tmp_path, round_cell):
    text = round_cell.read_text().replace("mu: 0.0", "mu: -2.0")
    lines = text.splitlines()
    line = next(k for k, l in enumerate(lines, 1) if "mu: -2.0" in l)
    path = tmp_path / "bad.ron"
    path.write_text(text)
    with pytest.raises(cellflow.SceneError) as info:
        cellflow.Simulation.from_file(path)
    e = info.value
    assert e.file == str(path)
    assert e.line == line
    assert e.column == lines[line - 1].index("mu: -2.0") + 1
    assert e.field == "params.mu"
    assert "mu" in e.reason and e.help
    assert str(e).startswith(f"{path}:{line}:{e.column}: error at `params.mu`")
    assert isinstance(e, cellflow.CellflowError)


def test_a_wrong_override_names_how_it_was_written(round_cell):
    with pytest.raises(cellflow.SceneError) as info:
        cellflow.Simulation.from_file(round_cell, set={"params.mux": 0.1})
    e = info.value
    assert e.file == "set={'params.mux': 0.1}"
    assert e.field == "params.mux"
    assert "eta_par" in e.help, "the help lists the keys there are"
    with pytest.raises(cellflow.SceneError) as info:
        cellflow.Simulation.from_file(round_cell, t_end=-1.0)
    assert info.value.file == "t_end=-1.0" and info.value.field == "run.t_end"


def test_set_refuses_unknown_paths_wrong_values_and_the_initial_state(round_cell):
    sim = cellflow.Simulation.from_file(round_cell)
    for path, value in [("params.mu", -1), ("params.nope", 1.0), ("seed", 3), ("params.mu", math.nan)]:
        with pytest.raises(cellflow.SceneError) as info:
            sim.set(path, value)
        assert info.value.field == path
        assert info.value.file.startswith(f"set('{path}'") or info.value.file.startswith(f'set("{path}"')
    with pytest.raises(TypeError):
        sim.set("params.mu", [0.1])
    sim.step(3)  # nothing changed: the simulation still runs


def test_a_failed_step_raises_step_error_and_keeps_the_last_good_state():
    sim = cellflow.Simulation.default(set={"integrator.dt": 0.2})
    with pytest.raises(cellflow.StepError) as info:
        sim.step(100)
    e = info.value
    assert e.step == sim.steps, "the state stays at the last good step"
    assert e.time == pytest.approx(sim.time)
    assert e.dt == pytest.approx(0.2)
    assert e.remedy and e.failure
    assert e.cell is None or e.cell in [c["id"] for c in sim.cells()]
    assert str(e).startswith(f"step {e.step}")
    assert e.summary is None


def test_missing_files_and_bad_arguments():
    with pytest.raises(cellflow.SceneError) as info:
        cellflow.Simulation.from_file("no/such/scene.ron")
    assert "no/such/scene.ron" in str(info.value)
    sim = cellflow.Simulation.default()
    with pytest.raises(ValueError):
        sim.run_until(math.inf)
    with pytest.raises(OverflowError):
        sim.step(-1)
    with pytest.raises(OSError):
        cellflow.sweep("no/such.sweep.ron")
    with pytest.raises(ValueError):
        cellflow.sweep("no/such.sweep.ron", shard="3/2")
