"""ConstrainedSystem: derived terms and every validation error."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from pfaffian.errors import ValidationError
from pfaffian.mechanics import ConstrainedSystem, christoffel_matrix
from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh_system
from pfaffian.models.differential_drive import differential_drive_system

x, y, th = sp.symbols("x y theta", real=True)
xd, yd, thd = sp.symbols("x_dot y_dot theta_dot", real=True)
UNICYCLE = dict(
    velocities=(xd, yd, thd),
    kinetic_energy=(xd**2 + yd**2 + thd**2) / 2,
    constraints=sp.Matrix([[-sp.sin(th), sp.cos(th), 0]]),
    inputs=sp.Matrix([[sp.cos(th), 0], [sp.sin(th), 0], [0, 1]]),
)


def make(**changes):
    """A unicycle description with some fields replaced."""
    return ConstrainedSystem((x, y, th), **{**UNICYCLE, **changes})


def test_mass_matrix_is_the_velocity_hessian_of_T():
    system = chaplygin_sleigh_system()
    m, I_c, a = sp.symbols("m I_c a", positive=True)
    expected = sp.Matrix(
        [
            [m, 0, -a * m * sp.sin(th)],
            [0, m, a * m * sp.cos(th)],
            [-a * m * sp.sin(th), a * m * sp.cos(th), I_c + a**2 * m],
        ]
    )
    assert (system.mass_matrix - expected).applyfunc(sp.simplify) == sp.zeros(3, 3)


def test_potential_gives_gradient():
    V = 9.81 * y
    system = make(potential=V)
    assert system.potential_forces == sp.Matrix([0, 9.81, 0])


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(-3, 3), min_size=5, max_size=5),
    st.lists(st.floats(-5, 5), min_size=5, max_size=5),
)
def test_mdot_minus_2c_is_skew_symmetric(q_values, qd_values):
    """Christoffel symbols of the first kind make d/dt M̂ − 2Ĉ skew (drive and sleigh)."""
    for system in (_DRIVE, _SLEIGH):
        n = system.n_coordinates
        subs = {**dict(zip(system.coordinates, q_values[:n], strict=True))}
        subs.update(zip(system.velocities, qd_values[:n], strict=True))
        subs.update(system.parameters)
        M_dot = sum(
            (
                system.mass_matrix.diff(q) * v
                for q, v in zip(system.coordinates, system.velocities, strict=True)
            ),
            sp.zeros(n, n),
        )
        S = np.array((M_dot - 2 * system.coriolis_matrix).xreplace(subs), dtype=float)
        np.testing.assert_allclose(S, -S.T, atol=1e-12)


_DRIVE = differential_drive_system()
_SLEIGH = chaplygin_sleigh_system()


def test_christoffel_reproduces_lagrange_equations():
    """Ĉ q̂̇ equals d/dt(∂T/∂q̂̇) − ∂T/∂q̂ − M̂ q̂̈ for the sleigh."""
    system = _SLEIGH
    t = sp.Symbol("t")
    q_t = [sp.Function(f"q{k}")(t) for k in range(3)]
    to_t = dict(zip(system.coordinates, q_t, strict=True))
    to_t.update(zip(system.velocities, [qk.diff(t) for qk in q_t], strict=True))
    T = system.kinetic_energy.xreplace(to_t)
    lagrange = sp.Matrix([T.diff(qk.diff(t)).diff(t) - T.diff(qk) for qk in q_t])
    M = system.mass_matrix.xreplace(to_t)
    C = system.coriolis_matrix.xreplace(to_t)
    qd = sp.Matrix([qk.diff(t) for qk in q_t])
    residual = (lagrange - M * qd.diff(t) - C * qd).applyfunc(sp.simplify)
    assert residual == sp.zeros(3, 1)


def test_christoffel_matrix_of_constant_mass_is_zero():
    assert christoffel_matrix(sp.eye(2), [x, y], [xd, yd]) == sp.zeros(2, 2)


@pytest.mark.parametrize(
    ("changes", "field", "fragment"),
    [
        (dict(kinetic_energy=None), "kinetic_energy", "exactly one"),
        (dict(mass_matrix=sp.eye(3)), "kinetic_energy", "exactly one"),
        (dict(kinetic_energy=(xd**2 + yd**2 + thd**2) / 2 + xd), "kinetic_energy", "quadratic"),
        (dict(kinetic_energy=x**2), "kinetic_energy", "velocity"),
        (dict(kinetic_energy=None, mass_matrix=sp.eye(2)), "mass_matrix", "shape"),
        (
            dict(kinetic_energy=None, mass_matrix=sp.Matrix([[1, 1, 0], [0, 1, 0], [0, 0, 1]])),
            "mass_matrix",
            "symmetric",
        ),
        (dict(kinetic_energy=(xd**2 + yd**2 - thd**2) / 2), "mass_matrix", "positive definite"),
        (dict(constraints=sp.Matrix([[1, 0]])), "constraints", "shape"),
        (
            dict(
                constraints=sp.Matrix(
                    [[-sp.sin(th), sp.cos(th), 0], [-2 * sp.sin(th), 2 * sp.cos(th), 0]]
                )
            ),
            "constraints",
            "linearly dependent",
        ),
        (dict(inputs=sp.Matrix([[1], [0], [0]])), "inputs", "fewer"),
        (
            dict(inputs=sp.Matrix([[-sp.sin(th), 0], [sp.cos(th), 0], [0, 1]])),
            "inputs",
            "image of Âᵀ",
        ),
        (
            dict(inputs=sp.Matrix([[0, 0], [0, 0], [0, sp.Symbol("k")]])),
            "inputs",
            "without a value",
        ),
        (dict(potential=x, potential_forces=sp.Matrix([0, 0, 0])), "potential", "at most one"),
        (dict(potential_forces=sp.Matrix([0, 0])), "potential_forces", "shape"),
        (dict(velocities=(xd, yd)), "velocities", "one per coordinate"),
        (dict(constraints="not a matrix"), "constraints", "matrix"),
        (dict(parameters={sp.Symbol("k"): float("nan")}), "parameters.k", "finite"),
    ],
)
def test_validation_errors_name_the_field(changes, field, fragment):
    with pytest.raises(ValidationError) as info:
        make(**changes)
    assert info.value.field == field
    assert fragment in str(info.value)
    assert str(info.value).startswith(field)


@pytest.mark.parametrize(
    ("coordinates", "fragment"),
    [((), "empty"), ((x, x, th), "twice"), ((x, "y", th), "not a sympy Symbol")],
)
def test_bad_coordinates(coordinates, fragment):
    with pytest.raises(ValidationError, match=fragment) as info:
        ConstrainedSystem(coordinates, **UNICYCLE)
    assert info.value.field == "coordinates"


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        (dict(samples=0), "samples"),
        (dict(samples=2.5), "samples"),
        (dict(coordinate_ranges={th: (1.0, -1.0)}), "coordinate_ranges.theta"),
        (dict(coordinate_ranges={th: "wide"}), "coordinate_ranges.theta"),
        (dict(coordinate_ranges={sp.Symbol("z"): (0, 1)}), "coordinate_ranges.z"),
        (dict(parameters={sp.Symbol("k"): "abc"}), "parameters.k"),
        (dict(input_names="ab"), "input_names"),
        (dict(input_names=("a", "b", "c")), "input_names"),
    ],
)
def test_option_errors_name_the_field(changes, field):
    with pytest.raises(ValidationError) as info:
        make(**changes)
    assert info.value.field == field
