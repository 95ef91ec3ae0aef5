"""Contact experiments of docs/realism.md: the paper's figure-eight at several μ, slip plant.

Runs the paper scenario (``scenarios/paper.toml``) with ``[contact] model = "slip"`` for
each friction coefficient and controller on the reference engine (the compiled loop does
not cover the slip plant yet), and the rolling plant on the compiled loop, and writes the
metrics and the break point (first time a wheel uses ≥ 99 % of its friction circle, the
reference speed there, and when the position error first exceeds 1 m) to
``benchmarks/results_slip.json``.

With ``--allocation=traction`` (or ``load_weighted``; a comma-separated list) the slip runs
use that ``[allocation] method`` as well (keys gain the method's name), the realism page's
OPID vs ORS vs ORS-with-traction-allocation comparison; ``--controllers=ors`` restricts the
controllers.

Usage: ``python benchmarks/slip_experiments.py [duration_s] [scenario] [mu ...]
[--no-rolling] [--allocation=METHODS] [--controllers=opid,ors] [--out=FILE]`` (``FILE``
under ``benchmarks/``).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.sim.feasibility import reference_accelerations

ROOT = Path(__file__).resolve().parents[1]


def first_time(time_s: np.ndarray, mask: np.ndarray) -> float | None:
    """First time a condition holds, s (``None`` if never)."""
    return float(time_s[np.argmax(mask)]) if mask.any() else None


def main() -> None:
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 40.0
    path = Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "scenarios" / "paper.toml"
    mus = [float(v) for v in sys.argv[3:] if not v.startswith("--")] or [1.0, 0.6, 0.3]
    options = dict(a[2:].split("=", 1) for a in sys.argv if a.startswith("--") and "=" in a)
    methods = options.get("allocation", "pseudo_inverse").split(",")
    controllers = options.get("controllers", "ors,opid").split(",")
    label = "-".join(f"{mu:g}" for mu in mus)
    name = options.get("out", f"results_slip_{path.stem}_{label}.json")
    out = ROOT / "benchmarks" / name
    records = json.loads(out.read_text()) if out.exists() else {}
    base = load_scenario(path).with_changes(
        {"simulation": {"duration_s": duration, "log_every": 10},
         "metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0}}
    )  # fmt: skip
    rolling = "--no-rolling" not in sys.argv
    runs = [("rolling", None, c, "pseudo_inverse") for c in ("opid", "ors")] if rolling else []
    runs += [("slip", mu, c, m) for mu in mus for m in methods for c in controllers]
    for model, mu, controller, method in runs:
        key = f"{model} mu={mu} {controller}"
        key += "" if method == "pseudo_inverse" else f" {method}"
        if key in records:
            continue
        changes: dict[str, dict[str, object]] = {
            "contact": {"model": model},
            "allocation": {"method": method},
        }
        if mu is not None:
            changes["contact"]["friction_coefficient"] = mu
        scenario = base.with_changes(changes)
        case = build_case(scenario, controller)
        start = time.perf_counter()
        engine = "compiled" if model == "rolling" else "reference"
        result, metrics = run_case(case, engine)
        wall = time.perf_counter() - start
        t = result.time
        position = [result.names["full_coordinate"].index(n) for n in scenario.vehicle.position]
        error = np.linalg.norm(
            result["q_full"][:, position] - result["q_full_desired"][:, position], axis=1
        )
        speed_d = np.linalg.norm(
            np.gradient(result["q_full_desired"][:, position], t, axis=0), axis=1
        )
        lateral, longitudinal = reference_accelerations(t, result["q_full_desired"][:, position])
        record = {
            "metrics": metrics.report(),
            "wall_s": wall,
            "error_over_1m_s": first_time(t, error > 1.0),
            "final_position_error_m": float(error[-1]),
            "max_position_error_m": float(error.max()),
            "reference_peak_lateral_mps2": float(lateral.max()),
            "reference_peak_longitudinal_mps2": float(np.abs(longitudinal).max()),
        }
        record["allocation_infeasible_fraction"] = metrics.allocation_infeasible_fraction
        if "traction_utilisation" in result.series:
            limited = np.any(result["traction_utilisation"] >= 0.99, axis=1)
            at = first_time(t, limited)
            record["traction_limited_at_s"] = at
            record["reference_speed_there_mps"] = (
                None if at is None else float(speed_d[np.argmax(limited)])
            )
        records[key] = record
        out.write_text(json.dumps(records, indent=1, default=str))
        print(key, {k: v for k, v in record.items() if k != "metrics"}, flush=True)


if __name__ == "__main__":
    main()
