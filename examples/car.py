"""Car-like four-wheel vehicle (type (1,1)): Ackermann steering found by the core.

The linkage row of the steered wheels integrates to the Ackermann relation
cot δ_R − cot δ_L = 2c/L and the rear rolling rows to the heading relation; the core detects
both. Given by hand instead, a relation is verified — and a wrong one (parallel steering)
is refused. Then ORS and OPID track a figure-eight and a 10 m/s lane change with
passengers shifting in the cabin.

    python examples/car.py [--duration S] [--out DIR]
"""

import argparse

from pfaffian.analysis import analysis_report, analysis_summary
from pfaffian.errors import ValidationError
from pfaffian.experiments.comparison import compare_scenarios
from pfaffian.mechanics import reduce_system
from pfaffian.models import car
from pfaffian.plotting.comparison import write_comparisons


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, help="shorten every run to this many s")
    parser.add_argument("--out", default="results/examples/car")
    args = parser.parse_args(argv)

    reduced = car.car()
    for constraint in reduced.classification.holonomic:
        print(f"holonomic ({constraint.source}): {constraint.function} = 0")
    try:
        parallel = car.delta_R - car.delta_L
        wrong = reduce_system(car.car_system(), holonomic=[parallel], detect=False)
        print(wrong.classification.summary())  # not reached: the check refuses it
    except ValidationError as error:
        print(f"parallel steering refused: {error}")
    print(analysis_summary(analysis_report(reduced)))
    scenarios = [f"scenarios/vehicles/{stem}.toml" for stem in ("car", "car-lane-change")]
    for table in write_comparisons(compare_scenarios(scenarios, args.duration), args.out).values():
        print(table)


if __name__ == "__main__":
    main()
