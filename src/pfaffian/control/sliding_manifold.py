"""Optimal sliding manifold: finite-horizon LQR with split boundary values (eqs. 47–58).

The nominal output-error dynamics with integral action is a chain of three integrators per
output channel, eq. (47),

.. math::  \\dot y_e = A_c^3 y_e + B_c^3 v_{eq}, \\qquad y_e = [\\textstyle\\int e,\\ e,\\ \\dot e],

and the cost is eq. (48), :math:`\\Pi = \\tfrac12\\int_0^{t_f} (v^T K_v v + e^T K_e e)\\,dt`,
with the split boundary values :math:`y_e(0)` given and :math:`y_e(t_f) = 0`. Pontryagin's
conditions (50)–(51) give the state/co-state system (52) with matrix :math:`A_L`, whose
transition matrix over the horizon, :math:`B_{Lf} = \\exp(A_L t_f)`, yields the gains of
eq. (56). The gains define the closed loop (57) and the sliding variable (58).

Everything here is pure numpy (the TPBVP cross-check: scipy) and works for any output
dimension ``b``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np

import pfaffian.checks as check
from pfaffian.control import _validation as bounds
from pfaffian.control.expm import expm
from pfaffian.errors import PfaffianError, ValidationError

__all__ = [
    "BLF12_COND_WARN",
    "MAX_SWEEP_STEPS",
    "TPBVP_MAX_NODES",
    "TPBVP_TOL",
    "IllConditionedWarning",
    "OptimalSlidingManifold",
    "TPBVPSolution",
    "chain_of_integrators",
    "solve_tpbvp",
]

#: Condition number of :math:`B_{Lf12}` above which :class:`IllConditionedWarning` is issued
#: when :math:`B_{Lf}` or its blocks are read: eq. (56) evaluated literally would keep only
#: about ``16 - log10(cond)`` significant digits, i.e. fewer than 8.
BLF12_COND_WARN = 1e8

#: Upper limit on the number of sub-intervals of the Riccati sweep that computes the gains
#: (about one per unit of ``tf * max|Re eig(A_L)|``; 1e5 steps take about one second).
MAX_SWEEP_STEPS = 100_000

#: Relative accuracy requested from :func:`scipy.integrate.solve_bvp` in :func:`solve_tpbvp`.
TPBVP_TOL = 1e-8

#: Default mesh-size limit of :func:`solve_tpbvp` (the paper's case needs under 1000 nodes).
TPBVP_MAX_NODES = 50_000

_TPBVP_INITIAL_NODES = 101


class IllConditionedWarning(UserWarning):
    """The transition-matrix block :math:`B_{Lf12}` of eq. (54) is ill-conditioned.

    Issued when :attr:`OptimalSlidingManifold.B_Lf` (or a block of it, or
    :attr:`OptimalSlidingManifold.det_BLf12`) is read while ``cond(B_Lf12)`` exceeds
    :data:`BLF12_COND_WARN`. The gains are not affected: they are computed by a sweep over
    sub-intervals of ``[0, tf]`` that never forms the ill-conditioned full-horizon matrix.
    """


def chain_of_integrators(b: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the matrices of the nominal error dynamics, eq. (47).

    :math:`\\dot y_e = A_c^3 y_e + B_c^3 v` with :math:`y_e = [\\int e,\\ e,\\ \\dot e]`: three
    integrators per output channel.

    Parameters
    ----------
    b : int
        Output dimension.

    Returns
    -------
    A : numpy.ndarray, shape (3b, 3b)
        :math:`A_c^3`, block superdiagonal identities.
    B : numpy.ndarray, shape (3b, b)
        :math:`B_c^3 = [0;\\ 0;\\ I]`.
    """
    identity = np.eye(b)
    zero = np.zeros((b, b))
    A = np.block([[zero, identity, zero], [zero, zero, identity], [zero, zero, zero]])
    B = np.vstack([zero, zero, identity])
    return A, B


def _validated_design(Kv: object, Ke: object, tf: object) -> tuple[np.ndarray, np.ndarray, float]:
    """Validate the weights and horizon shared by the class and :func:`solve_tpbvp`."""
    Kv_arr = check.spd_matrix(Kv, "Kv")
    Ke_arr = check.spd_matrix(Ke, "Ke", size=Kv_arr.shape[0])
    tf_val = check.real_scalar(tf, "tf", lower=0.0, allowed="0 < tf < inf (s)")
    return Kv_arr, Ke_arr, tf_val


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


class OptimalSlidingManifold:
    """Optimal sliding manifold from a finite-horizon LQR with split boundary values.

    Solves Problem 2 of the paper (eqs. 47–56) for an output of dimension ``b`` and exposes
    the resulting PID-type gains, the closed loop of eq. (57) and the sliding variable of
    eq. (58).

    Parameters
    ----------
    Kv : array_like, shape (b, b)
        Control weight :math:`K_v` of eq. (48); symmetric positive definite (the paper uses
        a diagonal matrix, any SPD matrix is accepted). Units: inverse square of the
        output acceleration unit, e.g. (m/s²)⁻², times the cost unit.
    Ke : array_like, shape (b, b)
        Error weight :math:`K_e` of eq. (48); symmetric positive definite, same size as
        ``Kv``. Units: inverse square of the output unit, e.g. m⁻², times the cost unit.
    tf : float
        Prescribed convergence time :math:`t_f` of the split boundary condition
        :math:`y_e(t_f) = 0`, s; ``0 < tf < inf``.

    Raises
    ------
    ValidationError
        If a weight is not a finite symmetric positive definite matrix of the right size,
        if ``tf`` is not finite and positive, or if the gain computation is numerically
        singular (``tf`` far too small) or would need more than :data:`MAX_SWEEP_STEPS`
        sub-intervals (``tf`` far too large).

    Notes
    -----
    **Co-state system.** With the Hamiltonian carrying the ½ of the cost (48),
    :math:`\\mathscr H = \\tfrac12(v^T K_v v + e^T K_e e) + p^T(A y_e + B v)`, the
    stationarity condition is eq. (51), :math:`v^* = -K_v^{-1} B^T p`, and eq. (50) gives
    :math:`\\dot p = -Q y_e - A^T p` with :math:`Q = \\mathrm{blkdiag}(0, K_e, 0)`, so

    .. math::  A_L = \\begin{bmatrix} A & -B K_v^{-1} B^T \\\\ -Q & -A^T \\end{bmatrix},

    whose nonzero pattern for ``b = 2`` and diagonal weights is exactly Appendix I.
    (Eq. (49) as printed lacks the ½; it would give :math:`v^* = -\\tfrac12 K_v^{-1}B^Tp`,
    contradicting eq. (51). The gains are the same either way, see ``docs/errata.md, C3``.)

    **Gains.** From :math:`y_e(t_f) = B_{Lf11} y_e(0) + B_{Lf12} p(0) = 0`,
    :math:`p(0) = -B_{Lf12}^{-1} B_{Lf11} y_e(0)`, hence eq. (56),
    :math:`[K_I\\ K_p\\ K_d] = -K_v^{-1} B^T B_{Lf12}^{-1} B_{Lf11}`. Evaluated literally,
    that formula loses about ``log10(cond(B_Lf12))`` digits, and ``cond(B_Lf12)`` grows like
    :math:`e^{2\\lambda t_f}` (λ the largest real part of the eigenvalues of :math:`A_L`):
    about 4.6e2 for the paper's settings, 1e18 for ``tf = 20`` and ``Ke = 100 Kv``, where the
    literal formula returns a wrong, non-Hurwitz gain. The gains are therefore computed from
    the same transition matrices taken over ``N`` sub-intervals of length ``h = tf / N``
    (:math:`h\\,\\max|\\mathrm{Re}\\,\\lambda(A_L)| \\le 1`): with
    :math:`\\Psi = \\exp(-A_L h)` and :math:`S(t) = P(t)^{-1}` (so that :math:`y_e = S p`),
    :math:`S(t_f) = 0` and
    :math:`S(t-h) = (\\Psi_{11} S + \\Psi_{12})(\\Psi_{21} S + \\Psi_{22})^{-1}`. For ``N = 1``
    this is eq. (56) exactly, since :math:`\\Psi = B_{Lf}^{-1}`; for any ``N`` it is equal to
    it in exact arithmetic, and the gain is :math:`K_v^{-1} B^T S(0)^{-1}`.

    **Constant gains.** The optimal feedback of the finite-horizon problem is time-varying:
    at time ``t`` it is the gain of the same problem with horizon ``tf - t``. Like the paper,
    this class freezes the gain at ``t = 0``, so the closed loop (57) is a time-invariant
    PID loop that coincides with the optimal trajectory only at the initial instant; it
    does not reach ``y_e = 0`` exactly at ``tf`` but converges asymptotically when
    :meth:`is_hurwitz` holds.

    Examples
    --------
    >>> import numpy as np
    >>> m = OptimalSlidingManifold(np.eye(2), np.eye(2), 10.0)
    >>> np.round(np.diag(m.K_I), 4), np.round(np.diag(m.K_p), 4), np.round(np.diag(m.K_d), 4)
    (array([0.139, 0.139]), array([1.1961, 1.1961]), array([1.5529, 1.5529]))
    """

    def __init__(self, Kv: object, Ke: object, tf: float) -> None:
        Kv_arr, Ke_arr, tf_val = _validated_design(Kv, Ke, tf)
        self._b = Kv_arr.shape[0]
        self._Kv = _read_only(Kv_arr)
        self._Ke = _read_only(Ke_arr)
        self._tf = tf_val
        self._A_L = _read_only(self._build_A_L())
        self._gain_matrix = _read_only(self._sweep_gains())

    # ------------------------------------------------------------------ design data
    @property
    def b(self) -> int:
        """Output dimension ``b`` (int)."""
        return int(self._b)

    @property
    def Kv(self) -> np.ndarray:
        """Control weight :math:`K_v` of eq. (48), shape (b, b), read-only."""
        return self._Kv

    @property
    def Ke(self) -> np.ndarray:
        """Error weight :math:`K_e` of eq. (48), shape (b, b), read-only."""
        return self._Ke

    @property
    def tf(self) -> float:
        """Prescribed convergence time :math:`t_f`, s (float)."""
        return self._tf

    @property
    def A_L(self) -> np.ndarray:
        """State/co-state matrix :math:`A_L` of eq. (52), Appendix I; shape (6b, 6b)."""
        return self._A_L

    def _build_A_L(self) -> np.ndarray:
        b = self._b
        A, B = chain_of_integrators(b)
        Q = np.zeros((3 * b, 3 * b))
        Q[b : 2 * b, b : 2 * b] = self._Ke
        G = B @ np.linalg.solve(self._Kv, B.T)
        return np.block([[A, -G], [-Q, -A.T]])

    # ------------------------------------------------------------- transition matrix
    @cached_property
    def _transition(self) -> tuple[np.ndarray, float]:
        with np.errstate(over="ignore", invalid="ignore"):
            B_Lf = expm(self._A_L * self._tf)
        n = 3 * self._b
        block = B_Lf[:n, n:]
        cond = float(np.linalg.cond(block)) if np.all(np.isfinite(block)) else math.inf
        return _read_only(B_Lf), cond

    def _checked_transition(self) -> np.ndarray:
        B_Lf, cond = self._transition
        if not cond <= BLF12_COND_WARN:
            warnings.warn(
                f"B_Lf12 = expm(A_L tf)[:3b, 3b:] has condition number {cond:.3g} > "
                f"{BLF12_COND_WARN:.0e} (tf = {self._tf:g} s): B_Lf, its blocks and "
                "det_BLf12 carry large relative errors, and eq. (56) evaluated literally "
                "would too; the gains of this object are computed by a sub-interval sweep "
                "and are not affected",
                IllConditionedWarning,
                stacklevel=3,
            )
        return B_Lf

    @property
    def cond_BLf12(self) -> float:
        """Condition number (2-norm) of :math:`B_{Lf12}`; ``inf`` on overflow (float)."""
        return self._transition[1]

    @property
    def B_Lf(self) -> np.ndarray:
        """Transition matrix :math:`B_{Lf} = \\exp(A_L t_f)` of eq. (53); shape (6b, 6b).

        Warns :class:`IllConditionedWarning` if ``cond_BLf12 > BLF12_COND_WARN``.
        """
        return self._checked_transition()

    def _block(self, i: int, j: int) -> np.ndarray:
        n = 3 * self._b
        return self._checked_transition()[i * n : (i + 1) * n, j * n : (j + 1) * n]

    @property
    def B_Lf11(self) -> np.ndarray:
        """Block (1, 1) of :math:`B_{Lf}` in eq. (54); shape (3b, 3b)."""
        return self._block(0, 0)

    @property
    def B_Lf12(self) -> np.ndarray:
        """Block (1, 2) of :math:`B_{Lf}` in eq. (54); shape (3b, 3b)."""
        return self._block(0, 1)

    @property
    def B_Lf21(self) -> np.ndarray:
        """Block (2, 1) of :math:`B_{Lf}` in eq. (54); shape (3b, 3b)."""
        return self._block(1, 0)

    @property
    def B_Lf22(self) -> np.ndarray:
        """Block (2, 2) of :math:`B_{Lf}` in eq. (54); shape (3b, 3b)."""
        return self._block(1, 1)

    @property
    def det_BLf12(self) -> float:
        """Determinant of :math:`B_{Lf12}` (float; Appendix I: 1.54e12 for the paper's case).

        A determinant is not a measure of conditioning; see :attr:`cond_BLf12`.
        """
        return float(np.linalg.det(self.B_Lf12))

    # ------------------------------------------------------------------------ gains
    def _sweep_gains(self) -> np.ndarray:
        b, n = self._b, 3 * self._b
        rate = float(np.max(np.abs(np.linalg.eigvals(self._A_L).real)))
        steps = max(1, math.ceil(self._tf * rate))
        if steps > MAX_SWEEP_STEPS:
            raise ValidationError(
                "tf",
                f"horizon too long for the gain sweep ({steps} sub-intervals needed)",
                f"tf * max|Re eig(A_L)| <= {MAX_SWEEP_STEPS}, i.e. tf <= "
                f"{MAX_SWEEP_STEPS / rate:.4g} s for these weights",
            )
        Psi = expm(-self._A_L * (self._tf / steps))
        Psi11, Psi12, Psi21, Psi22 = Psi[:n, :n], Psi[:n, n:], Psi[n:, :n], Psi[n:, n:]
        S = np.zeros((n, n))
        for _ in range(steps):
            S = np.linalg.solve((Psi21 @ S + Psi22).T, (Psi11 @ S + Psi12).T).T
            S = 0.5 * (S + S.T)
        # S(0) = P(0)^-1 is SPD; judge singularity after Jacobi scaling, which removes the
        # harmless spread of scales (entries ~ tf^5 next to ~ tf for small tf).
        diag = np.diag(S)
        if not (np.all(np.isfinite(S)) and np.all(diag > 0.0)):
            cond = math.inf
        else:
            scale = 1.0 / np.sqrt(diag)
            cond = float(np.linalg.cond(S * np.outer(scale, scale)))
        if not cond < bounds.SINGULAR_COND:
            raise ValidationError(
                "tf",
                f"the gain computation is numerically singular for tf = {self._tf:g} s "
                f"(scaled condition number of P(0)^-1 is {cond:.3g})",
                "a longer horizon tf, such that P(0)^-1 (entries ~ tf^5) does not underflow; "
                "for unit weights tf > 1e-60 s",
            )
        P0 = np.linalg.solve(S, np.eye(n))
        P0 = 0.5 * (P0 + P0.T)
        return np.linalg.solve(self._Kv, P0[2 * b :, :])

    @property
    def gain_matrix(self) -> np.ndarray:
        """Gain matrix :math:`[K_I\\ K_p\\ K_d]` of eq. (56), shape (b, 3b), read-only."""
        return self._gain_matrix

    @property
    def K_I(self) -> np.ndarray:
        """Integral gain :math:`K_I^*` of eq. (56), s⁻³; shape (b, b)."""
        return self._gain_matrix[:, : self._b]

    @property
    def K_p(self) -> np.ndarray:
        """Proportional gain :math:`K_p^*` of eq. (56), s⁻²; shape (b, b)."""
        return self._gain_matrix[:, self._b : 2 * self._b]

    @property
    def K_d(self) -> np.ndarray:
        """Derivative gain :math:`K_d^*` of eq. (56), s⁻¹; shape (b, b)."""
        return self._gain_matrix[:, 2 * self._b :]

    # ------------------------------------------------------------------ closed loop
    def closed_loop_matrix(self) -> np.ndarray:
        """Return the system matrix of the closed-loop error dynamics, eq. (57).

        With :math:`y_e = [\\int e,\\ e,\\ \\dot e]` and :math:`v_{eq}` of eq. (55) the
        nominal loop is :math:`\\dot y_e = A_{cl} y_e`, i.e.
        :math:`\\ddot e + K_d \\dot e + K_p e + K_I \\int e = 0`.

        Returns
        -------
        numpy.ndarray, shape (3b, 3b)
            :math:`A_{cl} = A_c^3 - B_c^3 [K_I\\ K_p\\ K_d]`, s⁻¹ (per integrator level).
        """
        A, B = chain_of_integrators(self._b)
        closed: np.ndarray = A - B @ self._gain_matrix
        return closed

    def characteristic_polynomial(self) -> np.ndarray:
        """Return the characteristic polynomial of the closed loop (57).

        It is :math:`\\det(\\lambda^3 I + K_d \\lambda^2 + K_p \\lambda + K_I)`, of degree
        ``3b``; for diagonal gains the product of the cubics
        :math:`\\lambda^3 + K_{d,ii}\\lambda^2 + K_{p,ii}\\lambda + K_{I,ii}`.

        Returns
        -------
        numpy.ndarray, shape (3b + 1,)
            Real coefficients, highest power first, leading coefficient 1.
        """
        return np.real(np.poly(self.closed_loop_matrix()))

    def is_hurwitz(self) -> bool:
        """Return whether the closed loop (57) is asymptotically stable.

        Returns
        -------
        bool
            ``True`` if every eigenvalue of :meth:`closed_loop_matrix` has a negative real
            part.
        """
        return bool(np.max(np.linalg.eigvals(self.closed_loop_matrix()).real) < 0.0)

    # --------------------------------------------------------------- control terms
    def equivalent_control(self, y_e: object) -> np.ndarray:
        """Return the equivalent control of eq. (55), :math:`v_{eq} = -[K_I\\ K_p\\ K_d] y_e`.

        Parameters
        ----------
        y_e : array_like, shape (3b,) or (..., 3b)
            Stacked error state :math:`[\\int e,\\ e,\\ \\dot e]` (output unit·s, output
            unit, output unit/s), one per row for a time series.

        Returns
        -------
        numpy.ndarray, shape (b,) or (..., b)
            :math:`v_{eq}`, output unit/s².

        Raises
        ------
        ValidationError
            If the last dimension of ``y_e`` is not ``3b`` or an entry is not finite.
        """
        y = check.trailing_vectors(y_e, "y_e", 3 * self._b)
        v_eq: np.ndarray = -(y @ self._gain_matrix.T)
        return v_eq

    def sliding_variable(
        self, e: object, e_dot: object, int_e: object, int2_e: object
    ) -> np.ndarray:
        """Return the sliding variable of eq. (58).

        :math:`s = \\dot e + K_d e + K_p \\int_0^t e + K_I \\int_0^t\\!\\int_0^\\tau e`.

        Parameters
        ----------
        e : array_like, shape (b,) or (..., b)
            Output error :math:`e = y - y_d`, output unit.
        e_dot : array_like, same shape as ``e``
            Error rate :math:`\\dot e`, output unit/s.
        int_e : array_like, same shape as ``e``
            Integral :math:`\\int e`, output unit·s (including any initial value from
            :meth:`initial_integral_states`).
        int2_e : array_like, same shape as ``e``
            Double integral :math:`\\int\\!\\int e`, output unit·s².

        Returns
        -------
        numpy.ndarray, same shape as ``e``
            :math:`s`, output unit/s.

        Raises
        ------
        ValidationError
            If an argument has the wrong last dimension or a non-finite entry.
        """
        b = self._b
        e_arr = check.trailing_vectors(e, "e", b)
        e_dot_arr = check.trailing_vectors(e_dot, "e_dot", b)
        int_arr = check.trailing_vectors(int_e, "int_e", b)
        int2_arr = check.trailing_vectors(int2_e, "int2_e", b)
        s: np.ndarray = (
            e_dot_arr + e_arr @ self.K_d.T + int_arr @ self.K_p.T + int2_arr @ self.K_I.T
        )
        return s

    def initial_integral_states(
        self,
        e0: object,
        e_dot0: object,
        which: Literal["integral", "double_integral"] = "integral",
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return initial values of the error integrals that put the system on s = 0.

        Remark 9: starting with an output error far from the manifold (58) makes the
        switching law act hard at t = 0; an initial value of one integral term makes
        :math:`s(0) = 0`.

        Parameters
        ----------
        e0 : array_like, shape (b,)
            Initial output error, output unit.
        e_dot0 : array_like, shape (b,)
            Initial error rate, output unit/s.
        which : {"integral", "double_integral"}, default "integral"
            ``"integral"`` sets :math:`\\int e(0) = -K_p^{-1}(\\dot e_0 + K_d e_0)` and
            :math:`\\int\\!\\int e(0) = 0`; ``"double_integral"`` sets
            :math:`\\int e(0) = 0` and :math:`\\int\\!\\int e(0) = -K_I^{-1}(\\dot e_0 + K_d e_0)`.

        Returns
        -------
        int_e0 : numpy.ndarray, shape (b,)
            Initial :math:`\\int e`, output unit·s.
        int2_e0 : numpy.ndarray, shape (b,)
            Initial :math:`\\int\\!\\int e`, output unit·s².

        Raises
        ------
        ValidationError
            If ``which`` is not one of the two choices or a vector is malformed.
        SingularityError
            If :math:`K_p` (resp. :math:`K_I`) is numerically singular.

        Notes
        -----
        The two choices are not equivalent. :math:`\\int e` is a state of
        :math:`y_e` and enters :math:`v_{eq}` (eq. 55): initializing it changes the
        equivalent control and the OPID trajectory (57). :math:`\\int\\!\\int e` enters only
        :math:`s`: initializing it leaves :math:`v_{eq}` and the OPID loop untouched and just
        shifts :math:`s`. In both cases the nominal loop keeps :math:`s \\equiv 0`, since
        :math:`\\dot s = v - v_{eq}` when :math:`\\Lambda = I`, :math:`\\sigma_e = 0`.

        The default is ``"integral"``: it is what Section V of the paper does ("we introduce
        an initial value for the integral of the error"), and it is also the better
        transient. The constant-gain loop (57) has a slow real pole (−0.139 s⁻¹ for the
        paper's gains); ``∫e(0) = -K_p^{-1} K_d e_0`` nearly cancels its excitation. For the
        paper's gains and ``e0 = [0, 0.5]`` m, ``|e|`` stays above 1 cm until 6.5 s with
        ``"integral"`` but until 17.8 s with ``"double_integral"`` (undershoot 2.7 cm vs
        9.3 cm). Choose ``"double_integral"`` to keep the OPID trajectory identical to the
        un-initialized optimal PID.
        """
        b = self._b
        e0_arr = check.vector(e0, "e0", b)
        e_dot0_arr = check.vector(e_dot0, "e_dot0", b)
        rhs = -(e_dot0_arr + self.K_d @ e0_arr)
        zero = np.zeros(b)
        if which == "integral":
            bounds.check_invertible(self.K_p, "proportional gain K_p")
            return np.linalg.solve(self.K_p, rhs), zero
        if which == "double_integral":
            bounds.check_invertible(self.K_I, "integral gain K_I")
            return zero, np.linalg.solve(self.K_I, rhs)
        raise ValidationError(
            "which", f"unknown choice {which!r}", '"integral" or "double_integral"'
        )


@dataclass(frozen=True)
class TPBVPSolution:
    """Solution of the two-point boundary-value problem of Problem 2 (eqs. 47–52).

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Mesh times, s, from 0 to ``tf``.
    y_e : numpy.ndarray, shape (n, 3b)
        Optimal error state :math:`y_e^* = [\\int e,\\ e,\\ \\dot e]` on the mesh.
    p : numpy.ndarray, shape (n, 3b)
        Co-state :math:`p^*` on the mesh.
    v_eq : numpy.ndarray, shape (n, b)
        Optimal control :math:`v_{eq}^* = -K_v^{-1} B^T p^*` (eq. 51) on the mesh,
        output unit/s².
    result : object
        The :func:`scipy.integrate.solve_bvp` result (``result.sol`` interpolates
        ``[y_e, p]`` at any time).
    """

    t: np.ndarray
    y_e: np.ndarray
    p: np.ndarray
    v_eq: np.ndarray
    result: object


def solve_tpbvp(
    Kv: object,
    Ke: object,
    tf: float,
    y_e0: object,
    *,
    tol: float = TPBVP_TOL,
    max_nodes: int = TPBVP_MAX_NODES,
) -> TPBVPSolution:
    """Solve Problem 2 as a boundary-value problem, independently of the transition matrix.

    Integrates the necessary conditions (47), (50), (51) written out block by block, with
    :math:`p = [p_1, p_2, p_3]` split like :math:`y_e`:
    :math:`\\tfrac{d}{dt}[\\int e,\\ e,\\ \\dot e] = [e,\\ \\dot e,\\ v]`,
    :math:`v = -K_v^{-1} p_3`, :math:`\\dot p_1 = 0`, :math:`\\dot p_2 = -K_e e - p_1`,
    :math:`\\dot p_3 = -p_2`, with :func:`scipy.integrate.solve_bvp` and the split boundary
    values :math:`y_e(0) = y_{e0}`, :math:`y_e(t_f) = 0` (co-state free at both ends). It
    shares no code with :class:`OptimalSlidingManifold`'s :math:`A_L`, matrix exponential
    or sweep, so :math:`v^*(0) = -[K_I\\ K_p\\ K_d] y_{e0}` is a cross-check of eq. (56).

    Parameters
    ----------
    Kv, Ke : array_like, shape (b, b)
        Weights of eq. (48), symmetric positive definite.
    tf : float
        Horizon :math:`t_f`, s; ``0 < tf < inf``.
    y_e0 : array_like, shape (3b,)
        Initial error state :math:`[\\int e(0),\\ e(0),\\ \\dot e(0)]`.
    tol : float, default TPBVP_TOL
        Relative collocation tolerance passed to ``solve_bvp``; ``0 < tol < 1``.
    max_nodes : int, default TPBVP_MAX_NODES
        Largest mesh ``solve_bvp`` may build; an integer ``>= 101`` (the initial mesh).

    Returns
    -------
    TPBVPSolution
        Mesh, optimal state, co-state and control.

    Raises
    ------
    ValidationError
        If an argument is malformed.
    PfaffianError
        If ``solve_bvp`` does not converge (e.g. the mesh needs more than ``max_nodes``
        nodes: very stiff weights or long horizons).
    """
    Kv_arr, Ke_arr, tf_val = _validated_design(Kv, Ke, tf)
    b = Kv_arr.shape[0]
    y0 = check.vector(y_e0, "y_e0", 3 * b)
    tol_val = check.real_scalar(tol, "tol", lower=0.0, upper=1.0, allowed="0 < tol < 1")
    least = _TPBVP_INITIAL_NODES
    nodes = check.whole(max_nodes, "max_nodes", f"an integer >= {least}", lambda v: v >= least)
    Kv_inv = np.linalg.inv(Kv_arr)

    def rhs(_t: np.ndarray, x: np.ndarray) -> np.ndarray:
        e, e_dot = x[b : 2 * b], x[2 * b : 3 * b]
        p1, p2, p3 = x[3 * b : 4 * b], x[4 * b : 5 * b], x[5 * b :]
        v = -Kv_inv @ p3
        return np.vstack([e, e_dot, v, np.zeros_like(p1), -Ke_arr @ e - p1, -p2])

    def boundary(x0: np.ndarray, xf: np.ndarray) -> np.ndarray:
        return np.concatenate([x0[: 3 * b] - y0, xf[: 3 * b]])

    t_mesh = np.linspace(0.0, tf_val, _TPBVP_INITIAL_NODES)
    guess = np.zeros((6 * b, t_mesh.size))
    guess[: 3 * b] = np.outer(y0, 1.0 - t_mesh / tf_val)
    from scipy.integrate import solve_bvp  # the numerical cross-check only: not at start-up

    result = solve_bvp(rhs, boundary, t_mesh, guess, tol=tol_val, max_nodes=nodes)
    if result.status != 0:
        raise PfaffianError(f"solve_bvp did not converge: {result.message}")
    x = result.y
    return TPBVPSolution(
        t=result.x,
        y_e=x[: 3 * b].T,
        p=x[3 * b :].T,
        v_eq=(-Kv_inv @ x[5 * b :]).T,
        result=result,
    )
