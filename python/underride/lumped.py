"""Lumped-parameter car (thesis Ch. 4 and 6) and composite crush tubes (Ch. 5).

Quick start::

    import underride
    r = underride.lumped.simulate("lumped-rigid-barrier")
    r.summary["body_accel_peak_ms2"], r.summary["plastic_energy_frac"]["front_frame"]
    r.history["x_body"], r.history["f_front_frame"]      # numpy arrays
    r.plot("lp.png")                                     # Figs 4.12-4.14 kind

    underride.lumped.tube_table()                        # Tables 5.3/5.4 recomputed
    print(underride.lumped.sensitivity("lumped-rigid-barrier",
          ["springs.radiator.clearance_mm", "springs.sheet_metal.force_scale"]).table())

``underride.impact(case)`` runs lumped cases too (``model.car = "lumped"``); this module adds the
plots and the tube tools. Also a small command line used by ``underride lumped --plot``::

    python lumped.py plot HISTORY.csv OUT.png [TITLE]
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence, Union

import numpy as np

try:
    from .plotting import read_csv, save_figure
except ImportError:  # run as a script by the C++ front end (python/underride/<this>.py)
    from plotting import read_csv, save_figure

CaseLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]
Overrides = Union[Mapping[str, Any], Sequence[str], str, None]


def _core():
    from . import _core as core  # imported lazily: the plot command line runs without it

    return core


@dataclass
class LumpedResult:
    """One lumped-car run: ``summary`` (LP measures, energies, ``plastic_energy_frac``),
    ``history`` (numpy arrays: t, x_/v_/a_<mass>, d_/f_/zone_/wp_<spring>, bumper_force, ...),
    ``events`` [(t, kind, value, what)], the resolved case, masses and springs."""

    summary: dict
    history: dict
    events: list
    case_toml: str
    name: str = ""
    speed: float = 0.0
    obstacle: str = ""
    masses: list = field(default_factory=list)
    springs: list = field(default_factory=list)

    def plot(self, path: str | None = None, title: str | None = None):
        """Displacement, velocity, acceleration of the masses (Fig 4.12 / 6.2), plastic work of
        every spring (Fig 4.13 / 6.3), total plastic work and bumper force (Fig 4.14 / 6.4)."""
        return plot_lumped(self.history, path, title or self.name)


def simulate(case: CaseLike, overrides: Overrides = None) -> LumpedResult:
    """Runs a lumped-car case: a TOML path, a preset name or a dict (with ``model.car = "lumped"``
    and ``lumped.vehicle``); ``overrides`` as for ``underride.impact``."""
    if not isinstance(case, (str, dict)) and hasattr(case, "__fspath__"):
        case = str(case)
    out = _core().simulate_lumped(case, overrides)
    hist = {k: np.asarray(v) for k, v in out["history"].items()}
    return LumpedResult(summary=dict(out["summary"]), history=hist, events=list(out["events"]),
                        case_toml=out["case_toml"], name=out["name"], speed=out["speed"],
                        obstacle=out["obstacle"], masses=list(out["masses"]), springs=list(out["springs"]))


def resolve_case(case: CaseLike, overrides: Overrides = None) -> str:
    """The resolved, validated lumped case (vehicle keys included) as TOML text."""
    return _core().resolve_lumped_case(case, overrides)


#: The rigid-barrier measures of thesis 4.5.1 that the calibration targets (summary keys;
#: ``plastic_energy_frac.<spring>`` picks one spring's share).
CALIBRATION_MEASURES = ("body_accel_peak_ms2", "bumper_force_peak_n", "event_duration_s",
                        "body_displacement_time_s", "body_displacement_max_m",
                        "plastic_energy_frac.front_frame", "plastic_energy_frac.sheet_metal",
                        "plastic_energy_total_frac", "final_body_velocity_ms",
                        "plastic_energy_frac.drive_line")


def _override_list(overrides: Overrides) -> list[str]:
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, Mapping):
        return [f"{k}={v}" for k, v in overrides.items()]
    return [str(o) for o in overrides]


def _measure(summary: Mapping[str, Any], key: str) -> float:
    if key.startswith("plastic_energy_frac."):
        return float(summary["plastic_energy_frac"][key.split(".", 1)[1]])
    return float(summary[key])


def _case_number(case_toml: str, key: str) -> float:
    import tomllib

    node: Any = tomllib.loads(case_toml)
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise KeyError(f"'{key}' is not a number of the resolved case")
        node = node[part]
    if isinstance(node, bool) or not isinstance(node, (int, float)):
        raise KeyError(f"'{key}' is not a number of the resolved case (it is {node!r})")
    return float(node)


@dataclass
class Sensitivity:
    """One-at-a-time central differences of summary measures with respect to case parameters:
    ``d[p][m]`` = d m / d ln p (the change of m per 100 % change of p, linearised) from runs at
    p (1 ± step); ``base`` the measures and ``values`` the parameters at the base case."""

    parameters: list
    measures: list
    values: dict
    base: dict
    d: dict
    step: float

    def elasticity(self, p: str, m: str) -> float:
        """d ln m / d ln p."""
        return self.d[p][m] / self.base[m] if self.base[m] != 0.0 else float("nan")

    def table(self) -> str:
        """Elasticities for the peaks, times and lengths; percentage points per 100 % change of
        p for the energy shares (``*_frac``)."""
        short = {m: m.replace("plastic_energy_frac.", "").replace("plastic_energy_", "")
                 for m in self.measures}
        rows = ["parameter (base) | " + " | ".join(short[m] for m in self.measures)]
        rows.append("base | " + " | ".join(f"{self.base[m]:.4g}" for m in self.measures))
        for p in self.parameters:
            cells = []
            for m in self.measures:
                if "frac" in m:
                    cells.append(f"{100.0 * self.d[p][m]:+.1f} pt")
                else:
                    cells.append(f"{self.elasticity(p, m):+.2f}")
            rows.append(f"{p} ({self.values[p]:g}) | " + " | ".join(cells))
        return "\n".join(rows)


def sensitivity(case: CaseLike, parameters: Sequence[str], measures: Sequence[str] = CALIBRATION_MEASURES,
                step: float = 0.1, overrides: Overrides = None) -> Sensitivity:
    """Sensitivity of a lumped case's measures to named numeric case keys (e.g.
    ``springs.radiator.clearance_mm``, ``springs.sheet_metal.force_scale``), by central
    differences at p (1 ± step) around the case's own value (after ``overrides``). A parameter
    whose base value is 0 is refused (no relative step)."""
    if not 0.0 < step < 1.0:
        raise ValueError(f"step must be in (0, 1), given {step}")
    base_sets = _override_list(overrides)
    base_run = simulate(case, base_sets)
    base = {m: _measure(base_run.summary, m) for m in measures}
    values, d = {}, {}
    for p in parameters:
        p0 = _case_number(base_run.case_toml, p)
        if p0 == 0.0:
            raise ValueError(f"'{p}' is 0 in the case: a relative step needs a non-zero value")
        values[p] = p0
        up = simulate(case, base_sets + [f"{p}={p0 * (1.0 + step)!r}"]).summary
        dn = simulate(case, base_sets + [f"{p}={p0 * (1.0 - step)!r}"]).summary
        d[p] = {m: (_measure(up, m) - _measure(dn, m)) / (2.0 * step) for m in measures}
    return Sensitivity(list(parameters), list(measures), values, base, d, step)


def tube_measures(deflection, force, wall_thickness: float, density: float,
                  inner_diameter: float = 0.05, length: float = 0.23) -> dict:
    """Average crush force, absorbed energy, crush efficiency, SSCS and specific energy of a
    force-deflection record (SI units; the true annulus area, and the thesis's half area)."""
    return dict(_core().tube_measures(np.asarray(deflection, float).tolist(), np.asarray(force, float).tolist(),
                                      wall_thickness, density, inner_diameter, length))


def tube_drop_check(energy: float, mass: float, height: float, crush_distance: float) -> dict:
    """Energy a drop test supplies, m g (h + d), and whether ``energy`` exceeds it."""
    return dict(_core().tube_drop_check(energy, mass, height, crush_distance))


def tube_table(path: str = "") -> list[dict]:
    """Tables 5.3/5.4 recomputed from first principles, with the printed/true ratios and flags."""
    return [dict(d) for d in _core().tube_table(path)]


def tube_curve(deflection, peak_force=39.1e3, peak_deflection=0.003, sustained_force=39.1e3,
               densification_start=0.18, lockup_force=400e3, lockup_deflection=0.20,
               magnification=-0.0205, rate=0.0) -> np.ndarray:
    """The tube model's force at ``deflection`` (m), dynamic when ``rate`` (m/s) is not 0."""
    return np.asarray(_core().tube_curve(peak_force, peak_deflection, sustained_force, densification_start,
                                         lockup_force, lockup_deflection, magnification, rate,
                                         np.asarray(deflection, float).ravel().tolist()))


# ---- plots ------------------------------------------------------------------------------------

def _mpl():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _names(history: Mapping[str, Any], prefix: str) -> list[str]:
    return [k[len(prefix):] for k in history if k.startswith(prefix)]


def plot_lumped(history: Mapping[str, Any], path: str | None = None, title: str = ""):
    """Thesis-style figure of a lumped run (Figs 4.12-4.14 / 6.2-6.4 kind)."""
    plt = _mpl()
    t = 1e3 * np.asarray(history["t"])
    masses = [m for m in _names(history, "x_")]
    springs = _names(history, "wp_")
    fig, axes = plt.subplots(5, 1, figsize=(7.5, 12.0), sharex=True)
    for m in masses:
        axes[0].plot(t, history["x_" + m], label=m)
        axes[1].plot(t, history["v_" + m], label=m)
        if m not in ("bumper", "crush_attachment"):
            axes[2].plot(t, history["a_" + m], label=m)
    axes[0].set_ylabel("displacement (m)")
    axes[1].set_ylabel("velocity (m/s)")
    axes[2].set_ylabel("acceleration (m/s$^2$)")
    for s in springs:
        axes[3].plot(t, 1e-3 * np.asarray(history["wp_" + s]), label=s)
    axes[3].set_ylabel("plastic work (kJ)")
    axes[4].plot(t, 1e-3 * np.asarray(history["plastic_energy"]), "k-", label="total plastic work (kJ)")
    axes[4].plot(t, 1e-3 * np.asarray(history["bumper_force"]), "r-", label="bumper force (kN)")
    if "damper_energy" in history and np.max(np.abs(history["damper_energy"])) > 0:
        axes[4].plot(t, 1e-3 * np.asarray(history["damper_energy"]), "b--", label="guard damper (kJ)")
    axes[4].set_ylabel("kJ / kN")
    axes[4].set_xlabel("time (ms)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
    return save_figure(fig, path, title)


def main(argv: list[str]) -> int:
    if len(argv) < 3 or argv[0] != "plot":
        print("usage: python lumped.py plot HISTORY.csv OUT.png [TITLE]", file=sys.stderr)
        return 2
    plot_lumped(read_csv(argv[1]), argv[2], argv[3] if len(argv) > 3 else "")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
