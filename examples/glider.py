"""A planar vehicle without wheels: the knife-edge (Chaplygin sleigh) glider or hovercraft.

One Pfaffian row — no side-slip at the knife edge — and no holonomic constraint at all. The
analysis shows what that means for the controller: the look-ahead output decouples with
det F = l, and the heading is the zero dynamics, stable driving forward and unstable
backward (eigenvalues ∓v/l). ORS and OPID then track a figure-eight and a lane change with a
shifting payload and drag.

    python examples/glider.py [--duration S] [--out DIR]
"""

import argparse

from pfaffian.analysis import analysis_report, analysis_summary
from pfaffian.experiments.comparison import compare_scenarios
from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh
from pfaffian.plotting.comparison import write_comparisons


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, help="shorten every run to this many s")
    parser.add_argument("--out", default="results/examples/glider")
    args = parser.parse_args(argv)

    report = analysis_report(chaplygin_sleigh())
    print(analysis_summary(report))
    eigenvalues = report["zero_dynamics"]["eigenvalues"]
    print(f"heading at 1 m/s: forward {eigenvalues['forward']}, backward {eigenvalues['backward']}")
    scenarios = [
        f"scenarios/vehicles/{stem}.toml"
        for stem in ("chaplygin-sleigh", "chaplygin-sleigh-lane-change")
    ]
    for table in write_comparisons(compare_scenarios(scenarios, args.duration), args.out).values():
        print(table)


if __name__ == "__main__":
    main()
