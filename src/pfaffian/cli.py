"""The ``pfaffian`` command line.

Human output and progress go to stderr, machine-readable output (``--json``) to stdout.
Exit status: 0 on success, 2 on bad input (one line on stderr naming the field).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from pfaffian.errors import PfaffianError, ValidationError

Command = Callable[[argparse.Namespace], int]


def _demo(args: argparse.Namespace) -> int:
    import sympy as sp

    from pfaffian.models.differential_drive import differential_drive

    reduced = differential_drive()
    classification = reduced.verify()
    print("Differential-drive robot, q̂ = [x, y, θ, φ_L, φ_R]", file=sys.stderr)
    print(classification.summary())
    print(f"\nη = {list(reduced.quasi_velocities)}")
    for name in ("N", "M_r", "C_r", "B_r"):
        matrix = getattr(reduced, name).applyfunc(sp.simplify)
        print(f"\n{name} =")
        print(sp.pretty(matrix, use_unicode=True))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``pfaffian`` command.

    Returns
    -------
    argparse.ArgumentParser
        Parser with one sub-parser per subcommand.
    """
    parser = argparse.ArgumentParser(
        prog="pfaffian",
        description="Robust optimal output-tracking control of constrained mechanical systems.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser(
        "demo",
        help="classify and reduce the differential-drive example",
        description="Classify the constraints of a differential-drive robot and print its "
        "reduced equations. Example: pfaffian demo",
    )
    demo.set_defaults(handler=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 on success, 2 on bad input.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Command = args.handler
    try:
        return handler(args)
    except ValidationError as error:
        print(f"pfaffian: error: {error}", file=sys.stderr)
        return 2
    except PfaffianError as error:
        print(f"pfaffian: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
