"""pfaffian.control: the optimal sliding-mode output tracker (Section IV of the paper).

- :class:`OptimalSlidingManifold`: finite-horizon LQR gains and sliding variable
  (eqs. 47–58, Appendix I); :func:`solve_tpbvp` is an independent cross-check.
- :class:`SwitchingLaw`: switching control of Theorem 1 with optional boundary layer
  (eqs. 59–62, 72, 102).
- :class:`PseudoInverseAllocator`, :class:`WeightedPseudoInverseAllocator`: torque
  allocation for :math:`B_r\\tau = b` (Remark 8); :class:`LoadWeightedAllocator`,
  :class:`TractionAllocator` (with :class:`WheelTraction`, :func:`box_qp`): the
  traction-aware allocations that respect the wheels' friction circles, from the normal
  loads of :func:`plane_loads`.
- :func:`uncertainty_ratio`, :func:`lambda_matrix`, :func:`sigma_e`,
  :func:`sigma_from_uncertainty`, :func:`assumption_margins`: monitors of Assumptions 9
  and 11.

- :class:`ActuatorLimits`, :func:`limit_in_place`: motor saturation and slew-rate limits;
  :class:`Sampling`, :func:`gaussian`: sampled-data control with a delayed measurement and
  counter-based white noise.

- :class:`OutputTracker`: OPID and ORS, the linearizing feedback of eqs (11, 25) with the
  manifold, the switching law and an allocator (Fig. 1); it holds a nominal
  :class:`~pfaffian.mechanics.numeric.NumericModel` and solves with
  :mod:`pfaffian.mechanics.solver`. The other classes are pure numpy/scipy.
"""

from pfaffian.control.actuators import ActuatorLimits, limit_in_place
from pfaffian.control.allocation import (
    Allocator,
    PseudoInverseAllocator,
    WeightedPseudoInverseAllocator,
)
from pfaffian.control.loads import plane_loads, transferred_centre
from pfaffian.control.monitors import (
    AssumptionMargins,
    assumption_margins,
    lambda_matrix,
    sigma_e,
    sigma_from_uncertainty,
    uncertainty_ratio,
)
from pfaffian.control.sampling import Sampling, gaussian
from pfaffian.control.sliding_manifold import (
    IllConditionedWarning,
    OptimalSlidingManifold,
    TPBVPSolution,
    solve_tpbvp,
)
from pfaffian.control.switching import EPS1_MAX, SwitchingLaw, sat
from pfaffian.control.tracker import ControlSample, OutputTracker
from pfaffian.control.traction import (
    LoadWeightedAllocator,
    TractionAllocator,
    WheelTraction,
    box_qp,
)

__all__ = [
    "EPS1_MAX",
    "ActuatorLimits",
    "Allocator",
    "AssumptionMargins",
    "ControlSample",
    "IllConditionedWarning",
    "LoadWeightedAllocator",
    "OptimalSlidingManifold",
    "OutputTracker",
    "PseudoInverseAllocator",
    "Sampling",
    "SwitchingLaw",
    "TPBVPSolution",
    "TractionAllocator",
    "WeightedPseudoInverseAllocator",
    "WheelTraction",
    "assumption_margins",
    "box_qp",
    "gaussian",
    "lambda_matrix",
    "limit_in_place",
    "plane_loads",
    "sat",
    "sigma_e",
    "sigma_from_uncertainty",
    "solve_tpbvp",
    "transferred_centre",
    "uncertainty_ratio",
]
