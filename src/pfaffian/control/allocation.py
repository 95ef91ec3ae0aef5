"""Torque allocation: solve :math:`B_r \\tau = b` for the actuator torques (Remark 8).

With more actuators than quasi-velocities (``s > n - m``) the input matrix :math:`B_r` of
eq. (11) is wide and :math:`B_r \\tau = b`, with :math:`b = C_r\\eta + g_r + M_r\\mu`, has many
solutions. The paper takes the minimum-norm one (right Moore–Penrose pseudo-inverse);
:class:`WeightedPseudoInverseAllocator` minimizes a weighted norm instead.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

import pfaffian.checks as check
from pfaffian.errors import SingularityError, ValidationError

__all__ = [
    "RANK_RTOL",
    "Allocator",
    "PseudoInverseAllocator",
    "WeightedPseudoInverseAllocator",
    "min_norm_solution",
]

#: :math:`B_r` is treated as rank deficient (:math:`B_r B_r^T` singular) when its smallest
#: singular value is below ``RANK_RTOL`` times its largest, i.e. when
#: ``cond(B_r B_r^T) > RANK_RTOL**-2 = 1e16``.
RANK_RTOL = 1e-8


def _validated_system(B_r: object, b: object) -> tuple[np.ndarray, np.ndarray]:
    B = check.matrix(B_r, "B_r")
    rhs = check.vector(b, "b", B.shape[0])
    return B, rhs


def min_norm_solution(B: np.ndarray, rhs: np.ndarray, what: str) -> np.ndarray:
    """Minimum-Euclidean-norm solution of ``B x = rhs`` for full-row-rank ``B`` (via SVD).

    Parameters
    ----------
    B : numpy.ndarray
        (k, s) matrix, k ≤ s.
    rhs : numpy.ndarray
        (k,) right-hand side.
    what : str
        The matrix's name in a :class:`~pfaffian.errors.SingularityError`.

    Returns
    -------
    numpy.ndarray
        x = Bᵀ(BBᵀ)⁻¹ rhs.

    Raises
    ------
    SingularityError
        If ``B`` is rank deficient (:data:`RANK_RTOL`).
    """
    U, sv, Vt = np.linalg.svd(B, full_matrices=False)
    rows = B.shape[0]
    if sv.size < rows or sv[-1] <= RANK_RTOL * sv[0]:
        smallest = sv[-1] if sv.size == rows else 0.0
        raise SingularityError(
            what,
            f"{what} of shape {B.shape} does not have full row rank {rows} "
            f"(singular values {sv[0]:.3g} ... {smallest:.3g}, relative threshold "
            f"{RANK_RTOL:.0e})",
        )
    tau: np.ndarray = Vt.T @ ((U.T @ rhs) / sv)
    return tau


class Allocator(ABC):
    """Strategy that turns a required generalized force into actuator torques."""

    #: Whether the allocator has bounds it can fail to meet (``allocate_checked`` may say
    #: ``False``); the engines report ``allocation_infeasible_fraction`` only then.
    bounded = False

    @abstractmethod
    def allocate(self, B_r: object, b: object) -> np.ndarray:
        """Return torques :math:`\\tau` with :math:`B_r \\tau = b`.

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix of eq. (8), with ``k <= s``.
        b : array_like, shape (k,)
            Required reduced generalized force, :math:`C_r\\eta + g_r + M_r\\mu` (eq. 11),
            in the units of :math:`B_r\\tau` (e.g. N·m).

        Returns
        -------
        numpy.ndarray, shape (s,)
            Actuator torques :math:`\\tau`, e.g. N·m.
        """

    def allocate_checked(
        self, B_r: object, b: object, lateral_mps2: float = 0.0
    ) -> tuple[np.ndarray, bool]:
        """Torques and whether the demand was met within the allocator's bounds.

        An allocator without bounds always meets it (``True``); a traction-aware one
        (:mod:`pfaffian.control.traction`) says when the demand exceeds what traction and
        motors allow.

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix of eq. (8).
        b : array_like, shape (k,)
            Required reduced generalized force (eq. 11).
        lateral_mps2 : float, optional
            Lateral acceleration of the reference, m/s² (used by the traction-aware
            allocators, eq. A3–A4; ignored without bounds).

        Returns
        -------
        tuple
            (τ, met).
        """
        return self.allocate(B_r, b), True


class PseudoInverseAllocator(Allocator):
    """Minimum-norm allocation :math:`\\tau = B_r^T(B_r B_r^T)^{-1} b` (Remark 8).

    The right Moore–Penrose pseudo-inverse; of all solutions of :math:`B_r\\tau = b` it has
    the smallest :math:`\\|\\tau\\|_2`. Computed from the singular-value decomposition of
    :math:`B_r`, which is equivalent and better conditioned than forming
    :math:`B_r B_r^T`.

    Examples
    --------
    >>> import numpy as np
    >>> PseudoInverseAllocator().allocate(np.array([[1.0, 1.0]]), np.array([2.0]))
    array([1., 1.])
    """

    def allocate(self, B_r: object, b: object) -> np.ndarray:
        """Return the minimum-norm torques solving :math:`B_r \\tau = b`.

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix of eq. (8), full row rank ``k <= s``.
        b : array_like, shape (k,)
            Required reduced generalized force (e.g. N·m).

        Returns
        -------
        numpy.ndarray, shape (s,)
            :math:`\\tau = B_r^T (B_r B_r^T)^{-1} b`, e.g. N·m.

        Raises
        ------
        ValidationError
            If ``B_r`` is not a finite matrix or ``b`` not a finite vector of length ``k``.
        SingularityError
            If :math:`B_r B_r^T` is singular (``B_r`` rank deficient, see
            :data:`RANK_RTOL`).
        """
        B, rhs = _validated_system(B_r, b)
        return min_norm_solution(B, rhs, "B_r B_r^T")


class WeightedPseudoInverseAllocator(Allocator):
    """Weighted minimum-norm allocation: minimize :math:`\\tau^T W \\tau` s.t. :math:`B_r\\tau = b`.

    The solution is :math:`\\tau = W^{-1}B_r^T(B_r W^{-1} B_r^T)^{-1} b`, computed as
    :math:`\\tau = L^{-T} (B_r L^{-T})^{+} b` with the Cholesky factor :math:`W = L L^T`.
    A large :math:`W_{jj}` makes actuator ``j`` expensive, e.g. to spare a weak motor.

    Parameters
    ----------
    W : array_like, shape (s, s)
        Symmetric positive definite weight (dimensionless, or the inverse square of the
        torque unit).

    Raises
    ------
    ValidationError
        If ``W`` is not a finite symmetric positive definite matrix.
    """

    def __init__(self, W: object) -> None:
        weight = check.spd_matrix(W, "W")
        self._W = weight
        self._W.setflags(write=False)
        self._L = np.linalg.cholesky(weight)

    @property
    def W(self) -> np.ndarray:
        """Weight matrix :math:`W`, shape (s, s), read-only."""
        return self._W

    def allocate(self, B_r: object, b: object) -> np.ndarray:
        """Return the torques of least :math:`\\tau^T W \\tau` solving :math:`B_r \\tau = b`.

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix of eq. (8), full row rank ``k <= s``; ``s`` must equal the
            size of ``W``.
        b : array_like, shape (k,)
            Required reduced generalized force (e.g. N·m).

        Returns
        -------
        numpy.ndarray, shape (s,)
            :math:`\\tau = W^{-1}B_r^T(B_r W^{-1} B_r^T)^{-1} b`, e.g. N·m.

        Raises
        ------
        ValidationError
            If the shapes do not match or an entry is not finite.
        SingularityError
            If :math:`B_r W^{-1} B_r^T` is singular (``B_r`` rank deficient).
        """
        B, rhs = _validated_system(B_r, b)
        size = self._W.shape[0]
        if B.shape[1] != size:
            raise ValidationError(
                "B_r", f"has {B.shape[1]} columns but W is {size}x{size}", f"shape (k, {size})"
            )
        # tau = L^-T z with z the minimum-norm solution of (B L^-T) z = b.
        B_scaled = np.linalg.solve(self._L, B.T).T
        z = min_norm_solution(B_scaled, rhs, "B_r W^-1 B_r^T")
        return np.linalg.solve(self._L.T, z)
