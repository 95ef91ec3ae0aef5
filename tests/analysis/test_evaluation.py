"""Numeric helpers: complex-step derivatives, brackets, ranks, RREF and labels."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.analysis.evaluation import (
    CompiledColumns,
    bracket_at,
    direction_label,
    null_space_rref,
    numeric_parameters,
    row_rank,
    state_samples,
)
from pfaffian.errors import ValidationError
from pfaffian.mechanics.lie import lie_bracket, lie_derivative


@pytest.fixture(scope="module")
def drive_fields(drive):
    values = numeric_parameters(drive)
    return drive.f.xreplace(values), drive.G.xreplace(values)


def test_complex_step_jacobian_equals_symbolic(drive, drive_fields):
    f, _ = drive_fields
    x = drive.state
    states = state_samples(drive, 5, 3).moving
    numeric = CompiledColumns(list(f), x).jacobian(states)
    symbolic = CompiledColumns(list(f.jacobian(sp.Matrix(x))), x)(states).reshape(numeric.shape)
    np.testing.assert_allclose(numeric, symbolic, rtol=1e-13, atol=1e-13)


def test_non_analytic_expressions_are_differentiated_symbolically():
    a, b = sp.symbols("a b", real=True)
    compiled = CompiledColumns([sp.Abs(a) * b, a * b], (a, b))
    assert not compiled.analytic
    states = np.array([[-2.0, 3.0], [1.5, -1.0]])
    jacobian = compiled.jacobian(states)
    np.testing.assert_allclose(jacobian[:, 0, :], [[-3.0, 2.0], [-1.0, 1.5]])
    np.testing.assert_allclose(compiled.derivative(states, [1.0, 0.0])[:, 1], [3.0, -1.0])


def test_names_that_are_not_identifiers_fall_back_to_lambdify():
    odd = sp.Symbol("a b")
    compiled = CompiledColumns([odd**2, sp.Integer(1)], (odd,))
    np.testing.assert_allclose(compiled(np.array([[3.0], [2.0]])), [[9.0, 1.0], [4.0, 1.0]])


def test_bracket_matches_textbook_formula_and_complex_step(drive, drive_fields):
    f, G = drive_fields
    x = drive.state
    g = G.col(0)
    ours = lie_bracket(f, g, x)
    core = g.jacobian(sp.Matrix(x)) * f - f.jacobian(sp.Matrix(x)) * g  # eq. (14), plainly
    states = state_samples(drive, 5, 4).moving
    np.testing.assert_allclose(
        CompiledColumns(list(ours), x)(states), CompiledColumns(list(core), x)(states), atol=1e-12
    )
    numeric = bracket_at(CompiledColumns(list(f), x), CompiledColumns(list(G.col(0)), x), states)
    np.testing.assert_allclose(numeric, CompiledColumns(list(ours), x)(states), atol=1e-12)


def test_lie_derivative_skips_independent_coordinates():
    a, b = sp.symbols("a b")
    assert lie_derivative(a**2, sp.Matrix([0, 1]), (a, b)) == 0
    assert lie_derivative(a**2, sp.Matrix([b, 1]), (a, b)) == 2 * a * b


def test_stray_symbols_are_rejected():
    a, k = sp.symbols("a k")
    with pytest.raises(ValidationError, match="not state variables") as info:
        CompiledColumns([a * k], (a,))
    assert info.value.field == "expressions"


def test_row_rank_is_scale_invariant_and_ignores_zero_rows():
    rows = np.array([[1e-5, 0, 0], [0, 1e5, 0], [0, 0, 0], [1e-5, 1e5, 0]])
    assert row_rank(rows) == 2
    # without the normalization the first direction would be lost below 1e-9 relative
    from pfaffian.mechanics.sampling import numeric_rank

    assert numeric_rank(rows) == 1
    assert row_rank(np.zeros((2, 3))) == 0


def test_null_space_rref_and_labels():
    psi_s, psi_1, psi_2 = sp.symbols("psi_s psi_1 psi_2")
    rows = np.array([[1.0, 1.0, -1.0]])
    basis = null_space_rref(rows, 1)
    np.testing.assert_allclose(basis, [[1, 0, 1], [0, 1, 1]], atol=1e-12)
    assert direction_label(np.array([0, 1.0, 1.0]), (psi_s, psi_1, psi_2)) == "psi_1 + psi_2"
    assert direction_label(np.array([0.5, 0, -2.0]), (psi_s, psi_1, psi_2)) == "-2*psi_2 + psi_s/2"
    assert direction_label(np.array([np.pi, 0, 0]), (psi_s, psi_1, psi_2)) == "3.1415927*psi_s"


@pytest.mark.parametrize(
    ("options", "field"),
    [({"count": 0}, "samples"), ({"count": 2.5}, "samples"), ({"seed": -1}, "seed"),
     ({"count": True}, "samples")],
)  # fmt: skip
def test_state_samples_validation(drive, options, field):
    with pytest.raises(ValidationError) as info:
        state_samples(drive, **options)
    assert info.value.field == field


def test_state_samples_rest_shares_configurations(drive):
    points = state_samples(drive, 4, 1)
    assert points.count == 4
    np.testing.assert_array_equal(points.rest[:, : points.n], points.moving[:, : points.n])
    assert np.all(points.rest[:, points.n :] == 0)
    assert np.all(points.moving[:, points.n :] != 0)
