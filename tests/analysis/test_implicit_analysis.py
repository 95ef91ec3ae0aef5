"""The Section III analysis of an implicit ι_Q equals the explicit one (issue 15).

The differential drive with its heading given implicitly, f(θ) = f(R(φ_R − φ_L)/(2c)) with
f(a) = a + sin(a)/2 (:mod:`pfaffian.models.implicit_drive`, whose only root is the explicit
heading), has every term over (q, θ) with θ solved by Newton's method; the analysis
differentiates through θ(q) by the total derivative. Every rank, classification, verdict and
matrix must be the explicit differential drive's.
"""

import math

import numpy as np
import pytest

from pfaffian.analysis import analysis_report
from pfaffian.analysis.evaluation import (
    CompiledColumns,
    numeric_parameters,
    state_samples,
    total_derivative,
)
from pfaffian.analysis.io_linearization import (
    decoupling_determinant,
    output_acceleration_check,
    relative_degree,
)
from pfaffian.analysis.observability import observability
from pfaffian.analysis.zero_dynamics import (
    internal_velocity_matrix,
    observable_internal_coordinates,
    zero_dynamics_stability,
)
from pfaffian.models import differential_drive as dd
from pfaffian.models.implicit_drive import implicit_differential_drive

SAMPLES = 4


@pytest.fixture(scope="module")
def pair():
    return implicit_differential_drive(), dd.differential_drive()


def assert_same(implicit, explicit, path="report"):
    """Equal structure and strings; floats to 1e-12 (relative to max(1, |value|))."""
    if isinstance(explicit, dict):
        assert set(implicit) == set(explicit), path
        for key in explicit:
            assert_same(implicit[key], explicit[key], f"{path}.{key}")
    elif isinstance(explicit, list | tuple):
        assert len(implicit) == len(explicit), path
        for k, (a, b) in enumerate(zip(implicit, explicit, strict=True)):
            assert_same(a, b, f"{path}[{k}]")
    elif isinstance(explicit, float) and not isinstance(explicit, bool):
        assert math.isclose(implicit, explicit, rel_tol=0, abs_tol=1e-12 * max(1, abs(explicit))), (
            path, implicit, explicit
        )  # fmt: skip
    else:
        assert implicit == explicit, (path, implicit, explicit)


def test_output_analyses_equal_the_explicit_ones(pair):
    implicit, explicit = pair
    assert implicit.state == explicit.state
    assert relative_degree(implicit, SAMPLES) == relative_degree(explicit, SAMPLES) == [2, 2]
    a, b = (observability(r, "drift", SAMPLES) for r in pair)
    assert_same(a.as_dict(), b.as_dict())
    assert a.unobservable == ["phi_L + phi_R"]
    np.testing.assert_allclose(a.rows_moving, b.rows_moving, rtol=0, atol=1e-12)
    check = output_acceleration_check(implicit, SAMPLES)
    assert check.relative < 1e-13 and check.scale > 1e-2
    internal = observable_internal_coordinates(implicit, a, [2, 2])
    assert list(internal) == list(observable_internal_coordinates(explicit, b, [2, 2]))
    forward, backward = (zero_dynamics_stability(r, dict(internal)) for r in pair)
    assert_same(forward["forward"].as_dict(), backward["forward"].as_dict())
    assert_same(forward["backward"].as_dict(), backward["backward"].as_dict())
    np.testing.assert_allclose(forward["forward"].jacobian, [[-1 / 0.3]], rtol=1e-12)


def test_symbolic_matrices_agree_on_Q(pair):
    """det F and N^z keep θ as a symbol; on Q (θ solved) they are the explicit ones."""
    implicit = pair[0]
    states = state_samples(implicit, SAMPLES, 2).moving
    q = [total_derivative(r, r.coordinates) for r in pair]
    n = implicit.n
    for build in (
        lambda r: [decoupling_determinant(r)],
        lambda r: list(internal_velocity_matrix(r, {"theta": dd.theta})),
    ):
        values = [
            CompiledColumns([e.xreplace(numeric_parameters(r)) for e in build(r)], chart)(
                states[:, :n]
            )
            for r, chart in zip(pair, q, strict=True)
        ]
        np.testing.assert_allclose(values[0].real, values[1].real, rtol=0, atol=1e-14)


@pytest.mark.slow
def test_the_whole_report_equals_the_explicit_one(pair):
    implicit, explicit = (analysis_report(r) for r in pair)
    # det F is printed over (q, θ): R²l(cos(R(φ_L − φ_R)/(2c)) + 2)/(2c(cos θ + 2)), which
    # is R²l/(2c) on Q (compared numerically above)
    assert "theta" in implicit.pop("det_F") and explicit.pop("det_F") == "R**2*l/(2*c)"
    assert_same(implicit, explicit)
    assert implicit["reachability_rank"] == implicit["state_dimension"] == 6
    assert (implicit["holonomic"], implicit["nonholonomic"]) == (1, 2)
