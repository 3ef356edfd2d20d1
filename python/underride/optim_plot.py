"""Plots of the optimisation tools (no dependency on the compiled module, so the C++ front end can
run it as a script)::

    python optim_plot.py pareto PARETO.csv OUT.png [TITLE]
"""
from __future__ import annotations

import sys

import numpy as np

try:
    from .plotting import read_csv, save_figure
except ImportError:  # run as a script by the C++ front end (python/underride/<this>.py)
    from plotting import read_csv, save_figure

#: Table 3.3's printed optima (intrusion m, |peak acceleration| m/s^2): Fig 3.28's points.
THESIS_TABLE_3_3 = [(0.300, 312.8), (0.398, 235.4), (0.600, 156.2)]


def plot_pareto(table: dict, path: str | None = None, title: str = ""):
    """Peak acceleration against intrusion of the epsilon-constraint front (thesis Fig 3.28), with
    the closed-form bound a >= v1^2 / (2 x) and Table 3.3's printed optima (rigid car); a lumped
    car's front (column body_accel_peak_ms2) shows its body deceleration, without either."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.asarray(table["intrusion_max_m"], dtype=float)
    lumped = "body_accel_peak_ms2" in table
    a = np.asarray(table["body_accel_peak_ms2" if lumped else "accel_peak_ms2"], dtype=float)
    feas = np.asarray(table["feasible"], dtype=float) > 0.5
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(x[feas], a[feas], "ko-", label="optimal guard (this model)")
    if np.any(~feas):
        ax.plot(x[~feas], a[~feas], "kx", ms=8, label="no feasible optimum found")
    if "bound_accel_ms2" in table:
        xb = np.linspace(max(0.05, 0.8 * np.nanmin(x)), 1.05 * max(np.nanmax(x), 0.6), 200)
        v1sq = float(np.nanmedian(np.asarray(table["bound_accel_ms2"]) * 2.0 * x))
        ax.plot(xb, v1sq / (2.0 * xb), "k:", label=r"bound $v_1^2/(2x)$ (constant deceleration)")
    if not lumped:
        tx, ta = zip(*THESIS_TABLE_3_3)
        ax.plot(tx, ta, "s", mfc="none", mec="0.4", ms=8, label="Table 3.3 printed optima (thesis)")
    ax.set_xlabel("maximum intrusion (m)")
    ax.set_ylabel("peak body deceleration (m/s$^2$)" if lumped else "peak car deceleration (m/s$^2$)")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        ax.set_title(title)
    return save_figure(fig, path)


def main(argv: list[str]) -> int:
    if len(argv) < 3 or argv[0] != "pareto":
        print("usage: optim_plot.py pareto PARETO.csv OUT.png [TITLE]", file=sys.stderr)
        return 2
    plot_pareto(read_csv(argv[1]), argv[2], argv[3] if len(argv) > 3 else "")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
