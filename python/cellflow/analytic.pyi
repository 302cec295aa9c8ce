def round_cell_speed(a: float, radius: float, eta: float, mu: float) -> float:
    """Steady speed of the round migrating cell, Eq. 5: a / (eta R (1 + 2 mu / (eta R^2)))."""

def walls_speed(d: float, a: float, eta: float, a0: float) -> float:
    """Steady speed of a cell between walls at y = +-d, Eq. 6 (quadrature)."""

def shrinking_circle_radius(t: float, r0: float, gamma: float, eta: float, mu: float) -> float:
    """Radius at time t of the isotropically shrinking circle (Fig. 1C); NaN once vanished."""
