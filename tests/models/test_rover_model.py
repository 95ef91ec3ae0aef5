"""The lunar rover: what the core derives against what the paper printed (issue 3)."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics import reduce_system
from pfaffian.mechanics.sampling import SamplePoints
from pfaffian.models import rover as rv
from pfaffian.models import rover_printed as printed
from pfaffian.models.rover import PAPER_PARAMETERS, RoverParameters


def full_points(system, count=5):
    return SamplePoints.draw(system.coordinates, system.parameters, count, seed=11)


def test_closure_dimension_and_counts(rover):
    c = rover.classification
    assert c.closure.numeric_dimension == 7
    assert c.closure.certified_dimension == 7
    assert (c.p, c.m, c.n) == (4, 5, 7)
    assert rover.coordinates == rv.RESTRICTED_COORDINATES
    assert rover.E == sp.Matrix.hstack(sp.zeros(5, 1), sp.eye(5), sp.zeros(5, 3))


def test_detected_constraints_are_those_of_eq_83(rover):
    """The three detected functions span the same constraints as eq. (83)."""
    detected = [h.function for h in rover.holonomic_constraints if h.source == "detected"]
    assert len(detected) == 3
    eq83 = [
        rv.theta - rv.R_w / (2 * rv.c) * (rv.psi_2 - rv.psi_1),
        rv.psi_1 - rv.psi_3,
        rv.psi_2 - rv.psi_4,
    ]
    x = sp.Matrix(rv.FULL_COORDINATES)
    points = full_points(rover.system)
    both = sp.Matrix.vstack(*[sp.Matrix([f]).jacobian(x) for f in detected + eq83])
    ranks = {np.linalg.matrix_rank(v, tol=1e-9) for v in points.evaluate(both)}
    assert ranks == {3}
    iota = dict(zip(rv.FULL_COORDINATES, rover.inclusion, strict=True))
    assert all(sp.simplify(f.xreplace(iota)) == 0 for f in detected + eq83)


def test_derived_rows_equal_eq_75(rover):
    difference = (rover.system.constraints - printed.printed_constraints()).applyfunc(sp.simplify)
    assert difference == sp.zeros(9, 11)


def test_printed_full_null_basis_eq_78(rover):
    points = full_points(rover.system)
    N_hat = printed.printed_full_null_basis()
    assert np.max(np.abs(points.evaluate(rover.system.constraints * N_hat))) < 1e-12
    np.testing.assert_allclose(
        points.evaluate(N_hat), points.evaluate(rover.full_null_basis), atol=1e-12
    )


def test_jacobian_eq_85(rover):
    assert (rover.J - printed.printed_jacobian()).applyfunc(sp.simplify) == sp.zeros(11, 7)


def test_eq_86_equals_the_null_space_the_core_solves(rover):
    solved = reduce_system(
        rover.system,
        holonomic=[rv.delta_s - rv.ackermann(rv.delta_p)],
        inclusion=(rv.RESTRICTED_COORDINATES, rv.inclusion_map()),
        quasi_velocities=list(rover.quasi_velocities),
    )
    points = rover.sample_points
    np.testing.assert_allclose(points.evaluate(solved.N), points.evaluate(rover.N), atol=1e-12)


def test_output_eq_87_and_decoupling_matrix_eq_88(rover):
    iota = dict(zip(rv.FULL_COORDINATES, rover.inclusion, strict=True))
    assert (rover.output - printed.printed_output().xreplace(iota)).applyfunc(sp.simplify) == (
        sp.zeros(2, 1)
    )
    F_printed = printed.printed_decoupling_matrix().xreplace(iota)
    assert (rover.F - F_printed).applyfunc(sp.simplify) == sp.zeros(2, 2)
    assert sp.simplify(rover.F.det() - rv.l * rv.R_w) == 0


def test_mass_matrix_appendix_ii(rover):
    difference = (rover.system.mass_matrix - printed.printed_mass_matrix()).applyfunc(sp.simplify)
    assert difference == sp.zeros(11, 11)


def test_printed_coriolis_matrix_has_the_wrong_sign(rover):
    """Appendix II's Ĉ adds +½ q̂̇ᵀ(∂M̂/∂θ)q̂̇ to row θ; Lagrange's equations need −½.

    Recorded in docs/errata.md. The derived Ĉ (Christoffel) gives d/dt M̂ − 2Ĉ skew.
    """
    system = rover.system
    qd = sp.Matrix(system.velocities)
    gap = (printed.printed_coriolis_matrix() * qd - system.coriolis_matrix * qd).applyfunc(
        sp.expand
    )
    dM = system.mass_matrix.diff(rv.theta)
    expected = sp.zeros(11, 1)
    expected[2] = sp.expand((qd.T * dM * qd)[0, 0])
    assert gap == expected
    assert expected[2] != 0


def test_kernels_and_shapes(rover_model):
    q = np.array([0.3, -0.2, 0.1, 0.4, -0.3, 0.2, 0.05])
    eta = np.array([5.0, 0.1])
    shapes = {
        "M_r": (q,),
        "B_r": (q,),
        "N": (q,),
        "F": (q,),
        "output": (q,),
        "full_coordinates": (q,),
        "bias": (q, eta),
        "w": (q, eta),
    }
    expected = {
        "M_r": (2, 2),
        "B_r": (2, 8),
        "N": (7, 2),
        "F": (2, 2),
        "output": (2,),
        "full_coordinates": (11,),
        "bias": (2,),
        "w": (2,),
    }
    for name, args in shapes.items():
        assert getattr(rover_model, name)(*args).shape == expected[name], name
    assert isinstance(rover_model.kinetic_energy(q, eta), float)
    assert np.linalg.det(rover_model.F(q)) == pytest.approx(
        PAPER_PARAMETERS.l * PAPER_PARAMETERS.R_w
    )
    assert rover_model.coordinate_names == [str(s) for s in rv.RESTRICTED_COORDINATES]
    assert rover_model.quasi_velocity_names == ["psi_p_dot", "delta_p_dot"]


@pytest.mark.parametrize(
    ("values", "field", "fragment"),
    [
        ({"l": 0.0}, "rover.l", "> 0 m"),
        ({"m_r": -1.0}, "rover.m_r", "> 0 kg"),
        ({"J_wz": float("nan")}, "rover.J_wz", "finite"),
        ({"c": "wide"}, "rover.c", "real number"),
        ({"wheelbase": 2.0}, "rover.wheelbase", "not a rover parameter"),
    ],
)
def test_parameter_validation(values, field, fragment):
    with pytest.raises(ValidationError, match=fragment) as info:
        RoverParameters.from_mapping(values)
    assert info.value.field == field


def test_parameters_allow_any_center_of_mass():
    assert RoverParameters(x_cm=-0.2, y_cm=0.1).y_cm == 0.1
