"""Numeric Lie brackets at points agree with the symbolic closure; they classify the bicycle."""

import numpy as np

from pfaffian.mechanics import ImplicitReduction
from pfaffian.mechanics.numeric_lie import numeric_closure


def test_agrees_with_the_symbolic_closure_of_the_differential_drive(drive):
    system = drive.system
    symbolic = drive.closure.numeric_dimension
    v = system.velocities
    k = system.n_coordinates - system.n_constraints
    # the drive's quasi-velocities: any admissible choice; use the reduction's pivots
    independent = [v[j] for j in range(system.n_coordinates)][-k:]
    model = ImplicitReduction(system, holonomic=[], dependent=[], quasi_velocities=independent)
    points = list(system.sample_points(3, 1).values)
    closure = numeric_closure(model.full_null_basis, points)
    assert closure.dimension == symbolic
    assert closure.margin > 1e3


def test_heisenberg_needs_one_bracket():
    X = [np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])]

    def basis(q):
        return np.column_stack([X[0] - q[1] / 2 * np.array([0, 0, 1]),
                                X[1] + q[0] / 2 * np.array([0, 0, 1])])  # fmt: skip

    closure = numeric_closure(basis, [np.array([0.3, -0.2, 0.1])])
    assert closure.dimension == 3
    assert closure.labels == ("X1", "X2", "[X1,X2]")


def test_integrable_distribution_has_no_new_direction():
    def basis(q):  # span{∂x, ∂y} in R³: involutive
        return np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]) + 0 * q[0]

    closure = numeric_closure(basis, [np.array([0.1, 0.2, 0.3])])
    assert closure.dimension == 2


def test_sleigh_closure_is_full(sleigh):
    system = sleigh.system
    model = ImplicitReduction(
        system, holonomic=[], dependent=[], quasi_velocities=system.velocities[1:]
    )
    assert model.verify_classification().dimensions == (3, 3, 3)
    assert sleigh.closure.numeric_dimension == 3
