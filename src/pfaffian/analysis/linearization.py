"""Linearization of the open-loop model about an equilibrium or a steady motion.

For ẋ = f(x) + G(x) τ (eqs 9–10) and a reference (x₀, τ₀) at which the kept states are
stationary, A = ∂(f + Gτ)/∂x and B = G(x₀) are taken by the complex step,
∂F/∂x_j = Im F(x₀ + i h e_j)/h with h = 10⁻³⁰: there is no subtractive cancellation, so
the derivatives are exact to rounding (the model's arithmetic must be analytic, which the
reduced models of :mod:`pfaffian.mechanics` are, including the Newton solve of implicit
coordinates).

A steady motion such as a bicycle running upright at constant speed is an equilibrium of the
states that are kept; ignorable (cyclic) coordinates that drift at constant rate, and
conserved speeds, are dropped with ``keep=`` after checking that the kept rows do not depend
on them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from pfaffian.errors import ValidationError

#: Complex step, dimensionless relative to the state's units.
COMPLEX_STEP = 1e-30
#: Kept rates larger than this at the reference make it neither equilibrium nor steady motion.
STEADY_ATOL = 1e-9


@dataclass(frozen=True)
class Linearization:
    """ẋ ≈ A (x − x₀) + B (τ − τ₀) about a reference.

    Parameters
    ----------
    A : numpy.ndarray
        State matrix over the kept states.
    B : numpy.ndarray
        Input matrix (kept states × inputs).
    states : tuple of str
        Names of the kept states.
    inputs : tuple of str
        Names of the inputs.
    reference : numpy.ndarray
        The full reference state x₀.
    """

    A: np.ndarray
    B: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    reference: np.ndarray

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A (1/s), sorted by real part then imaginary part.

        Returns
        -------
        numpy.ndarray
            Complex eigenvalues.
        """
        values = np.linalg.eigvals(self.A)
        return values[np.lexsort((values.imag, values.real))]


def _names(model: object) -> tuple[str, ...]:
    return tuple(str(s) for s in model.state)  # type: ignore[attr-defined]


def complex_step_jacobian(
    function: Callable[[np.ndarray], np.ndarray], point: np.ndarray, step: float = COMPLEX_STEP
) -> np.ndarray:
    """Jacobian of an analytic function by the complex step, exact to rounding.

    Parameters
    ----------
    function : callable
        ``F(z) -> ndarray`` accepting complex arguments.
    point : numpy.ndarray
        Real point.
    step : float, optional
        Imaginary step h.

    Returns
    -------
    numpy.ndarray
        ∂F/∂z at the point, shape (len(F), len(point)).
    """
    point = np.asarray(point, dtype=float)
    columns = []
    for j in range(point.size):
        z = point.astype(complex)
        z[j] += 1j * step
        columns.append(np.imag(np.asarray(function(z))) / step)
    return np.column_stack(columns)


def linearize(
    model: object,
    reference: ArrayLike,
    inputs: ArrayLike | None = None,
    *,
    keep: Sequence[sp.Symbol | str] | None = None,
) -> Linearization:
    """Linearize a reduced model about an equilibrium or a steady motion.

    Parameters
    ----------
    model : object
        A reduced model with ``state`` (symbols of x = [q, η]), ``n_inputs``,
        ``system.input_names`` and ``rates(x, tau)`` accepting complex arguments, e.g.
        :class:`~pfaffian.mechanics.implicit.ImplicitReduction`.
    reference : sequence of float
        x₀, the full state (rad, m, rad/s, m/s).
    inputs : sequence of float, optional
        τ₀ (default zero).
    keep : sequence of sympy.Symbol or str, optional
        The states to keep (default all); the others must not enter the kept rows.

    Returns
    -------
    Linearization
        A, B over the kept states.

    Raises
    ------
    ValidationError
        ``reference`` or ``inputs`` of the wrong size or not finite; ``keep`` naming unknown
        states or dropping a state that the kept rows depend on; ``reference`` at which the
        kept states are not stationary.
    """
    names = _names(model)
    x0 = np.asarray(reference, dtype=float)
    if x0.shape != (len(names),) or not np.all(np.isfinite(x0)):
        raise ValidationError("reference", f"has shape {x0.shape}", f"{len(names)} finite numbers")
    s = model.n_inputs  # type: ignore[attr-defined]
    tau0 = np.zeros(s) if inputs is None else np.asarray(inputs, dtype=float)
    if tau0.shape != (s,) or not np.all(np.isfinite(tau0)):
        raise ValidationError("inputs", f"has shape {tau0.shape}", f"{s} finite numbers")
    if keep is None:
        kept = list(range(len(names)))
    else:
        wanted = [str(k) for k in keep]
        unknown = [k for k in wanted if k not in names]
        if unknown or not wanted or len(set(wanted)) != len(wanted):
            raise ValidationError("keep", f"is {wanted}", f"distinct states among {list(names)}")
        kept = [names.index(k) for k in wanted]
    rates = model.rates  # type: ignore[attr-defined]
    at_reference = np.asarray(rates(x0, tau0))
    moving = np.max(np.abs(at_reference[kept]))
    if moving > STEADY_ATOL:
        raise ValidationError(
            "reference",
            f"the kept states are not stationary there (largest rate {moving:.3g})",
            "an equilibrium or steady motion of the kept states",
        )
    A_full = complex_step_jacobian(lambda z: rates(z, tau0), x0)
    B_full = complex_step_jacobian(lambda u: rates(x0, u), tau0) if s else np.zeros((len(x0), 0))
    dropped = [j for j in range(len(names)) if j not in kept]
    if dropped:
        coupling = np.max(np.abs(A_full[np.ix_(kept, dropped)]))
        if coupling > STEADY_ATOL * max(1.0, np.max(np.abs(A_full))):
            worst = dropped[int(np.argmax(np.max(np.abs(A_full[np.ix_(kept, dropped)]), axis=0)))]
            raise ValidationError(
                "keep",
                f"drops {names[worst]}, on which the kept states depend (|∂f/∂x| = {coupling:.3g})",
                "drop only ignorable coordinates and decoupled speeds",
            )
    return Linearization(
        A=A_full[np.ix_(kept, kept)],
        B=B_full[kept, :],
        states=tuple(names[j] for j in kept),
        inputs=tuple(model.system.input_names),  # type: ignore[attr-defined]
        reference=x0,
    )
