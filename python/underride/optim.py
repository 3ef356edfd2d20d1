"""Design optimisation, Pareto fronts and parameter identification (thesis §2.6, §3.5).

Mirrors ``underride optimize``, ``underride pareto`` and ``underride fit``::

    import underride.optim as uo
    r = uo.optimize("thesis-arbitrary", constraints=(0.15, 0.75))
    r["design"], r["objective"], r["start"]["objective"]
    front = uo.pareto("thesis-arbitrary", mu_d=[0.1, 0.15, 0.2])
    fit = uo.fit("thesis-hil-damper", "data/references/thesis-hil/targets.toml")
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

from . import _core
from .optim_plot import THESIS_TABLE_3_3, plot_pareto  # noqa: F401

Variables = Sequence[tuple[str, float, float]]


def solvers() -> list[str]:
    """Names of the optimisation backends (the registry, sorted)."""
    return list(_core.optim_solver_names())


def default_variables() -> None:
    """None selects the thesis's nine design variables with their default bounds."""
    return None


def optimize(case: Any, constraints: tuple[float, float], solver: str = "ipopt",
             weights: Sequence[float] | None = None, variables: Variables | None = None,
             scenarios: Any = None, aggregate: str = "expected", overrides: Any = None,
             start: Sequence[float] | None = None, max_iterations: int = 200,
             starts: int = 8, restarts: int = 2, pulse_samples: int = 120) -> dict:
    """Minimises a1 mu_d + a2 mu_a + a3/mu_e subject to mu_d <= q1, mu_a <= q2 (eq 2.41).

    ``scenarios`` is a scenario TOML path or a list of dicts
    (``[{"name": "s30", "weight": 1, "impact.speed_kmh": 30}, ...]``); ``aggregate`` is
    "expected" or "worst_case"; ``restarts`` and ``pulse_samples`` as ``--restarts`` and
    ``--pulse-samples`` (docs/optimisation.md). Returns the same fields as
    ``underride optimize --json``.
    """
    q1, q2 = constraints
    return dict(_core.optimize_design(case, float(q1), float(q2), solver,
                                      None if weights is None else list(weights),
                                      None if variables is None else list(variables),
                                      scenarios, aggregate, overrides,
                                      None if start is None else list(start),
                                      int(max_iterations), int(starts), int(restarts),
                                      int(pulse_samples)))


def evaluate(case: Any, design: Mapping[str, float], constraints: tuple[float, float] = (0.1, 1.0),
             weights: Sequence[float] | None = None, overrides: Any = None) -> dict:
    """Objective, mu_d, mu_a, mu_e and constraints of one design {case key: value}."""
    return dict(_core.evaluate_design(case, dict(design), float(constraints[0]), float(constraints[1]),
                                      None if weights is None else list(weights), overrides))


def pareto(case: Any, mu_d: Sequence[float], solver: str = "nlopt_slsqp",
           variables: Variables | None = None, overrides: Any = None) -> list[dict]:
    """Epsilon-constraint front: for each eps in ``mu_d``, min mu_a s.t. mu_d <= eps."""
    return [dict(p) for p in _core.pareto_front(case, [float(e) for e in mu_d], solver,
                                                None if variables is None else list(variables),
                                                overrides)]


def pareto_table(front: Sequence[Mapping]) -> dict:
    """Columns (numpy arrays) of a ``pareto()`` result, in the layout of ``pareto.csv``:
    epsilon, feasible, mu_d, mu_a, mu_e, intrusion_max_m, accel_peak_ms2 (a lumped car:
    body_accel_peak_ms2) — ready for ``plot_pareto``."""
    import numpy as np

    lumped = bool(front) and front[0].get("model") == "lumped_impact"
    accel = "body_accel_peak_ms2" if lumped else "accel_peak_ms2"
    cols: dict = {k: [] for k in ("epsilon", "feasible", "mu_d", "mu_a", "mu_e", "intrusion_max_m", accel)}
    for p in front:
        summary = p["scenarios"][0]["summary"]
        cols["epsilon"].append(p["epsilon"])
        cols["feasible"].append(1.0 if p["feasible"] else 0.0)
        for k in ("mu_d", "mu_a", "mu_e"):
            cols[k].append(p[k])
        cols["intrusion_max_m"].append(summary["intrusion_max_m"])
        cols[accel].append(summary[accel])
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}


def fit(case: Any, targets: str, parameters: Variables | None = None, overrides: Any = None) -> dict:
    """Least-squares identification of case parameters from a target TOML file (``underride
    fit --target``); returns status, parameters, std_error, residuals, model, sensitivity."""
    return dict(_core.fit_parameters(case, str(targets),
                                     None if parameters is None else list(parameters), overrides))
