"""Differential-drive robot (type (2,0)): a holonomic constraint the core finds by itself.

The robot's two rolling rows combine into θ − R(φ_R − φ_L)/(2c) = 0, which the core detects
and integrates, so θ leaves the state. Then ORS and OPID track a figure-eight and a lane
change of the look-ahead point while a payload shifts on board.

    python examples/differential_drive.py [--duration S] [--out DIR]
"""

import argparse

from pfaffian.analysis import analysis_report, analysis_summary
from pfaffian.experiments.comparison import compare_scenarios
from pfaffian.models.differential_drive import differential_drive
from pfaffian.plotting.comparison import write_comparisons


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, help="shorten every run to this many s")
    parser.add_argument("--out", default="results/examples/differential-drive")
    args = parser.parse_args(argv)

    reduced = differential_drive()
    for constraint in reduced.classification.holonomic:
        print(f"detected holonomic constraint: {constraint.function} = 0 ({constraint.source})")
    print(analysis_summary(analysis_report(reduced)))
    scenarios = [
        f"scenarios/vehicles/{stem}.toml"
        for stem in ("differential-drive", "differential-drive-lane-change")
    ]
    for table in write_comparisons(compare_scenarios(scenarios, args.duration), args.out).values():
        print(table)


if __name__ == "__main__":
    main()
