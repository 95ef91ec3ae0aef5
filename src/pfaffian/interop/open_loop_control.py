"""Export of the open-loop model to python-control: linearizations and the nonlinear plant.

* :func:`linearization_to_ss` – a :class:`~pfaffian.analysis.linearization.Linearization`
  (A, B about an equilibrium or steady motion) as a ``control.StateSpace`` whose outputs
  are the kept states (or a chosen subset), with the state and input names;
* :func:`open_loop_system` – the plant ẋ = f(x) + G(x) τ as a ``control.NonlinearIOSystem``
  with inputs τ and outputs the state x = [q, η]; ``control.input_output_response``
  integrates it, ``control.linearize`` linearizes it numerically.
"""

from __future__ import annotations

from collections.abc import Sequence

import control
import numpy as np

from pfaffian.analysis.linearization import Linearization
from pfaffian.errors import ValidationError
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.sim.open_loop import PlantDynamics
from pfaffian.sim.plant import NominalPlant

__all__ = ["linearization_to_ss", "open_loop_system"]


def linearization_to_ss(
    linearization: Linearization, outputs: Sequence[str] | None = None, name: str = "linearized"
) -> control.StateSpace:
    """A linearization as a python-control state-space system.

    Parameters
    ----------
    linearization : Linearization
        From :func:`pfaffian.analysis.linearization.linearize`.
    outputs : sequence of str, optional
        States to output (C selects them; default all states).
    name : str, optional
        System name.

    Returns
    -------
    control.StateSpace
        ẋ = A x + B τ, y = C x, continuous time, with named states, inputs and outputs.

    Raises
    ------
    ValidationError
        If ``linearization`` is not a Linearization, has no inputs, or ``outputs`` names an
        unknown state.
    """
    if not isinstance(linearization, Linearization):
        raise ValidationError("linearization", f"is {linearization!r}", "a Linearization")
    states = list(linearization.states)
    chosen = states if outputs is None else [str(o) for o in outputs]
    unknown = [o for o in chosen if o not in states]
    if unknown or not chosen:
        raise ValidationError("outputs", f"is {chosen}", f"states among {states}")
    C = np.eye(len(states))[[states.index(o) for o in chosen]]
    B = linearization.B
    if B.shape[1] == 0:
        raise ValidationError(
            "linearization",
            "has no inputs (a passive system); python-control 0.10 cannot build a "
            "state-space system without inputs",
            "a system with inputs, or use linearization.A and its eigenvalues directly",
        )
    return control.ss(
        linearization.A,
        B,
        C,
        np.zeros((len(chosen), B.shape[1])),
        states=states,
        inputs=list(linearization.inputs),
        outputs=chosen,
        name=name,
    )


def open_loop_system(
    plant: NominalPlant | ImplicitReduction, name: str = "plant"
) -> control.NonlinearIOSystem:
    """The open-loop plant as a python-control nonlinear I/O system.

    Parameters
    ----------
    plant : NominalPlant or ImplicitReduction
        The dynamics (a compiled model's plant, or a numerically reduced model).
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        States and outputs x = [q, η], inputs τ (none for a passive system).

    Raises
    ------
    ValidationError
        For another plant type (field ``plant``).
    """
    dynamics = PlantDynamics(plant)
    names = dynamics.names
    states = [*names["coordinate"], *names["quasi_velocity"]]

    def update(t: float, x: np.ndarray, u: np.ndarray, params: object = None) -> np.ndarray:
        tau = np.asarray(u, dtype=float).reshape(dynamics.s)
        return np.asarray(dynamics.derivative(t, np.asarray(x, dtype=float), tau))

    return control.nlsys(
        update,
        lambda t, x, u, params=None: np.asarray(x),
        inputs=list(names["input"]) if dynamics.s else 0,
        outputs=states,
        states=states,
        name=name,
    )
