"""cellflow: K. Sato's 2D cell membrane model of cells migrating on a substrate.

Cells are counter-clockwise polygons; adhering cells share the nodes and segments of
their common boundary, and every node is kept in force balance between a potential
(area, perimeter, bending, polarity-dependent surface tension, walls) and substrate
friction plus internal viscosity.

    import cellflow
    sim = cellflow.Simulation.from_file("scenes/fig2a_round_cell.ron", set={"params.mu": 0.1})
    sim.run_until(5.0)
    xy = sim.positions()          # numpy (n_nodes, 2)
    summary = cellflow.run("scenes/fig4_cluster_n4.ron", t_end=10, out="out/n4")

See docs/python.md for the whole API.
"""

from . import analytic
from ._cellflow import (
    CellflowError,
    SceneError,
    Simulation,
    StepError,
    __version__,
    run,
    sweep,
)

__all__ = [
    "CellflowError",
    "SceneError",
    "Simulation",
    "StepError",
    "__version__",
    "analytic",
    "run",
    "sweep",
]
