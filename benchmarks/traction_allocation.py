"""Cost of one allocation: pseudo-inverse, load-weighted, constrained (box QP) and scipy's BVLS.

Times each allocator on the paper rover's B_r at its start state with the demands of a short
ORS run (``scenarios/paper.toml``, 0.2 s), at μ = 1 (feasible, no bound active) and μ = 0.05
(infeasible: every wheel at its traction bound), and ``scipy.optimize.lsq_linear(method="bvls")``
on the same boxed fit (phase 1 only; it does not do phase 2). Writes
``benchmarks/results_traction_allocation.json``.

Usage: ``python benchmarks/traction_allocation.py``.
"""

from __future__ import annotations

import json
import timeit
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import lsq_linear

from pfaffian.control.allocation import PseudoInverseAllocator
from pfaffian.control.traction import LoadWeightedAllocator
from pfaffian.experiments.case import build_case
from pfaffian.experiments.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parents[1]


def first_demand(case) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    """B_r and the required force b (eq. 11) of the case's first update."""
    model, tracker = case.model, case.tracker
    q, eta = case.q0, case.eta0
    y_d, y_dot_d, y_ddot_d = case.reference.table().at(0)
    int_e, int2_e = tracker.initial_integral_states(q, eta, y_d, y_dot_d)
    sample = tracker.evaluate(q, eta, int_e, int2_e, y_d, y_dot_d, y_ddot_d)
    B = np.ascontiguousarray(model.B_r(q))
    b = model.bias(q, eta) + model.M_r(q) @ np.linalg.solve(model.F(q), sample.u - model.w(q, eta))
    return B, b


def timings(mu: float, base: Scenario) -> dict[str, float | bool]:
    """Best time per call of each allocator on the first demand of the case at μ, µs."""
    case = build_case(
        base.with_changes(
            {"contact": {"friction_coefficient": mu}, "allocation": {"method": "traction"}}
        ),
        "ors",
    )
    tracker = case.tracker
    B, b = first_demand(case)
    traction = tracker.allocator.traction
    upper = traction.bounds(traction.loads())
    plain, weighted = PseudoInverseAllocator(), LoadWeightedAllocator(traction)
    calls = {
        "pseudo_inverse": lambda: plain.allocate(B, b),
        "load_weighted": lambda: weighted.allocate_checked(B, b),
        "traction": lambda: tracker.allocator.allocate_checked(B, b),
        "scipy_bvls_fit_only": lambda: lsq_linear(B, b, bounds=(-upper, upper), method="bvls"),
    }
    row: dict[str, float | bool] = {
        f"{name}_us": min(timeit.repeat(call, number=50, repeat=5)) / 50 * 1e6
        for name, call in calls.items()
    }
    row["feasible"] = bool(tracker.allocator.allocate_checked(B, b)[1])
    return row


def main() -> None:
    warnings.simplefilter("ignore")
    base = load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(
        {"simulation": {"duration_s": 0.2},
         "metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0}}
    )  # fmt: skip
    results = {}
    for mu in (1.0, 0.05):
        row = timings(mu, base)
        results[f"mu={mu:g}"] = row
        print(mu, {k: round(v, 1) if isinstance(v, float) else v for k, v in row.items()})
    out = ROOT / "benchmarks" / "results_traction_allocation.json"
    out.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
