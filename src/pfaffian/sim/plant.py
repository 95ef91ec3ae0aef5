"""Plants: the true dynamics that a simulation integrates (eqs 8 and 35).

A plant maps (t, q, η, τ) to (q̇, η̇). :class:`NominalPlant` is eq. (8); :class:`UncertainPlant`
is eq. (35): (M_r + ΔM_r) η̇ = B_r τ − (C_r + ΔC_r) η − g_r − Δg_r + ϖ_r, with the uncertain
terms from a model compiled with an uncertainty. The controller never sees a plant: it holds
the nominal model only (Assumption 8, perfect sensing of the state).
"""

from __future__ import annotations

import types
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np

from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.mechanics.solver import solve, solve_in_place


class NominalPlant:
    """The nominal reduced dynamics, eq. (8).

    Parameters
    ----------
    model : NumericModel
        Compiled reduced model.
    """

    def __init__(self, model: NumericModel) -> None:
        self.model = model

    def mass_and_bias(
        self, t: float, q: np.ndarray, eta: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """True mass matrix and bias at a state.

        Parameters
        ----------
        t : float
            Time, s (unused by the nominal plant).
        q : numpy.ndarray
            Restricted coordinates.
        eta : numpy.ndarray
            Quasi-velocities.

        Returns
        -------
        tuple of numpy.ndarray
            (M_r, C_r η + g_r).
        """
        return self.model.M_r(q), self.model.bias(q, eta)

    def acceleration(self, t: float, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """η̇ for given torques.

        Parameters
        ----------
        t : float
            Time, s.
        q : numpy.ndarray
            Restricted coordinates.
        eta : numpy.ndarray
            Quasi-velocities.
        tau : numpy.ndarray
            Input torques/forces (s entries), N·m or N.

        Returns
        -------
        numpy.ndarray
            η̇.

        Raises
        ------
        SingularityError
            If the true mass matrix is singular (the rule of :mod:`pfaffian.mechanics.solver`,
            shared with the compiled loop).
        """
        mass, bias = self.mass_and_bias(t, q, eta)
        force = self.model.B_r(q) @ tau - bias
        return solve(mass, force, "true mass matrix", f"at t = {t:.4f} s, q = {q.tolist()}")

    def derivative(self, t: float, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """ẋ = [N η; η̇] for x = [q, η] (eq. 9).

        Parameters
        ----------
        t : float
            Time, s.
        x : numpy.ndarray
            State [q, η].
        tau : numpy.ndarray
            Inputs.

        Returns
        -------
        numpy.ndarray
            ẋ.
        """
        n = self.model.n
        q, eta = x[:n], x[n:]
        return np.concatenate([self.model.N(q) @ eta, self.acceleration(t, q, eta, tau)])


class UncertainPlant(NominalPlant):
    """The uncertain reduced dynamics, eq. (35).

    Parameters
    ----------
    model : NumericModel
        Model compiled with an uncertainty (has ``delta_M_r`` and ``delta_bias``).
    theta : numpy.ndarray, optional
        Uncertainty parameter vector (default: the model's defaults).
    """

    def __init__(self, model: NumericModel, theta: np.ndarray | None = None) -> None:
        super().__init__(model)
        if not model.has_uncertainty:
            raise ValidationError("plant", "the model was compiled without an uncertainty")
        names = model.uncertainty_parameters
        self.theta = model.uncertainty_defaults if theta is None else np.asarray(theta, dtype=float)
        if self.theta.shape != (len(names),):
            raise ValidationError(
                "plant.theta", f"has shape {self.theta.shape}", f"({len(names)},): {names}"
            )

    def mass_and_bias(
        self, t: float, q: np.ndarray, eta: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """True mass matrix M_r + ΔM_r and bias (C_r + ΔC_r)η + g_r + Δg_r − ϖ_r.

        Parameters
        ----------
        t : float
            Time, s.
        q : numpy.ndarray
            Restricted coordinates.
        eta : numpy.ndarray
            Quasi-velocities.

        Returns
        -------
        tuple of numpy.ndarray
            (mass, bias).
        """
        m = self.model
        return (
            m.M_r(q) + m.delta_M_r(q, t, self.theta),
            m.bias(q, eta) + m.delta_bias(q, eta, t, self.theta),
        )


def weighted_least_squares_into(
    A: np.ndarray,
    b: np.ndarray,
    w: np.ndarray,
    G: np.ndarray,
    x: np.ndarray,
    work: np.ndarray,
    m: int,
    k: int,
) -> bool:
    """argmin ‖W (A x − b)‖ by the normal equations, in scalar code (numba compiles it).

    The one implementation of the coordinate map of a measurement (the slip plant's, the
    MuJoCo plant's): (Aᵀ W² A) x = Aᵀ W² b, solved by
    :func:`pfaffian.mechanics.solver.solve_in_place`. The compiled slip loop inlines it;
    :func:`weighted_least_squares` calls it compiled. It allocates nothing.

    Parameters
    ----------
    A : numpy.ndarray
        Columns, at least m×k (the first m rows and k columns are read).
    b : numpy.ndarray
        Target, length ≥ m.
    w : numpy.ndarray
        Weight per row (W = diag(w)), length ≥ m.
    G : numpy.ndarray
        Scratch for the normal matrix, at least k×k.
    x : numpy.ndarray
        The solution on return, length ≥ k.
    work : numpy.ndarray
        Scratch of the solver, at least k×k.
    m, k : int
        Rows and columns.

    Returns
    -------
    bool
        ``False`` if the normal matrix is singular (rule of :mod:`pfaffian.mechanics.solver`).
    """
    for i in range(k):
        x[i] = 0.0
        for j in range(k):
            G[i, j] = 0.0
    for r in range(m):  # row by row, skipping zeros: each entry summed over r in order
        for i in range(k):
            if A[r, i] != 0.0:
                x[i] += A[r, i] * (w[r] * w[r]) * b[r]
                for j in range(i, k):
                    G[i, j] += A[r, i] * (w[r] * w[r]) * A[r, j]
    for i in range(k):
        for j in range(i):
            G[i, j] = G[j, i]
    return solve_in_place(G, x, work, k)


def least_squares_kernel(jit: Callable[[Any], Any], solver: Callable[..., bool]) -> Any:
    """:func:`weighted_least_squares_into` compiled by a numba decorator with a given solver.

    Numba resolves a function's globals when it compiles it; this compiles a copy of
    :func:`weighted_least_squares_into` whose ``solve_in_place`` is ``solver`` (a compiled
    :func:`pfaffian.mechanics.solver.solve_in_place`).

    Parameters
    ----------
    jit : callable
        The decorator (``numba.njit(...)``; the identity runs it as Python).
    solver : callable
        ``solve_in_place`` as the compiled code calls it.

    Returns
    -------
    callable
        The compiled function.
    """
    source = weighted_least_squares_into
    scope = {**source.__globals__, "solve_in_place": solver}
    return jit(types.FunctionType(source.__code__, scope, source.__name__))


@cache
def _compiled_least_squares() -> Any:
    """:func:`weighted_least_squares_into` compiled (once per process, machine code cached)."""
    import numba

    solver = numba.njit(cache=True, error_model="numpy", inline="always")(solve_in_place)
    return least_squares_kernel(numba.njit(cache=True, error_model="numpy"), solver)


def weighted_least_squares(A: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """argmin ‖W (A x − b)‖ by the normal equations: the rolling state nearest a measurement.

    The compiled ``weighted_least_squares_in_place`` of :mod:`pfaffian.sim.rolling_map`
    (the one implementation; the MuJoCo coordinate map calls it inside its compiled map).

    Parameters
    ----------
    A : numpy.ndarray
        Columns, m×k with full column rank and few columns (k ≤ m).
    b : numpy.ndarray
        Target, length m.
    w : numpy.ndarray
        Weight per row (W = diag(w)), length m.

    Returns
    -------
    numpy.ndarray
        x, length k (:func:`weighted_least_squares_into`).

    Raises
    ------
    SingularityError
        If the normal matrix is singular.
    """
    m, k = A.shape
    x = np.empty(k)
    columns = np.ascontiguousarray(A, dtype=np.float64)
    target = np.ascontiguousarray(b, dtype=np.float64)
    weights = np.ascontiguousarray(w, dtype=np.float64)
    if not _compiled_least_squares()(
        columns, target, weights, np.empty((k, k)), x, np.empty((k, k)), m, k
    ):
        raise SingularityError("weighted least-squares matrix", f"of {m}×{k} columns")
    return x
