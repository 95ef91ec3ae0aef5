"""An implicit ι_Q in the symbolic reduction and the compiled kernels (issue 15, item 1).

The oracle: the differential drive's heading θ = R(φ_R − φ_L)/(2c) written implicitly,
f(θ) = f(R(φ_R − φ_L)/(2c)) with f(a) = a + sin(a)/2, so that θ is solved by Newton's method
and J comes from the implicit function theorem; every kernel must equal the explicit
reduction's.
"""

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ConvergenceError, SingularityError, ValidationError
from pfaffian.mechanics.implicit_reduced import ImplicitReducedSystem, reduce_implicit
from pfaffian.mechanics.numeric import compile_reduced_system
from pfaffian.models import differential_drive as dd
from pfaffian.models.implicit_drive import implicit_differential_drive
from pfaffian.models.vehicle import vehicle_by_name

HEADING = dd.R * (dd.phi_R - dd.phi_L) / (2 * dd.c)


def _compiled(reduced):  # with the payload uncertainty of the differential drive
    vehicle = vehicle_by_name("differential-drive")
    uncertainty = vehicle.uncertainty(reduced.system, "derived", {})
    return compile_reduced_system(reduced, uncertainty, backend="python"), uncertainty


@pytest.fixture(scope="module")
def models():
    implicit, _ = _compiled(implicit_differential_drive())
    explicit, _ = _compiled(dd.differential_drive())
    return implicit, explicit, explicit.uncertainty_defaults


def test_every_kernel_equals_the_explicit_reduction(models):
    implicit, explicit, theta = models
    assert implicit.coordinate_names == explicit.coordinate_names == ["x", "y", "phi_L", "phi_R"]
    assert (
        implicit.dependent_coordinate_names == ["theta"] and not explicit.dependent_coordinate_names
    )
    rng = np.random.default_rng(3)
    for _ in range(4):
        q, eta, t = rng.uniform(-4.0, 4.0, 4), rng.uniform(-2.0, 2.0, 2), rng.uniform(0, 9)
        for name in ("M_r", "B_r", "N", "F", "output", "full_coordinates"):
            a, b = getattr(implicit, name)(q), getattr(explicit, name)(q)
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * max(1.0, np.abs(b).max()))
        for name in ("bias", "w", "full_velocities", "constraint_residual"):
            a, b = getattr(implicit, name)(q, eta), getattr(explicit, name)(q, eta)
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * max(1.0, np.abs(b).max()))
        np.testing.assert_allclose(
            implicit.delta_M_r(q, t, theta), explicit.delta_M_r(q, t, theta), atol=1e-13
        )
        np.testing.assert_allclose(
            implicit.delta_bias(q, eta, t, theta),
            explicit.delta_bias(q, eta, t, theta),
            atol=1e-12,
        )
        heading = explicit.full_coordinates(q)[2]
        np.testing.assert_allclose(implicit.dependent_coordinates(q), [heading], atol=1e-14)


def test_compiled_newton_warm_start_and_failure(models):
    implicit, explicit, _ = models
    q = np.array([0.1, -0.2, -30.0, 25.0])  # θ = -27.5 rad: far from the declared start 0
    heading = explicit.full_coordinates(q)[2]
    warm = np.array([heading + 0.3])
    assert implicit.module.dependent_into(q, warm)
    assert warm[0] == pytest.approx(heading, abs=1e-13)
    assert not implicit.module.dependent_into(np.full(4, np.nan), np.zeros(1))
    assert explicit.module.dependent_into(q, np.zeros(1))  # nothing to solve
    with pytest.raises(ConvergenceError, match="theta of ι_Q"):
        implicit.dependent_coordinates(np.array([0.0, 0.0, np.nan, 0.0]))


def test_jacobian_by_the_implicit_function_theorem():
    reduced = implicit_differential_drive()
    # ∂θ/∂φ_L = −(∂φ/∂θ)⁻¹ ∂φ/∂φ_L, which equals −R/(2c) on Q
    J = reduced.J.xreplace({dd.theta: HEADING})
    expected = sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -dd.R / (2 * dd.c), dd.R / (2 * dd.c)],
                          [0, 0, 1, 0], [0, 0, 0, 1]])  # fmt: skip
    assert sp.simplify(J - expected) == sp.zeros(5, 4)
    q = np.array([0.0, 0.0, 1.0, 2.0])
    assert reduced.solve_dependent(q)[0] == pytest.approx(0.1 * (2.0 - 1.0) / 0.5, abs=1e-14)


def _system():
    return dd.differential_drive_system()


def test_newton_failures_are_named():
    singular = ImplicitReducedSystem(_system(), holonomic=[(dd.theta - HEADING) ** 3],
                                     dependent=[dd.theta])  # fmt: skip
    with pytest.raises(SingularityError, match="∂φ/∂q_d"):
        singular.solve_dependent(np.array([0.0, 0.0, 0.0, 0.0]), guess=np.zeros(1))
    rootless = ImplicitReducedSystem(_system(), holonomic=[dd.theta**2 + 1], dependent=[dd.theta])
    with pytest.raises(ConvergenceError, match="no convergence"):
        rootless.solve_dependent(np.zeros(4), guess=np.array([0.5]))


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"holonomic": [dd.theta - HEADING], "dependent": [dd.theta, dd.x]}, "dependent"),
        ({"holonomic": [dd.theta - HEADING], "dependent": [sp.Symbol("z")]}, "dependent"),
        ({"holonomic": [dd.theta - HEADING], "dependent": [dd.theta], "initial": [np.nan]},
         "initial"),
        ({"holonomic": [dd.theta - HEADING], "dependent": [dd.theta], "eliminate": [dd.theta]},
         "eliminate"),
        ({"holonomic": [dd.theta - HEADING], "dependent": [dd.theta], "speed": 1}, "speed"),
    ],
)  # fmt: skip
def test_bad_declarations_name_the_field(options, field):
    with pytest.raises(ValidationError) as error:
        reduce_implicit(_system(), **options)
    assert error.value.field == field


def test_a_constraint_outside_the_rows_is_refused_on_Q():
    reduced = reduce_implicit(_system(), holonomic=[dd.theta - dd.x], dependent=[dd.theta])
    with pytest.raises(ValidationError, match="does not annihilate") as error:
        reduced.M_r
    assert error.value.field == "holonomic[0]"
