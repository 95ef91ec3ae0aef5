"""pfaffian.analysis: the control analysis of Section III for any reduced system.

- :func:`reachability` – reachability distribution of the partially linearized system
  (Proposition 1, eqs 11–15);
- :func:`feedback_linearizability` – the distributions F_k of eq. (16) (Proposition 2);
- :func:`relative_degree`, :func:`decoupling_determinant`, :func:`output_acceleration_check`,
  :func:`linearizing_feedback`, :func:`reduced_force_target` – input–output linearization
  (eqs 11, 18–26);
- :func:`observability` – the observability codistribution, drift only (the paper's proof)
  or invariant under drift and inputs (Proposition 6, eqs 89–93);
- :func:`tracking_error_zero_dynamics`, :func:`straight_reference`,
  :func:`zero_dynamics_stability`, :func:`internal_velocity_matrix` – the zero dynamics of
  observable internal states and their local stability (eqs 27–33, 94–97);
- :func:`analyze`, :func:`analysis_report`, :func:`analysis_summary` – all of it for one system.

Rank decisions are numeric at random sample states; see :mod:`pfaffian.analysis.evaluation`.
Every derivative along q is the total one (:func:`total_derivative`): an implicit ι_Q
(:class:`~pfaffian.mechanics.implicit_reduced.ImplicitReducedSystem`) is analysed through
its dependent coordinates q_d(q).
"""

from pfaffian.analysis.evaluation import total_derivative
from pfaffian.analysis.io_linearization import (
    OutputAccelerationCheck,
    decoupling_determinant,
    linearizing_feedback,
    output_acceleration_check,
    reduced_force_target,
    relative_degree,
)
from pfaffian.analysis.linearizability import FeedbackLinearizability, feedback_linearizability
from pfaffian.analysis.observability import Observability, observability
from pfaffian.analysis.reachability import (
    Reachability,
    partially_linearized_fields,
    reachability,
)
from pfaffian.analysis.report import SystemAnalysis, analysis_report, analysis_summary, analyze
from pfaffian.analysis.zero_dynamics import (
    ZeroDynamics,
    internal_velocity_matrix,
    observable_internal_coordinates,
    straight_reference,
    tracking_error_zero_dynamics,
    zero_dynamics_stability,
)

__all__ = [
    "FeedbackLinearizability",
    "Observability",
    "OutputAccelerationCheck",
    "Reachability",
    "SystemAnalysis",
    "ZeroDynamics",
    "analysis_report",
    "analysis_summary",
    "analyze",
    "decoupling_determinant",
    "feedback_linearizability",
    "internal_velocity_matrix",
    "linearizing_feedback",
    "observability",
    "observable_internal_coordinates",
    "output_acceleration_check",
    "partially_linearized_fields",
    "reachability",
    "reduced_force_target",
    "relative_degree",
    "straight_reference",
    "total_derivative",
    "tracking_error_zero_dynamics",
    "zero_dynamics_stability",
]
