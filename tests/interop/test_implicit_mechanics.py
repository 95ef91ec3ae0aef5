"""KanesMethod-style configuration constraints (q_dependent) through implicit_from_mechanics."""

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import Particle, Point, ReferenceFrame, dynamicsymbols

from pfaffian.errors import ValidationError
from pfaffian.interop.implicit_mechanics import implicit_from_mechanics

x, y = dynamicsymbols("x y")
m, g = sp.symbols("m g", positive=True)
CURVE = x + sp.sin(x) / 2 + y + sp.sin(y) / 2


def bead(**changes):
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", x * N.x + y * N.y)
    P.set_vel(N, P.pos_from(O).dt(N))
    options = {
        "q_dependent": [y],
        "configuration_constraints": [CURVE],
        "independent_rates": [x.diff()],
        "potential": m * g * y,
        "input_directions": sp.zeros(2, 0),  # passive
        "parameters": {m: 0.5, g: 9.81},
        **changes,
    }
    return implicit_from_mechanics([x, y], N, [Particle("bead", P, m)], **options)


def test_bead_from_configuration_constraint():
    model = bead()
    assert model.system.n_constraints == 1  # the derivative of the configuration constraint
    np.testing.assert_allclose(model.full_coordinates(np.array([0.7])), [0.7, -0.7], atol=1e-15)
    np.testing.assert_allclose(model.rates(np.array([0.7, 1.2])), [1.2, 9.81 / 2], atol=1e-13)


def test_a_given_derivative_is_not_added_twice():
    model = bead(velocity_constraints=[CURVE.diff()])
    assert model.system.n_constraints == 1
    np.testing.assert_allclose(model.rates(np.array([0.3, -0.4]))[1], 9.81 / 2, atol=1e-13)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"configuration_constraints": []}, "configuration_constraints"),
        ({"q_dependent": [dynamicsymbols("z")]}, "q_dependent"),
        ({"configuration_constraints": [CURVE + x.diff()]}, "configuration_constraints[0]"),
        ({"independent_rates": [dynamicsymbols("z").diff()]}, "independent_rates"),
    ],
)
def test_errors_name_the_field(changes, field):
    with pytest.raises(ValidationError) as error:
        bead(**changes)
    assert error.value.field == field
