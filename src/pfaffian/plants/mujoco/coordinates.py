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

The map is :class:`pfaffian.sim.rolling_map.RollingMap` (compiled, into buffers allocated
once: one call per control update, nothing allocated) with these weights.
"""

from __future__ import annotations

from collections.abc import Iterable

from pfaffian.mechanics.numeric import NumericModel
from pfaffian.sim.rolling_map import RollingMap

#: Weight of the wheel spin angles and rates against the pose and steering (per rad).
SPIN_WEIGHT = 1e-3
#: Gauss–Newton iterations (ι_Q is linear in the spin angles and the measured steering
#: angles nearly satisfy the linkage: one iteration leaves a residual of second order).
ITERATIONS = 1
#: Finite-difference step of the Jacobian of ι_Q.
STEP = 1e-7


class CoordinateMap(RollingMap):
    """Nearest point of Q and nearest admissible velocity to a measured full state.

    :class:`~pfaffian.sim.rolling_map.RollingMap` with the weights of the module docstring.

    Parameters
    ----------
    model : NumericModel
        The reduced model (``full_coordinates`` and ``full_velocities`` kernels).
    spins : iterable of str
        Full coordinates that are wheel spin angles (weighted by :data:`SPIN_WEIGHT`).
    """

    def __init__(self, model: NumericModel, spins: Iterable[str]) -> None:
        spins = set(spins)
        weights = [SPIN_WEIGHT if name in spins else 1.0 for name in model.full_coordinate_names]
        super().__init__(model, weights, STEP, ITERATIONS)
