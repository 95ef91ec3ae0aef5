"""``pfaffian validate``: the built-in textbook benchmarks and their agreement with the literature.

Each benchmark runs a classic system through the core and reports the largest absolute
deviation of each computed quantity from its published or closed-form value:

* ``rolling_disk`` — eigenvalues of upright rolling vs their closed form
  (:mod:`pfaffian.benchmarks.rolling_disk`);
* ``chaplygin_sleigh`` — the passive open-loop motion vs the closed-form solution
  (:mod:`pfaffian.benchmarks.chaplygin`);
* ``kane_cart`` — Kane & Levinson's two-wheeled cart on an inclined plane, given as to sympy's
  ``KanesMethod`` (a speed without coordinate, dependent and auxiliary speeds): the core's
  reduced M_r, C_r η + g_r and B_r vs the book's generalized forces
  (:mod:`pfaffian.benchmarks.kane_cart`);
* ``whipple`` — the bicycle's eigenvalues at the requested speeds and its weave and capsize
  speeds vs Meijaard et al. (2007) (:mod:`pfaffian.benchmarks.whipple`): at a Table 2 speed
  against Table 2, at any other speed against the eigenvalues of the printed M, C1, K0, K2.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pfaffian.errors import ValidationError

#: Benchmark names, in the order they run.
BENCHMARKS = ("rolling_disk", "chaplygin_sleigh", "kane_cart", "whipple")
#: Largest admissible deviation per benchmark (absolute, in the quantity's units).
TOLERANCES = {"rolling_disk": 1e-10, "chaplygin_sleigh": 1e-10, "kane_cart": 1e-10, "whipple": 1e-9}
#: Forward speeds (m/s) the bicycle is checked at by default: the columns of Table 2.
DEFAULT_SPEEDS = tuple(float(v) for v in range(11))
#: Largest speed accepted by ``--speeds``, m/s.
MAX_SPEED = 50.0


@dataclass(frozen=True)
class BenchmarkResult:
    """The agreement of one benchmark.

    Parameters
    ----------
    name : str
        Benchmark name.
    reference : str
        What the values are compared with.
    errors : dict of str to float
        Largest absolute deviation per quantity.
    tolerance : float
        Largest admissible deviation.
    values : dict
        The computed values (JSON-serialisable).
    """

    name: str
    reference: str
    errors: dict[str, float]
    tolerance: float
    values: dict[str, object] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Whether every deviation is within the tolerance."""
        return all(np.isfinite(e) and e <= self.tolerance for e in self.errors.values())

    def to_dict(self) -> dict[str, object]:
        """JSON-ready record: the values, then ``errors``, ``tolerance``, ``passed``."""
        return {
            **self.values,
            "reference": self.reference,
            "errors": dict(self.errors),
            "tolerance": self.tolerance,
            "passed": self.passed,
        }


def _rolling_disk() -> BenchmarkResult:
    from pfaffian.benchmarks.rolling_disk import rolling_disk_agreement

    errors = rolling_disk_agreement()
    return BenchmarkResult(
        "rolling_disk",
        "closed-form eigenvalues of upright rolling (Neĭmark & Fufaev)",
        {f"eigenvalues at spin {s:g} rad/s": float(e) for s, e in errors.items()},
        TOLERANCES["rolling_disk"],
    )


def _chaplygin_sleigh() -> BenchmarkResult:
    from pfaffian.benchmarks.chaplygin import chaplygin_agreement

    return BenchmarkResult(
        "chaplygin_sleigh",
        "closed-form passive motion v = c tanh(kt + s0), omega = omega0 cosh(s0)/cosh(kt + s0)",
        {"(v, omega) over 4 s": chaplygin_agreement()},
        TOLERANCES["chaplygin_sleigh"],
    )


def _kane_cart() -> BenchmarkResult:
    from pfaffian.benchmarks.kane_cart import cart_agreement

    return BenchmarkResult(
        "kane_cart",
        "Kane & Levinson (1985), Exercises 8.12 and 8.17: generalized inertia and active forces",
        {f"{term} at 20 random states": error for term, error in cart_agreement().items()},
        TOLERANCES["kane_cart"],
    )


def _whipple(speeds: Sequence[float]) -> BenchmarkResult:
    from pfaffian.benchmarks import whipple as w

    bicycle = w.benchmark_bicycle()
    eigenvalues = {}
    errors = {}
    for speed in speeds:
        computed = bicycle.eigenvalues(speed)
        eigenvalues[f"{speed:g}"] = [[float(z.real), float(z.imag)] for z in computed]
        if speed in w.TABLE_2:
            published, source = np.array(w.TABLE_2[speed]), "Table 2"
        else:
            published, source = np.linalg.eigvals(w.printed_state_matrix(speed)), "printed M, C, K"
        errors[f"eigenvalues at {speed:g} m/s ({source})"] = w.match_eigenvalues(
            computed, published
        )
    errors["weave speed"] = abs(bicycle.weave_speed - w.WEAVE_SPEED)
    errors["capsize speed"] = abs(bicycle.capsize_speed - w.CAPSIZE_SPEED)
    return BenchmarkResult(
        "whipple",
        "Meijaard, Papadopoulos, Ruina & Schwab (2007), Table 2",
        errors,
        TOLERANCES["whipple"],
        {
            "eigenvalues": eigenvalues,
            "weave_speed": bicycle.weave_speed,
            "capsize_speed": bicycle.capsize_speed,
        },
    )


def run_benchmarks(
    names: Sequence[str] | None = None, speeds: Sequence[float] | None = None
) -> list[BenchmarkResult]:
    """Run the named benchmarks (default: all).

    Parameters
    ----------
    names : sequence of str, optional
        Among :data:`BENCHMARKS`.
    speeds : sequence of float, optional
        Forward speeds of the bicycle, m/s (default :data:`DEFAULT_SPEEDS`); only with
        ``whipple``.

    Returns
    -------
    list of BenchmarkResult
        One per benchmark, in the order of :data:`BENCHMARKS`.

    Raises
    ------
    ValidationError
        An unknown name (field ``name``); speeds without ``whipple``, or not finite, or
        outside 0–50 m/s (field ``--speeds``).
    """
    chosen = list(BENCHMARKS) if not names else list(dict.fromkeys(names))
    unknown = [n for n in chosen if n not in BENCHMARKS]
    if unknown:
        raise ValidationError("name", f"{unknown[0]!r} is not a benchmark", ", ".join(BENCHMARKS))
    if speeds is not None:
        if "whipple" not in chosen:
            raise ValidationError("--speeds", "applies to the whipple benchmark only")
        bad = [v for v in speeds if not (np.isfinite(v) and 0 <= v <= MAX_SPEED)]
        if bad or not speeds:
            raise ValidationError("--speeds", f"contains {bad}", f"0 ≤ V ≤ {MAX_SPEED:g} m/s")
    runners = {
        "rolling_disk": _rolling_disk,
        "chaplygin_sleigh": _chaplygin_sleigh,
        "kane_cart": _kane_cart,
        "whipple": lambda: _whipple(
            DEFAULT_SPEEDS if speeds is None else tuple(float(v) for v in speeds)
        ),
    }
    return [runners[n]() for n in BENCHMARKS if n in chosen]
