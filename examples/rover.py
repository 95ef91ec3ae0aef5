"""The paper's experiment: OPID against ORS on the six-wheel lunar rover (Sec. V, Table I).

Prints the optimal sliding-manifold gains of Appendix I, then runs the figure-eight with the
uncertainty exactly as printed (eqs 98–101) and writes Figs 3–5, the diagnostics and the
metrics table next to the paper's numbers — what ``make demo`` does through the command line.

    python examples/rover.py [--duration S] [--out DIR]
"""

import argparse

import numpy as np

from pfaffian.control import OptimalSlidingManifold
from pfaffian.experiments.comparison import compare_controllers, shortened
from pfaffian.experiments.scenario import load_scenario
from pfaffian.plotting.comparison import write_comparison


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, help="shorten the run to this many s")
    parser.add_argument("--out", default="results/examples/rover")
    args = parser.parse_args(argv)

    scenario = load_scenario("scenarios/paper.toml")
    ctl = scenario.section("controller")
    manifold = OptimalSlidingManifold(np.diag(ctl["Kv"]), np.diag(ctl["Ke"]), ctl["tf_s"])
    print(
        f"K_I = {manifold.K_I[0, 0]:.6f}, K_p = {manifold.K_p[0, 0]:.6f}, "
        f"K_d = {manifold.K_d[0, 0]:.6f}, det B_Lf12 = {manifold.det_BLf12:.6e}"
    )
    if args.duration:
        scenario = shortened(scenario, args.duration)
    print(write_comparison(compare_controllers(scenario), args.out))


if __name__ == "__main__":
    main()
