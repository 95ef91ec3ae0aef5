"""The control analysis of Section III for one reduced system, as a typed record or a dict.

:func:`analyze` runs every analysis of this package with one set of sample states:
classification (from the core), reachability (Prop. 1), full-state feedback
linearizability (Prop. 2), relative degree, det F and the ÿ = w + Fμ check (eqs 18–26),
the observability codistribution in both constructions (Prop. 6) and the tracking-error
zero dynamics about straight motion forward and backward (eqs 33, 97).
:func:`analysis_report` returns the same as a JSON-serialisable dict (the
``pfaffian analyze MODEL --json`` output). For a model without an output the output-dependent
entries are ``None`` and ``null_reasons`` says why.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import sympy as sp

import pfaffian.checks as checks
from pfaffian.analysis.io_linearization import (
    OutputAccelerationCheck,
    decoupling_determinant,
    output_acceleration_check,
    relative_degree,
)
from pfaffian.analysis.linearizability import FeedbackLinearizability, feedback_linearizability
from pfaffian.analysis.observability import Observability, observability
from pfaffian.analysis.reachability import Reachability, reachability
from pfaffian.analysis.zero_dynamics import (
    ZeroDynamics,
    observable_internal_coordinates,
    zero_dynamics_stability,
)
from pfaffian.errors import PfaffianError, ValidationError
from pfaffian.mechanics.reduction import ReducedSystem

#: What the report says of an output whose decoupling matrix has det F ≡ 0.
SINGULAR_F = "the decoupling matrix F is singular everywhere (det F ≡ 0)"

#: Speed of the output point along the straight references of the zero-dynamics test, m/s.
REFERENCE_SPEED = 1.0


@dataclass
class SystemAnalysis:
    """Every analysis of one reduced system at one set of sample states.

    Parameters
    ----------
    model : str
        Name of the system.
    state : tuple of str
        x = [q, η].
    samples : int
        Number of sample states.
    seed : int
        Their seed.
    closure_dimension : int
        dim of the involutive closure of D = im N̂.
    holonomic : int
        Number p of holonomic constraints.
    nonholonomic : int
        Number m of nonholonomic constraints.
    reachability : Reachability
        Proposition 1.
    linearizability : FeedbackLinearizability
        Proposition 2.
    relative_degree : list of (int or None) or None
        Per output; ``None`` without an output.
    det_F : sympy.Expr or None
        Simplified det F.
    output_acceleration : OutputAccelerationCheck or None
        The ÿ = w + Fμ check.
    observability_drift : Observability or None
        Construction A.
    observability_inputs : Observability or None
        Construction B.
    internal : dict or None
        Observable internal coordinates used for the zero dynamics.
    zero_dynamics : dict or None
        ``{"forward": ZeroDynamics, "backward": ZeroDynamics}``.
    null_reasons : dict
        Why an entry is ``None``.
    """

    model: str
    state: tuple[str, ...]
    samples: int
    seed: int
    closure_dimension: int
    holonomic: int
    nonholonomic: int
    reachability: Reachability
    linearizability: FeedbackLinearizability
    relative_degree: list[int | None] | None = None
    det_F: sp.Expr | None = None
    output_acceleration: OutputAccelerationCheck | None = None
    observability_drift: Observability | None = None
    observability_inputs: Observability | None = None
    internal: dict[str, sp.Expr] | None = None
    zero_dynamics: dict[str, ZeroDynamics] | None = None
    null_reasons: dict[str, str] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """The JSON-serialisable report (see :func:`analysis_report`).

        Returns
        -------
        dict
            Plain Python values only (str, int, float, bool, None, lists, dicts).
        """
        A, B = self.observability_drift, self.observability_inputs
        report: dict[str, Any] = {
            "model": self.model,
            "samples": self.samples,
            "seed": self.seed,
            "state": list(self.state),
            "state_dimension": len(self.state),
            "closure_dimension": self.closure_dimension,
            "holonomic": self.holonomic,
            "nonholonomic": self.nonholonomic,
            "reachability_rank": self.reachability.generic_rank,
            "reachability": self.reachability.as_dict(),
            "full_state_linearizable": self.linearizability.linearizable,
            "full_state_linearizability": self.linearizability.as_dict(),
            "has_output": self.relative_degree is not None,
            "relative_degree": None if self.relative_degree is None else list(self.relative_degree),
            "det_F": None if self.det_F is None else str(self.det_F),
            "output_acceleration_residual": None,
            "observability_rank_moving": None if A is None else A.rank_moving,
            "observability_rank_rest": None if A is None else A.rank_rest,
            "observability_rank_moving_invariant_under_G": None if B is None else B.rank_moving,
            "observability_rank_rest_invariant_under_G": None if B is None else B.rank_rest,
            "observability": None,
            "unobservable": None,
            "zero_dynamics": None,
            "null_reasons": dict(self.null_reasons),
        }
        if self.output_acceleration is not None:
            report["output_acceleration_residual"] = self.output_acceleration.relative
        if A is not None and B is not None:
            report["observability"] = {"drift": A.as_dict(), "drift_and_inputs": B.as_dict()}
            directions = A.unobservable
            report["unobservable"] = None if directions is None else sorted(directions)
        if self.zero_dynamics is not None:
            forward, backward = self.zero_dynamics["forward"], self.zero_dynamics["backward"]
            report["zero_dynamics"] = {
                "internal": list(forward.internal),
                "speed": REFERENCE_SPEED,
                "forward": forward.stability,
                "backward": backward.stability,
                "eigenvalues": {
                    "forward": forward.as_dict()["eigenvalues"],
                    "backward": backward.as_dict()["eigenvalues"],
                },
                "details": {"forward": forward.as_dict(), "backward": backward.as_dict()},
            }
        return report


#: Most sample states an analysis takes (each costs symbolic-numeric rank work).
MAX_SAMPLES = 200


def analyze(
    reduced: ReducedSystem,
    samples: int = 8,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> SystemAnalysis:
    """Run the whole control analysis of Section III on a reduced system.

    Parameters
    ----------
    reduced : ReducedSystem
        The system; output-dependent analyses need ``output=`` given to ``reduce_system``.
        An implicit ι_Q (:class:`~pfaffian.mechanics.implicit_reduced.ImplicitReducedSystem`)
        is analysed through the total derivative along q (q_d solved by Newton's method).
    samples : int, optional
        Number of random sample states (2 … 200), shared by every rank decision.
    seed : int, optional
        Seed of the sample states (≥ 0).
    progress : callable, optional
        ``progress(stage)`` is called before each stage (``"reachability (Prop. 1)"`` …),
        e.g. to show a status line; the analysis itself prints nothing.

    Returns
    -------
    SystemAnalysis
        The typed results.

    Raises
    ------
    ValidationError
        For a wrong ``reduced``, ``samples`` or ``seed``.
    """
    if not isinstance(reduced, ReducedSystem):
        raise ValidationError("reduced", f"is a {type(reduced).__name__}", "a ReducedSystem")
    samples = checks.integer(samples, "samples", minimum=2, maximum=MAX_SAMPLES)
    seed = checks.integer(seed, "seed", minimum=0)
    stage = progress or (lambda _stage: None)
    stage("constraint classification")
    classification = reduced.classification
    stage("reachability (Prop. 1)")
    reach = reachability(reduced, samples, seed)
    stage("feedback linearizability (Prop. 2)")
    result = SystemAnalysis(
        model=reduced.system.name,
        state=tuple(str(s) for s in reduced.state),
        samples=samples,
        seed=seed,
        closure_dimension=classification.closure_dimension,
        holonomic=classification.p,
        nonholonomic=classification.m,
        reachability=reach,
        linearizability=feedback_linearizability(reduced, samples, seed, reachability_result=reach),
    )
    if not reduced.has_output:
        reason = "the model has no output y = h(q) (output= was not given to reduce_system)"
        for key in (
            "relative_degree", "det_F", "output_acceleration_residual",
            "observability_rank_moving", "observability_rank_rest",
            "observability_rank_moving_invariant_under_G",
            "observability_rank_rest_invariant_under_G", "observability", "unobservable",
            "zero_dynamics",
        ):  # fmt: skip
            result.null_reasons[key] = reason
        return result
    stage("relative degree and det F (eqs 18-26)")
    result.relative_degree = relative_degree(reduced, samples, seed)
    result.det_F = decoupling_determinant(reduced)
    singular = result.det_F == 0
    if singular:
        reason = f"{SINGULAR_F}: the input-output linearization (eqs 18-26) does not exist"
        for key in ("output_acceleration_residual", "zero_dynamics"):
            result.null_reasons[key] = reason
    else:
        result.output_acceleration = output_acceleration_check(reduced, samples, seed)
    stage("observability (Prop. 6)")
    result.observability_drift = observability(reduced, "drift", samples, seed)
    result.observability_inputs = observability(reduced, "drift_and_inputs", samples, seed)
    if result.observability_drift.unobservable is None:
        result.null_reasons["unobservable"] = (
            "the annihilator at moving states is not constant across the samples"
        )
    if singular:
        return result
    degrees = result.relative_degree
    if any(r is None for r in degrees):
        result.null_reasons["zero_dynamics"] = "an output has no finite relative degree"
        return result
    finite = [r for r in degrees if r is not None]  # all of them, see above
    internal = observable_internal_coordinates(reduced, result.observability_drift, finite)
    result.internal = internal
    if not internal:
        result.null_reasons["zero_dynamics"] = "no observable internal states"
        return result
    stage("zero dynamics (eqs 33, 97)")
    try:
        result.zero_dynamics = zero_dynamics_stability(reduced, internal, REFERENCE_SPEED)
    except PfaffianError as error:
        result.null_reasons["zero_dynamics"] = str(error)
    return result


def analysis_report(
    reduced: ReducedSystem,
    samples: int = 8,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The control analysis of a reduced system as a JSON-serialisable dict.

    Keys include ``reachability_rank``, ``state_dimension``, ``closure_dimension``,
    ``holonomic``, ``nonholonomic``, ``full_state_linearizable``, ``relative_degree``,
    ``det_F`` (simplified, as a string), ``observability_rank_moving``,
    ``observability_rank_rest`` (construction A, drift only),
    ``observability_rank_moving_invariant_under_G``,
    ``observability_rank_rest_invariant_under_G`` (construction B), ``unobservable``
    (sorted) and ``zero_dynamics`` (``forward``/``backward`` stability and eigenvalues as
    [real, imaginary] pairs), plus details of each analysis and ``null_reasons``.

    Parameters
    ----------
    reduced : ReducedSystem
        The system (e.g. ``vehicle.reduce(vehicle.default_parameters())`` of a vehicle).
    samples : int, optional
        Number of random sample states (2 … 200).
    seed : int, optional
        Seed of the sample states (≥ 0).
    progress : callable, optional
        See :func:`analyze`.

    Returns
    -------
    dict
        The report; ``json.dumps`` accepts it.
    """
    return analyze(reduced, samples, seed, progress).as_dict()


def analysis_summary(report: dict[str, Any]) -> str:
    """The headline numbers of :func:`analysis_report` as a few lines of text.

    Parameters
    ----------
    report : dict
        An analysis report.

    Returns
    -------
    str
        Closure dimension with the holonomic/nonholonomic counts, reachability, full-state
        linearizability, relative degree and det F, the unobservable directions while moving,
        and the zero-dynamics verdicts.
    """
    zero = report.get("zero_dynamics") or {}
    unobservable = report.get("unobservable")
    lines = [
        f"{report['model']}: closure dimension {report['closure_dimension']}, "
        f"p = {report['holonomic']} holonomic, m = {report['nonholonomic']} nonholonomic",
        f"reachability rank {report['reachability_rank']} of {report['state_dimension']}; "
        f"full-state linearizable: {report['full_state_linearizable']}",
        f"relative degree {report.get('relative_degree')}, det F = {report.get('det_F')}",
        "unobservable while moving: "
        + (", ".join(unobservable) if unobservable else "none" if unobservable == [] else "—"),
        f"zero dynamics: forward {zero.get('forward', '—')}, backward {zero.get('backward', '—')}",
    ]
    return "\n".join(lines)
