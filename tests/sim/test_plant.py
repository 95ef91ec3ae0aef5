"""Plants: the true dynamics refuse a singular mass matrix with the shared rule."""

import numpy as np
import pytest

from pfaffian.errors import SingularityError
from pfaffian.sim.plant import NominalPlant


class _SingularMass:
    """A stand-in model whose reduced mass matrix is exactly singular (a massless mode)."""

    n = 2

    def M_r(self, q):
        return np.array([[1.0, 0.0], [0.0, 0.0]])

    def bias(self, q, eta):
        return np.zeros(2)

    def B_r(self, q):
        return np.eye(2)


def test_an_exactly_singular_mass_matrix_is_a_singularity_error_not_a_linalg_error():
    plant = NominalPlant(_SingularMass())  # type: ignore[arg-type]
    with pytest.raises(SingularityError, match=r"true mass matrix is singular: .* t = 0\.5000 s"):
        plant.acceleration(0.5, np.zeros(2), np.zeros(2), np.ones(2))
