"""The payload's time law has one source (issue 14): the symbolic uncertainties of the rover
and the planar vehicles, the MuJoCo payload path and its velocity all come from
:func:`pfaffian.models.multibody.payload_path`."""

import math

import sympy as sp

from pfaffian.models import rover_uncertainty
from pfaffian.models.multibody import PayloadPath, payload_path, payload_path_velocity

t, x0, ax, wx, ay, wy = sp.symbols("t x0 ax wx ay wy", real=True)


def test_the_velocity_is_the_derivative_of_the_path():
    path = payload_path(t, x0, ax, wx, ay, wy, lib=sp)
    velocity = payload_path_velocity(t, ax, wx, ay, wy, lib=sp)
    assert all(sp.simplify(sp.diff(p, t) - v) == 0 for p, v in zip(path, velocity, strict=True))


def test_the_rover_law_is_the_path_with_zero_mean():
    P, s = rover_uncertainty.P, rover_uncertainty.t
    law = rover_uncertainty.time_laws()
    expected = payload_path(
        s, 0, P["x_l_amplitude"], P["x_l_frequency"], P["y_l_amplitude"], P["y_l_frequency"],
        lib=sp,
    )  # fmt: skip
    assert (law["x_l"], law["y_l"]) == expected
    # Table I: x_l = -0.5 cos(t/3), y_l = 0.3 sin(t/3) at the paper's values
    values = {P[k]: v for k, v in rover_uncertainty.PAPER_UNCERTAINTY.items() if k in P}
    at = {s: 1.7, **values}
    assert math.isclose(float(law["x_l"].subs(at)), -0.5 * math.cos(1.7 / 3), rel_tol=1e-12)
    assert math.isclose(float(law["y_l"].subs(at)), 0.3 * math.sin(1.7 / 3), rel_tol=1e-12)


def test_the_numeric_path_equals_the_symbolic_one():
    payload = PayloadPath(250.0, 75.0, 0.1, 0.5, 1 / 3, 0.3, 0.25)
    symbolic = payload_path(t, 0.1, 0.5, sp.Rational(1, 3), 0.3, sp.Rational(1, 4), lib=sp)
    for time in (0.0, 2.5, 40.0):
        numeric = payload.position(time)
        exact = [float(e.subs(t, time)) for e in symbolic]
        assert all(math.isclose(a, b, abs_tol=1e-12) for a, b in zip(numeric, exact, strict=True))
