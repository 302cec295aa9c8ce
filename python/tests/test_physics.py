"""Physics through the Python layer: the round cell's steady speed against Eq. 5."""

import numpy as np
import pytest

import cellflow
from cellflow.analytic import round_cell_speed


@pytest.mark.parametrize("mu", [0.0, 0.5, 1.0])
def test_round_cell_speed_follows_eq5(round_cell, mu):
    """The centroid speed over t 6-12 is within 3 % of Eq. 5 (the paper's mesh gives
    -2 % at mu = 0 from its discretisation; a wrong friction, viscosity or tension
    rule misses by far more)."""
    sim = cellflow.Simulation.from_file(round_cell, set={"params.mu": mu})
    sim.run_until(6.0)
    x0, t0 = sim.cells()[0]["centroid"][0], sim.time
    sim.run_until(12.0)
    (cell,) = sim.cells()
    speed = (cell["centroid"][0] - x0) / (sim.time - t0)
    radius = np.sqrt(cell["area"] / np.pi)
    expected = round_cell_speed(0.1, radius, 1.0, mu)
    assert speed == pytest.approx(expected, rel=0.03)
    # The instantaneous velocity agrees with the displacement, and y stays put
    # (remesh events that are not mirror pairs move it by about 1e-6).
    assert cell["velocity"][0] == pytest.approx(speed, rel=0.05)
    assert abs(cell["centroid"][1]) < 1e-4


def test_run_summary_speed_follows_eq5(round_cell):
    summary = cellflow.run(round_cell, t_end=12.0, set={"params.mu": 0.5})
    (cluster,) = summary["clusters"]
    assert cluster["speed"] == pytest.approx(round_cell_speed(0.1, 1.0, 1.0, 0.5), rel=0.03)


def test_potential_energy_descends_without_polarity(round_cell):
    """With the polarity switched off the migrating cell only relaxes: the potential
    (area, perimeter and surface tension) never rises from one sample to the next."""
    sim = cellflow.Simulation.from_file(round_cell)
    sim.run_until(3.0)
    sim.set("tension.a", 0.0)
    energy = [sim.energy()]
    for _ in range(10):
        sim.step(100)
        energy.append(sim.energy())
    assert all(b <= a for a, b in zip(energy, energy[1:])), energy
    assert energy[-1] < energy[0]
