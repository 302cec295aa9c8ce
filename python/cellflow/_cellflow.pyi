"""Type stubs of the Rust extension cellflow._cellflow (re-exported by cellflow)."""

import os
from typing import Any, Dict, List, Mapping, Optional, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, "os.PathLike[str]"]
Value = Union[bool, int, float, str]

class CellflowError(Exception):
    """Base class of every error cellflow raises."""

class SceneError(CellflowError):
    """A scene (file, text or override) that cannot be run.

    str(error) is the message the command line prints, e.g.
    "scenes/a.ron:12:9: error at `params.mu`: ... help: ...".
    """

    file: Optional[str]
    """The file, or how the override was written (e.g. "set={'params.mu': -1}")."""
    line: Optional[int]
    """1-based line in the file, None when unknown."""
    column: Optional[int]
    """1-based column in the file, None when unknown."""
    field: Optional[str]
    """The dotted path of the wrong value, e.g. "params.mu"."""
    reason: str
    """What is wrong."""
    help: Optional[str]
    """What to write instead, or None."""

class StepError(CellflowError):
    """A step that could not be completed; the simulation stays at the last good step."""

    step: int
    """Index of the failed step (the steps taken before it)."""
    time: Optional[float]
    """Simulated time at the start of the failed step."""
    dt: Optional[float]
    """The time step tried."""
    failure: Optional[str]
    """What went wrong."""
    cells: List[int]
    """Stable ids of the cells where it happened (two for a crossing)."""
    cell: Optional[int]
    """The first of cells, or None."""
    node: Optional[int]
    """Stable id of the node where it happened, or None."""
    remedy: Optional[str]
    """What to change (a smaller dt, the implicit integrator, ...)."""
    summary: Optional[Dict[str, Any]]
    """From cellflow.run: the run's summary (the other fields but step are None)."""

class Cell(TypedDict):
    """One cell, as Simulation.cells() gives it."""

    id: int
    nodes: npt.NDArray[np.uint32]
    area: float
    perimeter: float
    centroid: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    polarity: float
    cluster: int

class Cluster(TypedDict):
    """One cluster of adhering cells, as Simulation.clusters() gives it."""

    cells: npt.NDArray[np.uint32]
    centroid: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    omega: float
    n_z: float
    zeta: float

class Event(TypedDict):
    """One topology event, as Simulation.events() gives it."""

    time: float
    step: int
    kind: str
    cells: npt.NDArray[np.uint32]
    nodes: npt.NDArray[np.uint32]

class Simulation:
    """One running simulation of a scene.

    Build it with Simulation.from_file(path, set={...}), Simulation.from_ron(text) or
    Simulation.default(); advance it with step(n) or run_until(t) (both release the
    GIL and stop on Ctrl-C after the current step); read it with positions(),
    velocities(), node_ids(), cells(), cell_table(), clusters() and events(); edit it
    with set(path, value); save it with save(path). Reads return copies.
    """

    @staticmethod
    def from_file(
        path: PathLike,
        set: Optional[Mapping[str, Value]] = None,
        t_end: Optional[float] = None,
    ) -> "Simulation":
        """Loads a scene file, applies `set` ({dotted path: value}) and `t_end`, and builds it.

        Raises SceneError (file, line, column, field, help) if the file or an override is wrong.
        """
    @staticmethod
    def default(
        set: Optional[Mapping[str, Value]] = None, t_end: Optional[float] = None
    ) -> "Simulation":
        """The built-in default scene (a migrating four-cell cluster), with `set` and `t_end`."""
    @staticmethod
    def from_ron(text: str) -> "Simulation":
        """Builds the scene written in RON (the scene-file format) in `text`."""
    def step(self, n: int = 1) -> None:
        """Takes `n` steps with the GIL released.

        Raises StepError if a step fails (the state stays at the last good step) and
        KeyboardInterrupt on Ctrl-C (after the current step).
        """
    def run_until(self, t: float) -> None:
        """Steps until the simulated time reaches `t` (to within half a step)."""
    @property
    def time(self) -> float:
        """Simulated time."""
    @property
    def steps(self) -> int:
        """Steps taken since the scene's start."""
    @property
    def dt(self) -> float:
        """The time step (the next step's, when adaptive)."""
    @property
    def threads(self) -> int:
        """Threads the step runs on (one per core unless set; the same bits on any
        number; tissues of fewer than 65 536 nodes step on the calling thread)."""
    @threads.setter
    def threads(self, threads: int) -> None:
        """Sets the threads (1: the calling thread only); ValueError for 0."""
    def positions(self) -> npt.NDArray[np.float64]:
        """Node positions, shape (n_nodes, 2), rows in the order of node_ids()."""
    def velocities(self) -> npt.NDArray[np.float64]:
        """Node velocities over the last step, shape (n_nodes, 2), rows as node_ids()."""
    def node_ids(self) -> npt.NDArray[np.uint32]:
        """Stable node ids, shape (n_nodes,): the row order of positions() and velocities()."""
    def cells(self) -> List[Cell]:
        """Every cell by ascending id, as dicts."""
    def cell_table(self) -> Dict[str, np.ndarray]:
        """The cells as columns of equal-length arrays (pandas.DataFrame(...) makes a table).

        Columns: id, cluster, n_nodes (uint32); area, perimeter, centroid_x, centroid_y,
        velocity_x, velocity_y, radius, polarity, effective_polarity (float64).
        """
    def clusters(self) -> List[Cluster]:
        """Every cluster of adhering cells, numbered in order of their lowest cell id."""
    def events(self) -> List[Event]:
        """The topology events so far (attachment, detachment, neighbour_exchange)."""
    def energy(self) -> float:
        """The potential energy U of the current state."""
    def set(self, path: str, value: Value) -> None:
        """Sets the scene value at dotted `path` (e.g. 'tension.a') from the next step on.

        Validated as a scene file would be; raises SceneError for an unknown path, a
        wrong value or a value of the initial state (nothing changes then).
        """
    def to_ron(self) -> str:
        """The current state as scene-file text that continues the run."""
    def save(self, path: PathLike) -> None:
        """Writes the current state atomically to `path` as a scene that continues the run."""

def run(
    scene: Optional[PathLike] = None,
    t_end: Optional[float] = None,
    out: Optional[PathLike] = None,
    set: Optional[Mapping[str, Value]] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Runs a scene headless as `cellflow run` does and returns its summary (summary.json).

    threads: the threads the step runs on (default: one per core; same bits on any number).

    scene defaults to the built-in default scene; out is the directory of the time
    series, summary.json and final.ron (nothing is written without it). Raises
    SceneError, StepError (with .summary) if the run stopped early, OSError if the
    outputs cannot be written; Ctrl-C stops the run cleanly and raises KeyboardInterrupt.
    """

def sweep(
    spec: PathLike,
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    quick: bool = False,
    shard: Optional[str] = None,
) -> Dict[str, Any]:
    """Runs a parameter sweep (.sweep.ron) as `cellflow sweep` does, on `threads` workers.

    Returns table (columns), table_path, jobs, ran, skipped, failed and expectations.
    out defaults to out/sweeps/<name>; shard='i/n' runs one slice; calling again resumes.
    """

def round_cell_speed(a: float, radius: float, eta: float, mu: float) -> float:
    """Steady speed of the round migrating cell, Eq. 5."""

def walls_speed(d: float, a: float, eta: float, a0: float) -> float:
    """Steady speed of a cell between walls at y = +-d, Eq. 6."""

def shrinking_circle_radius(t: float, r0: float, gamma: float, eta: float, mu: float) -> float:
    """Radius at time t of the isotropically shrinking circle (Fig. 1C)."""
