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

The map is the compiled ``rolling_state`` of :mod:`pfaffian.sim.rolling_map` on the model's
kernels, into buffers allocated once: one call per control update, nothing allocated.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.sim import rolling_map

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

    Attributes
    ----------
    q, eta : numpy.ndarray
        The last :meth:`update`'s restricted coordinates and quasi-velocities (overwritten by
        the next one: copy them to keep them).
    columns : numpy.ndarray
        The velocity columns J N at :attr:`q`, shape (n̂, b) (:meth:`velocity_columns`).
    """

    def __init__(self, model: NumericModel, spins: Iterable[str]) -> None:
        self.model = model
        full = model.full_coordinate_names
        spins = set(spins)
        m, n, b = len(full), model.n, model.n_eta
        self.weights = np.array([SPIN_WEIGHT if name in spins else 1.0 for name in full])
        self._restricted = np.array([full.index(name) for name in model.coordinate_names], np.int64)
        self.q, self.eta, self.columns = np.zeros(n), np.zeros(b), np.zeros((m, b))
        k = max(n, b)
        self._scratch = (
            np.zeros((m, n)), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(n), np.zeros(b),
            np.zeros((k, k)), np.zeros((k, k)),
        )  # fmt: skip
        self._map = rolling_map.rolling_state_kernel(model.module)

    def update(self, q_full: np.ndarray, q_full_dot: np.ndarray) -> bool:
        """Map a measured full state into :attr:`q`, :attr:`eta` and :attr:`columns`.

        Parameters
        ----------
        q_full : numpy.ndarray
            Measured full coordinates (float64).
        q_full_dot : numpy.ndarray
            Measured full velocities (float64).

        Returns
        -------
        bool
            ``False`` if the measurement is not finite (nothing is mapped).

        Raises
        ------
        SingularityError
            If a normal matrix of the least squares is singular (rule of
            :mod:`pfaffian.mechanics.solver`).
        """
        outcome = self._map(
            q_full, q_full_dot, self.weights, self._restricted, STEP,
            ITERATIONS, self.q, self.eta, self.columns, *self._scratch,
        )  # fmt: skip
        if outcome == rolling_map.SINGULAR:
            raise SingularityError(
                "coordinate map", f"normal equations singular at q̂ = {q_full.tolist()}"
            )
        return bool(outcome == rolling_map.OK)

    def reduce(self, q_full: np.ndarray, q_full_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, η) of a measured full state (new arrays).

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

        Raises
        ------
        ValidationError
            If the measurement is not finite.
        """
        self._checked(q_full, q_full_dot)
        return self.q.copy(), self.eta.copy()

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
        self._checked(q_full, np.zeros(len(q_full)))
        return self.q.copy()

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
        units = np.eye(self.model.n_eta)
        return np.array([self.model.full_velocities(q, e) for e in units]).T

    def _checked(self, q_full: np.ndarray, q_full_dot: np.ndarray) -> None:
        if not self.update(np.asarray(q_full, dtype=float), np.asarray(q_full_dot, dtype=float)):
            raise ValidationError("q_full", "is not finite", "finite numbers")
