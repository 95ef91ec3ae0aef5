"""Export to python-control: the linear error dynamics and the nonlinear closed loop.

* :func:`error_dynamics` – the nominal output-error dynamics as a ``control.StateSpace``:
  the open chain of integrators of eq. (47), :math:`\\dot y_e = A_c^3 y_e + B_c^3 v`, or the
  closed PID loop of eq. (57), :math:`\\dot y_e = (A_c^3 - B_c^3[K_I\\ K_p\\ K_d]) y_e + B_c^3 w`,
  with :math:`y_e = [\\int e,\\ e,\\ \\dot e]`. Use python-control's poles, Bode and step
  plots, margins, ... on it.
* :func:`closed_loop_system` – plant, tracker and reference as a
  ``control.NonlinearIOSystem``: the state is the one pfaffian integrates,
  z = [q, η, ∫e, ∫∫e] (the tracker's integral states are states of the closed loop, with
  d/dt ∫e = e and d/dt ∫∫e = ∫e), the optional inputs are disturbance torques added to the
  tracker's τ, and the outputs are y = h(q) and, on request, other tracker signals.
  ``control.input_output_response`` then simulates exactly the loop of
  :func:`pfaffian.sim.simulate.simulate`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import control
import numpy as np

from pfaffian.control import _validation as check
from pfaffian.control.sliding_manifold import OptimalSlidingManifold, chain_of_integrators
from pfaffian.control.tracker import ControlSample, OutputTracker
from pfaffian.errors import ValidationError
from pfaffian.sim.adaptive import reference_at
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.reference import ReferenceTable

__all__ = [
    "CLOSED_LOOP_OUTPUTS",
    "ERROR_OUTPUTS",
    "closed_loop_initial_state",
    "closed_loop_system",
    "error_dynamics",
    "error_state_names",
]

#: Output choices of :func:`error_dynamics`: the whole error state or the error alone.
ERROR_OUTPUTS = ("y_e", "e")

#: Signal families :func:`closed_loop_system` can output, with their units.
CLOSED_LOOP_OUTPUTS = {
    "y": "output y = h(q), output unit",
    "e": "output error e = y − y_d, output unit",
    "e_dot": "error rate ė, output unit/s",
    "s": "sliding variable of eq. (58), output unit/s",
    "v_eq": "equivalent control of eq. (55), output unit/s²",
    "tau": "commanded torques/forces τ (without the disturbance), N·m or N",
}

#: A reference as a function of time: t (s) → (y_d, ẏ_d, ÿ_d).
ReferenceFunction = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _system_name(name: str | None, default: str) -> str:
    """A python-control system name: ``default`` with '.' replaced, or ``name`` checked."""
    if name is None:
        return default.replace(".", "_")
    if not isinstance(name, str) or "." in name:
        raise ValidationError("name", f"is {name!r}", "a string without '.' (python-control)")
    return name


def error_state_names(b: int) -> list[str]:
    """Names of the error state :math:`y_e = [\\int e,\\ e,\\ \\dot e]` of eq. (47).

    Parameters
    ----------
    b : int
        Output dimension.

    Returns
    -------
    list of str
        ``int_e_1 … int_e_b, e_1 … e_b, e_dot_1 … e_dot_b``.
    """
    return [f"{family}_{k + 1}" for family in ("int_e", "e", "e_dot") for k in range(b)]


def error_dynamics(
    manifold: OptimalSlidingManifold,
    *,
    closed_loop: bool = False,
    output: str = "y_e",
    name: str | None = None,
) -> control.StateSpace:
    """The nominal output-error dynamics as a python-control state-space system.

    Parameters
    ----------
    manifold : OptimalSlidingManifold
        The sliding-manifold design (gains :math:`K_I, K_p, K_d` of eq. 56).
    closed_loop : bool, optional
        ``False``: the open chain of eq. (47), input :math:`v` (output unit/s²).
        ``True``: the PID loop of eq. (57), :math:`A_{cl}` = ``manifold.closed_loop_matrix()``,
        input :math:`w` added to :math:`v_{eq}` (what the switching term :math:`v_s` or an
        unmodelled acceleration :math:`\\sigma_e` does, eq. 42).
    output : {"y_e", "e"}, optional
        Output the whole error state :math:`y_e` (C = I; then
        ``control.feedback(error_dynamics(m), m.gain_matrix)`` is the closed loop) or the
        output error :math:`e` only.
    name : str, optional
        System name without '.' (default ``"error_dynamics"`` or ``"error_dynamics_pid"``).

    Returns
    -------
    control.StateSpace
        3b states ``int_e_k, e_k, e_dot_k``, b inputs (``v_k`` or ``w_k``), continuous time.

    Raises
    ------
    ValidationError
        If ``manifold`` is not an :class:`OptimalSlidingManifold`, ``output`` is unknown or
        ``name`` holds a '.'.
    """
    if not isinstance(manifold, OptimalSlidingManifold):
        raise ValidationError("manifold", f"is {manifold!r}", "an OptimalSlidingManifold")
    if output not in ERROR_OUTPUTS:
        raise ValidationError("output", f"is {output!r}", " or ".join(ERROR_OUTPUTS))
    b = manifold.b
    A, B = chain_of_integrators(b)
    if closed_loop:
        A = manifold.closed_loop_matrix()
    states = error_state_names(b)
    if output == "y_e":
        C, outputs = np.eye(3 * b), states
    else:
        C, outputs = np.eye(3 * b)[b : 2 * b], states[b : 2 * b]
    return control.ss(
        A,
        B,
        C,
        np.zeros((C.shape[0], b)),
        states=states,
        inputs=[f"{'w' if closed_loop else 'v'}_{k + 1}" for k in range(b)],
        outputs=outputs,
        name=_system_name(name, "error_dynamics_pid" if closed_loop else "error_dynamics"),
    )


def _reference_function(reference: object) -> ReferenceFunction:
    if isinstance(reference, ReferenceTable):
        end = reference.time[-1]

        def tabulated(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            if not -1e-12 <= t <= end * (1 + 1e-12):
                raise ValidationError(
                    "t", f"is {t} s", f"inside the reference table, 0 ≤ t ≤ {end}"
                )
            return reference_at(reference, max(t, 0.0))

        return tabulated
    if callable(reference):
        return reference
    raise ValidationError(
        "reference", f"is {reference!r}", "a ReferenceTable or a function t -> (y_d, ẏ_d, ÿ_d)"
    )


def _checked_outputs(outputs: Sequence[str]) -> tuple[str, ...]:
    if isinstance(outputs, str):
        outputs = (outputs,)
    chosen = tuple(outputs)
    unknown = [o for o in chosen if o not in CLOSED_LOOP_OUTPUTS]
    if not chosen or unknown or len(set(chosen)) != len(chosen):
        raise ValidationError(
            "outputs", f"is {outputs!r}", f"distinct names among {', '.join(CLOSED_LOOP_OUTPUTS)}"
        )
    return chosen


def closed_loop_system(
    plant: NominalPlant,
    tracker: OutputTracker,
    reference: ReferenceTable | ReferenceFunction,
    *,
    disturbance: bool = False,
    outputs: Sequence[str] = ("y",),
    name: str | None = None,
) -> control.NonlinearIOSystem:
    """The closed loop plant + tracker + reference as a ``control.NonlinearIOSystem``.

    The right-hand side is that of :func:`pfaffian.sim.simulate.simulate` (and
    :func:`pfaffian.sim.adaptive.simulate_adaptive`): with z = [q, η, ∫e, ∫∫e],

    .. math::  \\dot q = N(q)\\eta, \\quad
               \\dot\\eta = \\text{plant}(t, q, \\eta, \\tau + d), \\quad
               \\tfrac{d}{dt}\\textstyle\\int e = e, \\quad
               \\tfrac{d}{dt}\\textstyle\\iint e = \\int e,

    where τ is the tracker's control at (q, η, ∫e, ∫∫e) and the reference at t (eqs 11, 25,
    55, 58, 72) and d the disturbance input. The tracker keeps no state of its own: its
    integral states are these states of the loop, and ∫∫e only enters the sliding variable
    (ORS), so for OPID it is a state that feeds nothing.

    Parameters
    ----------
    plant : NominalPlant
        The true dynamics (nominal, eq. 8, or uncertain, eq. 35).
    tracker : OutputTracker
        The controller (OPID or ORS) on the nominal model.
    reference : ReferenceTable or callable
        A table (interpolated between samples as in :func:`pfaffian.sim.adaptive.reference_at`;
        times outside it raise) or a function ``t -> (y_d, ẏ_d, ÿ_d)`` (s → output unit,
        output unit/s, output unit/s²).
    disturbance : bool, optional
        Give the system s inputs ``d_<input name>``: torques/forces (N·m or N) added to the
        tracker's τ before they reach the plant. Without, the system has no inputs.
    outputs : sequence of str, optional
        Signal families to output, in order, among :data:`CLOSED_LOOP_OUTPUTS`
        (default: y only).
    name : str, optional
        System name without '.' (default: ``"<model name> <OPID|ORS>"``, '.' replaced
        by '_').

    Returns
    -------
    control.NonlinearIOSystem
        Continuous-time system with states named after the model's coordinates and
        quasi-velocities, ``int_e_k`` and ``int2_e_k``.

    Raises
    ------
    ValidationError
        If the plant and the tracker's model disagree in size, ``reference`` is neither a
        table nor callable, ``outputs`` holds an unknown or repeated name, or ``name`` holds
        a '.'. During a
        simulation, a time outside the reference table (field ``"t"``).
    """
    model = tracker.model
    sizes = (model.n, model.n_eta, model.n_inputs)
    plant_sizes = (plant.model.n, plant.model.n_eta, plant.model.n_inputs)
    if sizes != plant_sizes:
        raise ValidationError(
            "plant",
            f"has (n, n − m, s) = {plant_sizes}, the tracker's model {sizes}",
            "the same system",
        )
    ref = _reference_function(reference)
    chosen = _checked_outputs(outputs)
    n, b = model.n, tracker.b
    input_names = model.input_names

    def split(x: np.ndarray) -> tuple[np.ndarray, ...]:
        return x[:n], x[n : n + b], x[n + b : n + 2 * b], x[n + 2 * b :]

    def control_at(t: float, x: np.ndarray) -> ControlSample:
        q, eta, int_e, int2_e = split(x)
        return tracker.evaluate(q, eta, int_e, int2_e, *ref(t))

    def update(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        q, eta, int_e, _ = split(x)
        sample = control_at(t, x)
        tau = sample.tau + np.asarray(u, dtype=float) if disturbance else sample.tau
        eta_dot = plant.acceleration(t, q, eta, tau)
        return np.concatenate([model.N(q) @ eta, eta_dot, sample.e, int_e])

    def output(t: float, x: np.ndarray, u: np.ndarray, params: dict) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        sample = None if chosen == ("y",) else control_at(t, x)
        parts = []
        for family in chosen:
            if family == "y":
                parts.append(model.output(x[:n]))
            else:
                parts.append(getattr(sample, family))
        return np.concatenate(parts)

    labels = {
        "y": [f"y_{k + 1}" for k in range(b)],
        "tau": input_names,
        **{f: [f"{f}_{k + 1}" for k in range(b)] for f in ("e", "e_dot", "s", "v_eq")},
    }
    states = [
        *model.coordinate_names,
        *model.quasi_velocity_names,
        *(f"int_e_{k + 1}" for k in range(b)),
        *(f"int2_e_{k + 1}" for k in range(b)),
    ]
    return control.nlsys(
        update,
        output,
        inputs=[f"d_{name_}" for name_ in input_names] if disturbance else 0,
        outputs=[label for family in chosen for label in labels[family]],
        states=states,
        name=_system_name(name, f"{model.metadata.get('name', 'system')} {tracker.kind}"),
    )


def closed_loop_initial_state(
    tracker: OutputTracker,
    reference: ReferenceTable | ReferenceFunction,
    q0: object,
    eta0: object,
    integral_states: tuple[object, object] | None = None,
) -> np.ndarray:
    """Initial state z(0) = [q0, η0, ∫e(0), ∫∫e(0)] of :func:`closed_loop_system`.

    Parameters
    ----------
    tracker : OutputTracker
        The controller.
    reference : ReferenceTable or callable
        The reference (its value at t = 0 is used).
    q0 : array_like
        Initial restricted coordinates (n).
    eta0 : array_like
        Initial quasi-velocities (n − m).
    integral_states : tuple of array_like, optional
        (∫e(0), ∫∫e(0)); by default those that start the motion on the sliding manifold
        (Remark 9), as in :func:`pfaffian.sim.simulate.simulate`.

    Returns
    -------
    numpy.ndarray
        z(0), n + (n − m) + 2b entries.

    Raises
    ------
    ValidationError
        If a vector has the wrong length or a non-finite entry.
    """
    model = tracker.model
    b = tracker.b
    q = check.vector(q0, "q0", model.n)
    eta = check.vector(eta0, "eta0", b)
    if integral_states is None:
        y_d0, y_dot_d0, _ = _reference_function(reference)(0.0)
        integral_states = tracker.initial_integral_states(q, eta, y_d0, y_dot_d0)
    if len(integral_states) != 2:
        raise ValidationError("integral_states", f"is {integral_states!r}", "(∫e(0), ∫∫e(0))")
    int_e = check.vector(integral_states[0], "integral_states.int_e0", b)
    int2_e = check.vector(integral_states[1], "integral_states.int2_e0", b)
    return np.concatenate([q, eta, int_e, int2_e])
