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
from pfaffian.experiments.case import build_case
from pfaffian.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    warnings.simplefilter("ignore")
    base = load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(
        {"simulation": {"duration_s": 0.2},
         "metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0}}
    )  # fmt: skip
    results: dict[str, dict[str, float]] = {}
    for mu in (1.0, 0.05):
        case = build_case(
            base.with_changes(
                {"contact": {"friction_coefficient": mu}, "allocation": {"method": "traction"}}
            ),
            "ors",
        )
        model = case.model
        q, eta = case.q0, case.eta0
        B = model.B_r(q)
        y_d, y_dot_d, y_ddot_d = case.reference.table().at(0)
        int_e, int2_e = case.tracker.initial_integral_states(q, eta, y_d, y_dot_d)
        tracker = case.tracker
        # the demand b of the first update (the tracker's eq. 11), by the pseudo-inverse's τ
        plain = PseudoInverseAllocator()
        sample = tracker.evaluate(q, eta, int_e, int2_e, y_d, y_dot_d, y_ddot_d)
        b = B @ plain.allocate(B, B @ sample.tau) if sample.allocation_met else None
        if b is None:  # infeasible: rebuild the demand from the model
            mu_r = np.linalg.solve(model.F(q), y_ddot_d - model.w(q, eta))
            b = model.bias(q, eta) + model.M_r(q) @ mu_r
        traction = tracker.allocator.traction
        loads = traction.loads()
        upper = traction.bounds(loads)
        from pfaffian.control.traction import LoadWeightedAllocator

        weighted = LoadWeightedAllocator(traction)
        timings = {
            "pseudo_inverse": lambda: plain.allocate(B, b),
            "load_weighted": lambda: weighted.allocate_checked(B, b),
            "traction": lambda: tracker.allocator.allocate_checked(B, b),
            "scipy_bvls_fit_only": lambda: lsq_linear(B, b, bounds=(-upper, upper), method="bvls"),
        }
        row = {}
        for name, call in timings.items():
            number = 50
            best = min(timeit.repeat(call, number=number, repeat=5)) / number
            row[f"{name}_us"] = best * 1e6
        _, met = tracker.allocator.allocate_checked(B, b)
        row["feasible"] = bool(met)
        results[f"mu={mu:g}"] = row
        print(mu, {k: round(v, 1) if isinstance(v, float) else v for k, v in row.items()})
    out = ROOT / "benchmarks" / "results_traction_allocation.json"
    out.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
