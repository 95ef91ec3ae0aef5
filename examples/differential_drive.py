"""Differential-drive robot (type (2,0)): a holonomic constraint the core finds by itself.

The robot's two rolling rows combine into θ − R(φ_R − φ_L)/(2c) = 0, which the core detects
and integrates, so θ leaves the state. Then ORS and OPID track a figure-eight and a lane
change of the look-ahead point while a payload shifts on board.

    python examples/differential_drive.py [--duration S] [--out DIR]
"""

import argparse

from pfaffian.analysis import analysis_report, analysis_summary
from pfaffian.experiments.comparison import compare_controllers, shortened
from pfaffian.experiments.scenario import load_scenario
from pfaffian.models.differential_drive import differential_drive
from pfaffian.plotting.comparison import write_comparison


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, help="shorten every run to this many s")
    parser.add_argument("--out", default="results/examples/differential-drive")
    args = parser.parse_args(argv)

    reduced = differential_drive()
    for constraint in reduced.classification.holonomic:
        print(f"detected holonomic constraint: {constraint.function} = 0 ({constraint.source})")
    print(analysis_summary(analysis_report(reduced)))
    for stem in ("differential-drive", "differential-drive-lane-change"):
        scenario = load_scenario(f"scenarios/vehicles/{stem}.toml")
        if args.duration:
            scenario = shortened(scenario, args.duration)
        comparison = compare_controllers(scenario)
        print(write_comparison(comparison, f"{args.out}/{stem}"))


if __name__ == "__main__":
    main()
