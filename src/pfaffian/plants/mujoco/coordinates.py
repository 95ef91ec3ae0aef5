"""The coordinate map: an engine's full state (q̂, q̂̇) → the reduced model's (q, η).

An engine's vehicle is never exactly on the constraint manifold Q: its wheels creep and
slip, its linkage is soft. The controller needs a point of Q and an admissible velocity, so
the map takes the nearest ones in a weighted least-squares sense:

* q minimises ‖W (ι_Q(q) − q̂)‖ (Gauss–Newton from the measured restricted coordinates,
  finite-difference Jacobian of ι_Q);
* η minimises ‖W (J N(q) η − q̂̇)‖ (linear least squares; J N η is the model's
  ``full_velocities``).

W weighs the pose and the steering angles (m, rad) by 1 and the wheel spin angles by
``spin_weight`` (10⁻³). When the wheels slip, the pose therefore decides: θ comes from the
body's measured heading (the spin angles absorb the difference, keeping their measured
mean), and the wheel-rate quasi-velocity is the rate at which the wheel *would* spin rolling
with the body's measured motion, not its own slipping spin; on Q (no slip) the map is exact.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from pfaffian.mechanics.numeric import NumericModel
from pfaffian.sim.plant import weighted_least_squares

#: Weight of the wheel spin angles and rates against the pose and steering (per rad).
SPIN_WEIGHT = 1e-3
#: Gauss–Newton iterations (ι_Q is linear in the spin angles and the measured steering
#: angles nearly satisfy the linkage: one iteration leaves a residual of second order).
ITERATIONS = 1
#: Finite-difference step of the Jacobian of ι_Q.
STEP = 1e-7


class CoordinateMap:
    """Nearest point of Q and nearest admissible velocity to a measured full state.

    Parameters
    ----------
    model : NumericModel
        The reduced model (``full_coordinates`` and ``full_velocities`` kernels).
    spins : iterable of str
        Full coordinates that are wheel spin angles (weighted by :data:`SPIN_WEIGHT`).
    """

    def __init__(self, model: NumericModel, spins: Iterable[str]) -> None:
        self.model = model
        full = model.full_coordinate_names
        spins = set(spins)
        self.weights = np.array([SPIN_WEIGHT if n in spins else 1.0 for n in full])
        self._restricted = np.array([full.index(n) for n in model.coordinate_names])
        self._unit_q = STEP * np.eye(model.n)
        self._unit_eta = np.eye(model.n_eta)

    def velocity_columns(self, q: np.ndarray) -> np.ndarray:
        """q̂̇ per unit of each quasi-velocity at q: the columns of J N.

        Parameters
        ----------
        q : numpy.ndarray
            Restricted coordinates.

        Returns
        -------
        numpy.ndarray
            Shape (n̂, b).
        """
        return np.array([self.model.full_velocities(q, e) for e in self._unit_eta]).T

    def configuration(self, q_full: np.ndarray) -> np.ndarray:
        """q with ι_Q(q) nearest to a measured q̂.

        Parameters
        ----------
        q_full : numpy.ndarray
            Measured full coordinates.

        Returns
        -------
        numpy.ndarray
            Restricted coordinates.
        """
        model, w = self.model, self.weights
        q = np.array(q_full[self._restricted], dtype=float)
        for _ in range(ITERATIONS):
            base = model.full_coordinates(q)
            jacobian = (np.array([model.full_coordinates(q + e) for e in self._unit_q]) - base).T
            q = q + weighted_least_squares(jacobian / STEP, q_full - base, w)
        return q

    def quasi_velocities(self, q: np.ndarray, q_full_dot: np.ndarray) -> np.ndarray:
        """η with J N(q) η nearest to a measured q̂̇.

        Parameters
        ----------
        q : numpy.ndarray
            Restricted coordinates (from :meth:`configuration`).
        q_full_dot : numpy.ndarray
            Measured full velocities.

        Returns
        -------
        numpy.ndarray
            Quasi-velocities.
        """
        return weighted_least_squares(self.velocity_columns(q), q_full_dot, self.weights)

    def reduce(self, q_full: np.ndarray, q_full_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, η) of a measured full state.

        Parameters
        ----------
        q_full : numpy.ndarray
            Measured full coordinates.
        q_full_dot : numpy.ndarray
            Measured full velocities.

        Returns
        -------
        tuple of numpy.ndarray
            (q, η).
        """
        q = self.configuration(q_full)
        return q, self.quasi_velocities(q, q_full_dot)
