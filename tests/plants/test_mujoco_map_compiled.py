"""The compiled coordinate map against an independent least-squares solution (numpy's SVD).

The map (Gauss–Newton on ι_Q, then the weighted least squares of η) is compiled from
``sim/rolling_map.py.tmpl``; the oracle here solves the same two problems with
``numpy.linalg.lstsq`` on the √W-scaled system and a central-difference Jacobian of ι_Q, so
neither the normal equations nor the solver are shared.
"""

import numpy as np
import pytest

from pfaffian.errors import SingularityError, ValidationError
from pfaffian.plants.mujoco.coordinates import ITERATIONS
from pfaffian.sim.plant import weighted_least_squares


def _oracle(model, weights, q_full, q_full_dot):
    names = model.full_coordinate_names
    q = np.array([q_full[names.index(n)] for n in model.coordinate_names])
    for _ in range(ITERATIONS):
        h = 1e-6
        jacobian = np.array(
            [
                (model.full_coordinates(q + h * e) - model.full_coordinates(q - h * e)) / (2 * h)
                for e in np.eye(model.n)
            ]
        ).T
        residual = q_full - model.full_coordinates(q)
        q = q + np.linalg.lstsq(weights[:, None] * jacobian, weights * residual, rcond=None)[0]
    columns = np.array([model.full_velocities(q, e) for e in np.eye(model.n_eta)]).T
    eta = np.linalg.lstsq(weights[:, None] * columns, weights * q_full_dot, rcond=None)[0]
    return q, eta, columns


def test_the_compiled_map_is_the_weighted_least_squares_solution(setup):
    """Off Q (slipping wheels, soft linkage): q and η equal the oracle's, the columns are J N."""
    _, model, _, mapping = setup
    rng = np.random.default_rng(14)
    for _ in range(20):
        q = rng.normal(scale=0.5, size=model.n)
        eta = rng.normal(size=model.n_eta)
        q_full = model.full_coordinates(q) + rng.normal(scale=1e-3, size=len(mapping.weights))
        q_full_dot = model.full_velocities(q, eta) + rng.normal(
            scale=1e-2, size=len(mapping.weights)
        )
        assert mapping.update(q_full, q_full_dot)
        q_o, eta_o, columns_o = _oracle(model, mapping.weights, q_full, q_full_dot)
        # Gauss–Newton stops after ITERATIONS: both take the same step, up to the Jacobian's
        # difference quotient (forward, 1e-7, in the map; central here)
        np.testing.assert_allclose(mapping.q, q_o, atol=1e-7)
        np.testing.assert_allclose(mapping.eta, eta_o, atol=1e-6)
        np.testing.assert_allclose(mapping.columns, columns_o, atol=1e-6)
        np.testing.assert_array_equal(mapping.velocity_columns(mapping.q), mapping.columns)


def test_a_non_finite_measurement_is_reported_not_mapped(setup):
    _, model, _, mapping = setup
    q_full = model.full_coordinates(np.zeros(model.n))
    q_full[0] = np.nan
    assert not mapping.update(q_full, np.zeros_like(q_full))
    with pytest.raises(ValidationError, match="q_full"):
        mapping.reduce(q_full, np.zeros_like(q_full))


def test_weighted_least_squares_against_lstsq_and_its_singular_case():
    rng = np.random.default_rng(3)
    A, b, w = rng.normal(size=(9, 3)), rng.normal(size=9), rng.uniform(1e-3, 1.0, size=9)
    expected = np.linalg.lstsq(w[:, None] * A, w * b, rcond=None)[0]
    np.testing.assert_allclose(weighted_least_squares(A, b, w), expected, rtol=1e-10)
    with pytest.raises(SingularityError):
        weighted_least_squares(np.ones((4, 2)), b[:4], w[:4])


def test_weights_of_the_wrong_length_are_refused(setup):
    from pfaffian.sim.rolling_map import RollingMap

    _, model, _, _ = setup
    with pytest.raises(ValidationError, match="weights"):
        RollingMap(model, [1.0, 1.0])
