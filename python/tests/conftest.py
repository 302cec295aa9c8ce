"""Shared paths of the Python tests: the repository's scenes and sweeps."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENES = REPO / "scenes"


@pytest.fixture
def round_cell():
    """The Fig. 2A round cell scene file."""
    return SCENES / "fig2a_round_cell.ron"


@pytest.fixture
def cluster_n4():
    """The Fig. 4 four-cell cluster scene file."""
    return SCENES / "fig4_cluster_n4.ron"
