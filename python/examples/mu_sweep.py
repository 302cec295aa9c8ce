"""Sweep the internal viscosity mu of the round migrating cell and plot its steady
speed against Eq. 5, V = a / (eta R (1 + 2 mu / (eta R^2))).

    python python/examples/mu_sweep.py                 # writes mu_sweep.png
    python python/examples/mu_sweep.py --quick --out /tmp/mu.png

Each mu runs in its own thread: the simulation releases the GIL while it steps, so
the runs share the machine's cores.
"""

import argparse
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt
import numpy as np

import cellflow
from cellflow.analytic import round_cell_speed

REPO = Path(__file__).resolve().parents[2]
SCENE = REPO / "scenes" / "fig2a_round_cell.ron"
A, ETA = 0.1, 1.0  # polarity strength and substrate friction, set in every run


def parameters(mu):
    """The scene's overrides for one run."""
    return {"params.mu": mu, "tension.a": A, "params.eta_par": ETA, "params.eta_perp": ETA}


def steady_speed(mu, t_start, t_end):
    """The cell's centroid speed along x over [t_start, t_end] at internal viscosity mu."""
    sim = cellflow.Simulation.from_file(SCENE, set=parameters(mu))
    sim.run_until(t_start)
    x0 = sim.cells()[0]["centroid"][0]
    t0 = sim.time
    sim.run_until(t_end)
    return (sim.cells()[0]["centroid"][0] - x0) / (sim.time - t0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("mu_sweep.png"), help="figure file")
    parser.add_argument("--quick", action="store_true", help="fewer mu values, shorter runs")
    args = parser.parse_args()

    mus = [0.0, 0.5, 2.0] if args.quick else [0.0, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0]
    t_start, t_end = (4.0, 8.0) if args.quick else (10.0, 20.0)
    with ThreadPoolExecutor() as pool:
        speeds = list(pool.map(lambda mu: steady_speed(mu, t_start, t_end), mus))

    # Eq. 5's radius: that of the circle of the cell's area.
    cell = cellflow.Simulation.from_file(SCENE, set=parameters(0.0)).cells()[0]
    radius = np.sqrt(cell["area"] / np.pi)
    curve_mu = np.linspace(0.0, max(mus), 200)
    curve = [round_cell_speed(A, radius, ETA, m) for m in curve_mu]

    print(f"{'mu':>6} {'V (sim)':>10} {'V (Eq. 5)':>10} {'error':>8}")
    for mu, v in zip(mus, speeds):
        ref = round_cell_speed(A, radius, ETA, mu)
        print(f"{mu:6.2f} {v:10.5f} {ref:10.5f} {100 * (v / ref - 1):+7.2f}%")

    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(curve_mu, curve, "k-", label="Eq. 5")
    ax.plot(mus, speeds, "o", color="tab:red", label=f"cellflow (t {t_start:g}-{t_end:g})")
    ax.set_xlabel(r"internal viscosity $\mu$")
    ax.set_ylabel("steady speed V")
    ax.set_title(f"Round cell, a = {A}, R = {radius:.3f}")
    ax.set_ylim(bottom=0)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(f"figure: {args.out}")


if __name__ == "__main__":
    main()
