"""The paper's analytical results (the Rust library's, not re-implemented here).

    from cellflow.analytic import round_cell_speed
    round_cell_speed(a=0.1, radius=1.0, eta=1.0, mu=0.5)   # Eq. 5
"""

from ._cellflow import round_cell_speed, shrinking_circle_radius, walls_speed

__all__ = ["round_cell_speed", "shrinking_circle_radius", "walls_speed"]
