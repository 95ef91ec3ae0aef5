"""Controller rate and measurement noise: where ORS's advantage over OPID ends (issue 13, 9c).

Run with ``.venv/bin/python benchmarks/control_rate_noise.py``. For the paper's scenario
(rover, 120 s) and the car's figure-eight (``scenarios/vehicles/car.toml``, 80 s), OPID and
ORS on the compiled loop with a sampled-data controller at 1000, 500, 200, 100, 50 and
20 Hz (zero-order hold, the plant keeps its 1 ms Euler step), without noise and at two
noise levels (white, seeded: ``low`` σ = 1 mm, 1 mrad, 0.01 per quasi-velocity unit;
``high`` 1 cm, 10 mrad, 0.1), plus the paper's continuous controller. Records max and RMS
position error (steady state), the chattering metric, the share of the steady state inside
the boundary layer, or the time at which the run diverged. Results go to
``benchmarks/results_control_rate_noise.json``; the markdown table is printed (it is the
table of docs/realism.md, "Motors, control rate and noise").
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

from pfaffian.control.sampling import Sampling
from pfaffian.errors import SingularityError
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.sim.simulate import SimulationDivergedError

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = {"paper": "scenarios/paper.toml", "car-eight": "scenarios/vehicles/car.toml"}
RATES_HZ = (1000, 500, 200, 100, 50, 20)
#: (position m, angle rad, quasi-velocity) standard deviations.
NOISE = {"none": (0.0, 0.0, 0.0), "low": (1e-3, 1e-3, 0.01), "high": (1e-2, 1e-2, 0.1)}
SEED = 1


def sampling(case, rate_hz: float, noise: tuple[float, float, float]) -> Sampling:
    """A sampled-data controller at a rate with a noise level, for a case's vehicle."""
    model, vehicle = case.model, case.scenario.vehicle
    position, angle, velocity = noise
    q_sigma = tuple(position if c in vehicle.position else angle for c in model.coordinate_names)
    hold = round(1 / (rate_hz * case.settings.dt_s))
    return Sampling(hold, 0, q_sigma, (velocity,) * model.n_eta, SEED)


def row(case, settings) -> dict:
    """Metrics of one run (or where it diverged)."""
    try:
        _, m = run_case(replace(case, settings=settings))
    except (SimulationDivergedError, SingularityError) as error:
        return {"diverged": str(error)}
    return {
        "max_position_error_m": m.max_position_error_m,
        "rms_position_error_m": m.rms_position_error_m,
        "chattering_rms": m.chattering_rms,
        "boundary_layer_fraction": m.boundary_layer_fraction,
    }


def main() -> None:
    results: dict = {}
    for name, path in SCENARIOS.items():
        scenario = load_scenario(ROOT / path)
        for controller in ("opid", "ors"):
            case = build_case(scenario, controller)
            runs = {"continuous": row(case, case.settings)}
            for noise, levels in NOISE.items():
                for rate in RATES_HZ:
                    settings = replace(case.settings, sampling=sampling(case, rate, levels))
                    runs[f"{rate}Hz/{noise}"] = row(case, settings)
            results[f"{name}/{controller}"] = runs
            print(name, controller, "done", flush=True)
    (ROOT / "benchmarks" / "results_control_rate_noise.json").write_text(
        json.dumps(results, indent=1) + "\n"
    )
    print(table(results))


def _cell(run: dict) -> str:
    if "diverged" in run:
        return "diverged"
    rms, peak = run["rms_position_error_m"], run["max_position_error_m"]
    return f"{1000 * peak:.1f} / {1000 * rms:.1f} / {run['chattering_rms']:.2f}"


def table(results: dict) -> str:
    """Markdown: per scenario and case, OPID vs ORS (max / RMS position error mm, chattering)."""
    lines = []
    for name in SCENARIOS:
        lines += [f"\n**{name}** — max / RMS position error (mm) / chattering (N·m)\n",
                  "| controller rate, noise | OPID | ORS | ORS boundary-layer share |",
                  "| --- | --- | --- | --- |"]  # fmt: skip
        opid, ors = results[f"{name}/opid"], results[f"{name}/ors"]
        for key in opid:
            layer = ors[key].get("boundary_layer_fraction")
            share = f"{layer:.2f}" if layer is not None else "–"
            lines.append(f"| {key} | {_cell(opid[key])} | {_cell(ors[key])} | {share} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
