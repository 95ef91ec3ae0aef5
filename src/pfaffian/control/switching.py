"""Switching control law of Theorem 1, with optional boundary layer (eqs. 59–62, 72, 102).

The law is :math:`v_{s,i} = -\\beta\\,\\mathrm{sgn}(s_i)` (eq. 62) or, with a boundary layer
of width :math:`\\kappa`, :math:`v_{s,i} = -\\beta\\,\\mathrm{sat}(s_i/\\kappa)` (eq. 72), with
the gain :math:`\\beta` chosen by the equality in eq. (61), i.e. eq. (102).

Theorem 1 is proved for an output of dimension ``b = 2`` (Assumption 10): the proof uses
properties of 2×2 matrices (:math:`\\|\\Lambda^{-1}\\| = \\|\\Lambda\\|/\\det\\Lambda`) and the
constants :math:`\\sqrt 2 = \\|I_2\\|_F` and :math:`\\|v_s\\| \\le \\sqrt 2\\,\\beta`. The law is
computed here for any ``b`` with the same formulas, but the attractivity guarantee only
holds for ``b = 2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import pfaffian.checks as check
from pfaffian.control import _validation as bounds

__all__ = ["EPS1_MAX", "SwitchingLaw", "sat"]

#: Upper bound of :math:`\epsilon_1` in Assumption 9: :math:`1/(1+\sqrt 2)` = 0.414214.
EPS1_MAX = bounds.EPS1_MAX


def sat(x: object) -> np.ndarray:
    """Saturation function of eq. (72), applied elementwise.

    Parameters
    ----------
    x : array_like
        Argument, e.g. :math:`s_i/\\kappa` (dimensionless).

    Returns
    -------
    numpy.ndarray
        ``-1`` where ``x <= -1``, ``x`` where ``-1 < x < 1``, ``+1`` where ``x >= 1``.
    """
    clipped: np.ndarray = np.clip(np.asarray(x, dtype=float), -1.0, 1.0)
    return clipped


@dataclass(frozen=True)
class SwitchingLaw:
    """Switching law :math:`v_s` of Theorem 1 (eqs. 59–62) with optional boundary layer (72).

    Parameters
    ----------
    eps1 : float
        Bound :math:`\\epsilon_1` of Assumption 9 on
        :math:`\\|F M_r^{-1}\\Delta M_r F^{-1}\\|_F`; ``0 < eps1 < 1/(1+sqrt(2))``
        (dimensionless). Table I: 0.31.
    eps2 : float
        Bound :math:`\\epsilon_2` of Assumption 11 on :math:`\\|\\sigma_e\\|`; ``eps2 > 0``,
        output unit/s². Table I: 1.
    beta0 : float
        Strictly positive margin :math:`\\beta_0` of eq. (61), output unit/s². Table I: 1e-4.
    kappa : float or None, default None
        Boundary-layer width :math:`\\kappa` of eq. (72), output unit/s (the unit of
        :math:`s`); ``None`` selects the sign function of eq. (62). Table I: 0.55.

    Raises
    ------
    ValidationError
        If a parameter is not a finite real number in its allowed range.

    Notes
    -----
    Norms are Euclidean for vectors. ``sgn(0) = 0``. The guarantee of Theorem 1 holds for
    ``b = 2`` only (see the module docstring); for ``|s_i| >= kappa`` the boundary-layer law
    coincides with the sign law, so inequality (71) holds there too.

    Examples
    --------
    >>> law = SwitchingLaw(eps1=0.31, eps2=1.0, beta0=1e-4, kappa=0.55)
    >>> round(law.k0, 6)
    0.449275
    """

    eps1: float
    eps2: float
    beta0: float
    kappa: float | None = None

    def __post_init__(self) -> None:
        eps1 = bounds.eps1_bound(self.eps1)
        eps2 = bounds.eps2_bound(self.eps2)
        beta0 = check.real_scalar(self.beta0, "beta0", lower=0.0, allowed="0 < beta0 < inf")
        object.__setattr__(self, "eps1", eps1)
        object.__setattr__(self, "eps2", eps2)
        object.__setattr__(self, "beta0", beta0)
        if self.kappa is not None:
            kappa = check.real_scalar(
                self.kappa, "kappa", lower=0.0, allowed="0 < kappa < inf, or None for sgn"
            )
            object.__setattr__(self, "kappa", kappa)

    @property
    def k0(self) -> float:
        """Constant :math:`k_0 = \\epsilon_1/(1-\\epsilon_1)` of eq. (60) (float)."""
        return self.eps1 / (1.0 - self.eps1)

    def alpha(self, v_eq: object) -> float:
        """Return :math:`\\alpha` of eq. (59).

        .. math::  \\alpha = \\frac{(\\sqrt2+\\epsilon_1)(\\|v_{eq}\\|+\\epsilon_2)+\\|v_{eq}\\|}
                   {1-\\epsilon_1}

        Parameters
        ----------
        v_eq : array_like, shape (b,)
            Equivalent control of eq. (55), output unit/s².

        Returns
        -------
        float
            :math:`\\alpha`, output unit/s².

        Raises
        ------
        ValidationError
            If ``v_eq`` is not a finite vector.
        """
        norm = self._norm(v_eq)
        return ((math.sqrt(2.0) + self.eps1) * (norm + self.eps2) + norm) / (1.0 - self.eps1)

    def beta(self, v_eq: object) -> float:
        """Return the switching gain of eq. (102), the equality case of eq. (61).

        :math:`\\beta = \\alpha/(1-\\sqrt2 k_0) + \\beta_0`; :math:`1 - \\sqrt2 k_0 > 0`
        because :math:`\\epsilon_1 < 1/(1+\\sqrt2)`.

        Parameters
        ----------
        v_eq : array_like, shape (b,)
            Equivalent control of eq. (55), output unit/s².

        Returns
        -------
        float
            :math:`\\beta`, output unit/s².

        Raises
        ------
        ValidationError
            If ``v_eq`` is not a finite vector.
        """
        return self.alpha(v_eq) / (1.0 - math.sqrt(2.0) * self.k0) + self.beta0

    def control(self, s: object, v_eq: object) -> np.ndarray:
        """Return the switching control :math:`v_s` of eq. (62), or eq. (72) with ``kappa``.

        Parameters
        ----------
        s : array_like, shape (b,)
            Sliding variable of eq. (58), output unit/s.
        v_eq : array_like, shape (b,)
            Equivalent control of eq. (55), output unit/s².

        Returns
        -------
        numpy.ndarray, shape (b,)
            :math:`v_s`, output unit/s²; each component has magnitude at most
            :math:`\\beta`.

        Raises
        ------
        ValidationError
            If ``s`` and ``v_eq`` are not finite vectors of the same length.
        """
        v = check.any_vector(v_eq, "v_eq")
        s_arr = check.vector(s, "s", v.shape[0])
        switch = np.sign(s_arr) if self.kappa is None else sat(s_arr / self.kappa)
        return -self.beta(v) * switch

    @staticmethod
    def _norm(v_eq: object) -> float:
        return float(np.linalg.norm(check.any_vector(v_eq, "v_eq")))
