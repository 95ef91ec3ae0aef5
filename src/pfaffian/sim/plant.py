"""Plants: the true dynamics that a simulation integrates (eqs 8 and 35).

A plant maps (t, q, η, τ) to (q̇, η̇). :class:`NominalPlant` is eq. (8); :class:`UncertainPlant`
is eq. (35): (M_r + ΔM_r) η̇ = B_r τ − (C_r + ΔC_r) η − g_r − Δg_r + ϖ_r, with the uncertain
terms from a model compiled with an uncertainty. The controller never sees a plant: it holds
the nominal model only (Assumption 8, perfect sensing of the state).
"""

from __future__ import annotations

import numpy as np

from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.mechanics.solver import solve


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
        x, length k.

    Raises
    ------
    SingularityError
        If Aᵀ W² A is singular (rule of :mod:`pfaffian.mechanics.solver`).

    Examples
    --------
    >>> import numpy as np
    >>> weighted_least_squares(np.ones((2, 1)), np.array([0.0, 3.0]), np.array([1.0, 2.0]))
    array([2.4])
    """
    from pfaffian.sim.rolling_map import least_squares_kernel

    A = np.ascontiguousarray(A, dtype=np.float64)
    k = A.shape[1]
    x, normal, work = np.empty(k), np.empty((k, k)), np.empty((k, k))
    b, w = np.ascontiguousarray(b, dtype=np.float64), np.ascontiguousarray(w, dtype=np.float64)
    if not least_squares_kernel()(A, b, w, x, normal, work):
        raise SingularityError("weighted least squares", f"Aᵀ W² A singular for w = {w.tolist()}")
    return x
