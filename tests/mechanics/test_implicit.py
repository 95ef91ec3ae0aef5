"""Implicit holonomic constraints: the bead on x + sin x/2 + y + sin y/2 = 0, both ways."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.errors import ConvergenceError, SingularityError, ValidationError
from pfaffian.mechanics import ConstrainedSystem, ImplicitReduction, reduce_system
from pfaffian.sim.open_loop import simulate_open_loop
from pfaffian.sim.simulate import Settings

x, y = sp.symbols("x y", real=True)
xd, yd = sp.symbols("x_dot y_dot", real=True)
m, g = sp.symbols("m g", positive=True)
PHI = x + sp.sin(x) / 2 + y + sp.sin(y) / 2


def planar_particle(phi, potential=m * g * y):
    """A particle in the plane (m = 0.5 kg) on the curve φ = 0, given as its Pfaffian row."""
    return ConstrainedSystem(
        (x, y),
        constraints=sp.Matrix([[phi.diff(x), phi.diff(y)]]),
        inputs=sp.zeros(2, 0),
        kinetic_energy=m * (xd**2 + yd**2) / 2,
        potential=potential,
        parameters={m: 0.5, g: 9.81},
    )


@pytest.fixture(scope="module")
def bead():
    return planar_particle(PHI)


def test_closed_form_elimination_is_refused_with_a_pointer(bead):
    with pytest.raises(ValidationError, match="no coordinate can be eliminated") as error:
        reduce_system(bead).inclusion
    assert "ImplicitReduction" in str(error.value)
    # issue 12: sympy's NotImplementedError no longer leaks
    with pytest.raises(ValidationError, match="cannot solve") as error:
        reduce_system(bead, eliminate=[y]).inclusion
    assert error.value.field == "eliminate"


@pytest.mark.parametrize("holonomic", [None, [PHI]], ids=["detected", "declared"])
def test_bead_declared_and_detected(bead, holonomic):
    model = ImplicitReduction(bead, holonomic=holonomic, dependent=[y], quasi_velocities=[xd])
    assert sp.simplify(model.holonomic[0] - PHI) == 0
    assert model.coordinate_names == ["x"]
    # by symmetry the curve is y = −x, where gravity pulls along it with g/2
    np.testing.assert_allclose(model.full_coordinates(np.array([0.7])), [0.7, -0.7], atol=1e-15)
    np.testing.assert_allclose(model.rates(np.array([0.7, 1.2])), [1.2, 9.81 / 2], atol=1e-13)
    assert model.verify_classification().dimensions == (1, 1, 1)


def test_inclusion_jacobian_is_the_implicit_function_theorem(bead):
    model = ImplicitReduction(bead, holonomic=[PHI], dependent=[y], quasi_velocities=[xd])
    q = np.array([0.3])
    J = model.inclusion_jacobian(model.full_coordinates(q))
    h = 1e-6
    difference = (model.full_coordinates(q + h) - model.full_coordinates(q - h)) / (2 * h)
    np.testing.assert_allclose(J[:, 0], difference, atol=1e-9)
    assert J[0, 0] == 1.0


def test_passive_open_loop_conserves_energy_on_the_curve(bead):
    model = ImplicitReduction(bead, holonomic=[PHI], dependent=[y], quasi_velocities=[xd])
    run = simulate_open_loop(
        model, np.array([0.0]), np.array([0.5]), Settings(dt_s=1e-3, steps=1500, integrator="rk4")
    )
    assert run.attributes["passive"] and run.attributes["engine"] == "open_loop"
    q_full = run["q_full"]
    residual = q_full[:, 0] + np.sin(q_full[:, 0]) / 2 + q_full[:, 1] + np.sin(q_full[:, 1]) / 2
    assert np.max(np.abs(residual)) < 1e-14
    # energy ½ m (ẋ² + ẏ²) + m g y with ẏ = J ẋ
    slope = -(1 + np.cos(q_full[:, 0]) / 2) / (1 + np.cos(q_full[:, 1]) / 2)
    speed = run["eta"][:, 0]
    energy = 0.25 * speed**2 * (1 + slope**2) + 0.5 * 9.81 * q_full[:, 1]
    assert np.ptp(energy) < 1e-9
    assert run["tau"].shape == (len(run.time), 0)


def test_open_loop_input_law(bead):
    pushed = ConstrainedSystem(
        (x, y),
        constraints=sp.Matrix([[PHI.diff(x), PHI.diff(y)]]),
        inputs=sp.Matrix([1, 0]),
        kinetic_energy=m * (xd**2 + yd**2) / 2,
        parameters={m: 0.5},
    )
    model = ImplicitReduction(pushed, holonomic=[PHI], dependent=[y], quasi_velocities=[xd])
    run = simulate_open_loop(
        model, np.array([0.0]), np.array([0.0]), Settings(dt_s=1e-3, steps=10, integrator="rk4"),
        input_law=lambda t, q, eta: np.array([1.0]),
    )  # fmt: skip
    np.testing.assert_allclose(run["tau"][:, 0], 1.0)
    assert run["eta"][-1, 0] > 0
    with pytest.raises(ValidationError, match="input_law"):
        simulate_open_loop(
            model, np.array([0.0]), np.array([0.0]), Settings(steps=10),
            input_law=lambda t, q, eta: np.zeros(2),
        )  # fmt: skip
    with pytest.raises(ValidationError, match="q0"):
        simulate_open_loop(model, np.array([np.nan]), np.array([0.0]), Settings(steps=10))
    with pytest.raises(ValidationError, match="plant"):
        simulate_open_loop(object(), np.array([0.0]), np.array([0.0]), Settings(steps=10))


def test_newton_failures_are_named():
    circle = planar_particle(x**2 + y**2 - 1, potential=0)
    model = ImplicitReduction(
        circle, holonomic=[x**2 + y**2 - 1], dependent=[y], quasi_velocities=[xd], initial=[1.0]
    )
    np.testing.assert_allclose(model.full_coordinates(np.array([0.6]), np.array([0.5])), [0.6, 0.8])
    with pytest.raises(SingularityError, match="not determined"):
        model.full_coordinates(np.array([0.0]), np.array([0.0]))
    with pytest.raises(ConvergenceError, match="did not converge"):
        model.full_coordinates(np.array([1.5]), np.array([0.5]))


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"holonomic": [PHI], "dependent": [], "quasi_velocities": [xd]}, "dependent"),
        ({"holonomic": [PHI], "dependent": [m], "quasi_velocities": [xd]}, "dependent"),
        ({"holonomic": [PHI], "dependent": [y], "quasi_velocities": [xd, yd]}, "quasi_velocities"),
        ({"holonomic": [PHI + g * m * 0 + sp.Symbol("k")], "dependent": [y],
          "quasi_velocities": [xd]}, "holonomic"),
        ({"holonomic": [x - y], "dependent": [y], "quasi_velocities": [xd]}, "holonomic"),
        ({"holonomic": PHI, "dependent": [y], "quasi_velocities": [xd]}, "holonomic"),
        ({"holonomic": [PHI], "dependent": [y], "quasi_velocities": [xd], "initial": [np.nan]},
         "initial"),
    ],
)  # fmt: skip
def test_bad_declarations_name_the_field(bead, options, field):
    with pytest.raises(ValidationError) as error:
        ImplicitReduction(bead, **options)
    assert error.value.field == field


def test_wrong_classification_is_refused(bead):
    # declaring no holonomic constraint: the closure (dimension 1) contradicts p = 0
    undeclared = ImplicitReduction(bead, holonomic=[], dependent=[], quasi_velocities=[xd])
    with pytest.raises(ValidationError, match="p = 1"):
        undeclared.verify_classification()


def test_nothing_detected_is_refused():
    sleigh_like = ConstrainedSystem(
        (x, y, sp.Symbol("theta", real=True)),
        constraints=sp.Matrix([[-sp.sin(sp.Symbol("theta", real=True)),
                                sp.cos(sp.Symbol("theta", real=True)), 0]]),
        inputs=sp.zeros(3, 0),
        mass_matrix=sp.eye(3),
    )  # fmt: skip
    v = sleigh_like.velocities
    with pytest.raises(ValidationError, match="no closed combination") as error:
        ImplicitReduction(sleigh_like, holonomic=None, dependent=[y], quasi_velocities=v[::2])
    assert error.value.field == "holonomic"
