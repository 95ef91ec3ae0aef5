"""The total derivative through implicit coordinates, on the bead of issue 15 (analytic).

On the curve x + sin(x)/2 + y + sin(y)/2 = 0 the only solution is y = −x (f(a) = a +
sin(a)/2 is odd and increasing), so along Q every function of (x, y) has a closed form in x:
d/dx sin(y(x)) = −cos x and d²/dx² sin(y(x)) = sin x, while the implicit function theorem
gives dy/dx = −(1 + cos(x)/2)/(1 + cos(y)/2), which is −1 on Q. The operator
(:class:`pfaffian.mechanics.lie.TotalDerivative`) keeps y a symbol and applies the chain
rule; its numbers must be these closed forms.
"""

import numpy as np
import pytest
import sympy as sp

from pfaffian.analysis.evaluation import CompiledColumns, total_derivative
from pfaffian.mechanics import ConstrainedSystem
from pfaffian.mechanics.implicit_reduced import reduce_implicit
from pfaffian.mechanics.lie import TotalDerivative, lie_bracket, lie_derivative

x, y = sp.symbols("x y", real=True)
xd, yd = sp.symbols("x_dot y_dot", real=True)
m, g = sp.symbols("m g", positive=True)
PHI = x + sp.sin(x) / 2 + y + sp.sin(y) / 2
POINTS = np.array([[-0.9, 0.4], [0.3, -1.2], [1.1, 0.7]])  # states (x, ẋ)


@pytest.fixture(scope="module")
def bead():
    system = ConstrainedSystem(
        (x, y),
        constraints=sp.Matrix([[PHI.diff(x), PHI.diff(y)]]),
        inputs=sp.zeros(2, 0),
        kinetic_energy=m * (xd**2 + yd**2) / 2,
        potential=m * g * y,
        parameters={m: 0.5, g: 9.81},
    )
    return reduce_implicit(system, holonomic=[PHI], dependent=[y], quasi_velocities=[xd])


@pytest.fixture(scope="module")
def chart(bead):
    assert bead.coordinates == (x,) and bead.dependent_coordinates == (y,)
    return total_derivative(bead, bead.state)


def test_the_gradient_is_the_implicit_function_theorem(chart):
    slope = -(1 + sp.cos(x) / 2) / (1 + sp.cos(y) / 2)
    assert sp.simplify(chart.gradient[0, 0] - slope) == 0
    assert chart.gradient[0, 1] == 0  # y does not depend on the speed
    assert chart.diff(y, 0) == chart.gradient[0, 0]


def test_total_derivatives_equal_the_closed_form_on_the_curve(chart):
    first = chart.diff(sp.sin(y), 0)
    second = chart.diff(first, 0)
    compiled = CompiledColumns([y, first, second], chart)
    values = compiled(POINTS).real
    np.testing.assert_allclose(values[:, 0], -POINTS[:, 0], atol=1e-15)  # y = −x
    np.testing.assert_allclose(values[:, 1], -np.cos(POINTS[:, 0]), atol=1e-14)
    np.testing.assert_allclose(values[:, 2], np.sin(POINTS[:, 0]), atol=1e-14)
    # the complex step through the Newton-solved y is the same derivative, to rounding
    jacobian = CompiledColumns([sp.sin(y)], chart).jacobian(POINTS)[:, 0, :]
    np.testing.assert_allclose(jacobian[:, 0], -np.cos(POINTS[:, 0]), atol=1e-14)
    np.testing.assert_allclose(jacobian[:, 1], 0.0, atol=0)
    hessian = CompiledColumns(list(chart.hessian(sp.sin(y))), chart)(POINTS).real
    np.testing.assert_allclose(hessian[:, 0], np.sin(POINTS[:, 0]), atol=1e-14)


def test_lie_derivatives_and_brackets_follow_the_dependent_coordinate(chart):
    # along v = (ẋ, 0): L_v y = ẏ = −ẋ on Q (a partial derivative would give 0)
    v = sp.Matrix([xd, 0])
    rate = CompiledColumns([lie_derivative(y, v, chart)], chart)(POINTS).real[:, 0]
    np.testing.assert_allclose(rate, -POINTS[:, 1], atol=1e-15)
    assert lie_derivative(y, v, (x, xd)) == 0
    # [∂/∂x, sin(y) ∂/∂x] = d sin(y(x))/dx ∂/∂x = −cos(x) ∂/∂x on Q
    bracket = lie_bracket(sp.Matrix([1, 0]), sp.Matrix([sp.sin(y), 0]), chart)
    value = CompiledColumns(list(bracket), chart)(POINTS).real
    np.testing.assert_allclose(value[:, 0], -np.cos(POINTS[:, 0]), atol=1e-14)
    np.testing.assert_allclose(value[:, 1], 0.0, atol=0)
    assert lie_bracket(sp.Matrix([1, 0]), sp.Matrix([sp.sin(y), 0]), (x, xd)).is_zero_matrix


def test_without_dependent_coordinates_it_is_sympy(chart):
    plain = TotalDerivative.of((x, xd))
    expression = sp.sin(x) * xd**2
    assert plain.diff(expression, 0) == sp.diff(expression, x)
    assert plain.jacobian(sp.Matrix([expression])) == sp.Matrix([expression]).jacobian([x, xd])
    assert plain.hessian(expression) == sp.hessian(expression, (x, xd))
    with pytest.raises(ValueError, match="gradient and a solver"):
        TotalDerivative((x,), (y,))
