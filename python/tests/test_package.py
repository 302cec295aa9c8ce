"""The installed package: stubs for everything it exports, docstrings, the example."""

import ast
import os
import subprocess
import sys
from importlib import resources

import cellflow
from cellflow import _cellflow
from conftest import REPO


def stub_names():
    """Top-level names and Simulation's members declared in the shipped stub."""
    tree = ast.parse(resources.files("cellflow").joinpath("_cellflow.pyi").read_text())
    top, members = set(), set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef) and node.name == "Simulation":
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    return top, members


def test_the_stub_declares_everything_the_extension_exports():
    top, members = stub_names()
    exported = {n for n in dir(_cellflow) if not n.startswith("_")} | {"__version__"}
    assert exported <= top, exported - top
    methods = {n for n in dir(cellflow.Simulation) if not n.startswith("_")}
    assert methods == members, methods ^ members


def test_every_export_explains_itself():
    assert resources.files("cellflow").joinpath("py.typed").is_file()
    for name in cellflow.__all__:
        if name != "__version__":
            assert getattr(cellflow, name).__doc__, name
    for name in dir(cellflow.Simulation):
        if not name.startswith("_"):
            assert getattr(cellflow.Simulation, name).__doc__, name
    assert "Eq. 5" in cellflow.analytic.round_cell_speed.__doc__


def test_the_mu_sweep_example_plots_eq5(tmp_path):
    figure = tmp_path / "mu.png"
    done = subprocess.run(
        [sys.executable, str(REPO / "python" / "examples" / "mu_sweep.py"), "--quick", "--out", str(figure)],
        capture_output=True,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    rows = [l.split() for l in done.stdout.splitlines() if l.strip() and l.split()[0][0].isdigit()]
    assert len(rows) == 3
    for mu, v, ref, err in rows:
        assert abs(float(err.rstrip("%"))) < 3.0, (mu, v, ref)
    assert figure.stat().st_size > 10_000
