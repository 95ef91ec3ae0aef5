"""The output tracker: linearizing feedback plus optimal sliding-mode control (Fig. 1).

One class, two configurations (Sec. V-A):

* **OPID** – ``switching=None``: v = v_eq, the optimal PID of eq. (55);
* **ORS** – with a :class:`~pfaffian.control.switching.SwitchingLaw`: v = v_eq + v_s
  (eqs 46, 62/72).

Per evaluation, from the measured state (q, η) (Assumption 8), the controller's internal
integral states (∫e, ∫∫e) and the reference sample (y_d, ẏ_d, ÿ_d), using only the nominal
model:

    e = h(q) − y_d,  ė = F η − ẏ_d,  y_e = [∫e, e, ė]
    v_eq = −[K_I K_p K_d] y_e                                   (55)
    s = ė + K_d e + K_p ∫e + K_I ∫∫e                            (58)
    v_s = −β(v_eq) sat(s/κ)                                     (72, ORS only)
    u = ÿ_d + v_eq + v_s,  μ = F⁻¹(u − w)                       (25, 32)
    B_r τ = C_r η + g_r + M_r μ   →   τ = allocator(B_r, ·)     (11, Remark 8)

The integral states evolve as d/dt ∫e = e and d/dt ∫∫e = ∫e; the simulator integrates them
with the plant. The tracker itself holds no hidden state: same inputs, same outputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from pfaffian.control.allocation import Allocator, PseudoInverseAllocator
from pfaffian.control.loads import lateral_acceleration
from pfaffian.control.sliding_manifold import OptimalSlidingManifold
from pfaffian.control.switching import SwitchingLaw
from pfaffian.errors import ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.mechanics.solver import solve


@dataclass(frozen=True)
class ControlSample:
    """Everything the tracker computed at one evaluation.

    Parameters
    ----------
    tau : numpy.ndarray
        Torques/forces τ (s), N·m or N.
    e : numpy.ndarray
        Output error e = y − y_d (b), output unit.
    e_dot : numpy.ndarray
        Output error rate ė (b), output unit/s.
    s : numpy.ndarray
        Sliding variable of eq. (58) (b), output unit/s.
    v_eq : numpy.ndarray
        Equivalent control of eq. (55) (b), output unit/s².
    v_s : numpy.ndarray
        Switching control (b), output unit/s² (zero for OPID).
    beta : float
        Switching gain of eq. (102), output unit/s² (0 for OPID).
    u : numpy.ndarray
        Linearized input u = ÿ_d + v (b), output unit/s².
    allocation_met : bool, optional
        Whether the allocator met B_r τ = b within its traction/torque bounds
        (:meth:`~pfaffian.control.allocation.Allocator.allocate_checked`).
    """

    tau: np.ndarray
    e: np.ndarray
    e_dot: np.ndarray
    s: np.ndarray
    v_eq: np.ndarray
    v_s: np.ndarray
    beta: float
    u: np.ndarray
    allocation_met: bool = True


class OutputTracker:
    """Robust optimal output tracker (OPID or ORS) on a nominal model.

    Parameters
    ----------
    model : NumericModel
        Nominal compiled model with an output (``output``, ``F``, ``w`` kernels).
    manifold : OptimalSlidingManifold
        Optimal sliding manifold (gains K_I, K_p, K_d), output dimension b = n − m.
    switching : SwitchingLaw, optional
        Switching law; ``None`` gives OPID, otherwise ORS.
    allocator : Allocator, optional
        Torque allocation for B_r τ = b (default: minimum-norm pseudo-inverse).
    initial_integral : {"integral", "double_integral"}, optional
        Which error integral starts the motion on the manifold (Remark 9), see
        :meth:`OptimalSlidingManifold.initial_integral_states`.

    Raises
    ------
    ValidationError
        If the model has no output or its sizes disagree with the manifold.
    """

    def __init__(
        self,
        model: NumericModel,
        manifold: OptimalSlidingManifold,
        switching: SwitchingLaw | None = None,
        allocator: Allocator | None = None,
        initial_integral: str = "integral",
    ) -> None:
        if not model.has_output:
            raise ValidationError("model", "has no output; reduce it with output=...")
        if manifold.b != model.n_eta:
            raise ValidationError(
                "manifold",
                f"has output dimension {manifold.b}, the model {model.n_eta} quasi-velocities",
                "b = n − m (Assumption 4)",
            )
        self.model = model
        #: Whether ι_Q is implicit: each evaluation checks that q_d can be solved at q.
        self._implicit = bool(getattr(model, "dependent_coordinate_names", ()))
        self.manifold = manifold
        self.switching = switching
        self.allocator = allocator or PseudoInverseAllocator()
        if initial_integral not in ("integral", "double_integral"):
            raise ValidationError(
                "initial_integral", f"is {initial_integral!r}", '"integral" or "double_integral"'
            )
        self.initial_integral: Literal["integral", "double_integral"] = (
            "integral" if initial_integral == "integral" else "double_integral"
        )

    @property
    def kind(self) -> str:
        """``"ORS"`` with a switching law, ``"OPID"`` without."""
        return "OPID" if self.switching is None else "ORS"

    @property
    def b(self) -> int:
        """Output dimension."""
        return self.manifold.b

    def initial_integral_states(
        self, q: np.ndarray, eta: np.ndarray, y_d: np.ndarray, y_dot_d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Integral states that start the motion on the sliding manifold (Remark 9).

        Parameters
        ----------
        q : numpy.ndarray
            Initial restricted coordinates.
        eta : numpy.ndarray
            Initial quasi-velocities.
        y_d : numpy.ndarray
            Desired output at t = 0.
        y_dot_d : numpy.ndarray
            Desired output velocity at t = 0.

        Returns
        -------
        tuple of numpy.ndarray
            (∫e(0), ∫∫e(0)) with s(0) = 0.
        """
        m = self.model
        e0 = m.output(q) - y_d
        e_dot0 = m.F(q) @ eta - y_dot_d
        return self.manifold.initial_integral_states(e0, e_dot0, self.initial_integral)

    def evaluate(
        self,
        q: np.ndarray,
        eta: np.ndarray,
        int_e: np.ndarray,
        int2_e: np.ndarray,
        y_d: np.ndarray,
        y_dot_d: np.ndarray,
        y_ddot_d: np.ndarray,
    ) -> ControlSample:
        """The control action at one state (see the module docstring).

        Parameters
        ----------
        q : numpy.ndarray
            Measured restricted coordinates.
        eta : numpy.ndarray
            Measured quasi-velocities.
        int_e : numpy.ndarray
            ∫e, output unit·s.
        int2_e : numpy.ndarray
            ∫∫e, output unit·s².
        y_d : numpy.ndarray
            Desired output.
        y_dot_d : numpy.ndarray
            Desired output velocity.
        y_ddot_d : numpy.ndarray
            Desired output acceleration.

        Returns
        -------
        ControlSample
            Torques and the intermediate signals.

        Raises
        ------
        SingularityError
            If the decoupling matrix F is singular at q (Assumption 5 violated) under the
            rule of :mod:`pfaffian.mechanics.solver`, the compiled loop's rule.
        ConvergenceError
            If the dependent coordinates of an implicit ι_Q cannot be solved at q (the
            kernels would return NaN; the compiled loop stops there too).
        """
        m, manifold = self.model, self.manifold
        if self._implicit:
            m.dependent_coordinates(q)  # raises where Newton's method fails
        F = m.F(q)
        e = m.output(q) - y_d
        e_dot = F @ eta - y_dot_d
        v_eq = manifold.equivalent_control(np.concatenate([int_e, e, e_dot]))
        s = manifold.sliding_variable(e, e_dot, int_e, int2_e)
        if self.switching is None:
            v_s, beta = np.zeros(self.b), 0.0
        else:
            v_s, beta = self.switching.control(s, v_eq), self.switching.beta(v_eq)
        u = y_ddot_d + v_eq + v_s
        mu = solve(F, u - m.w(q, eta), "decoupling matrix F", f"at q = {q.tolist()}")
        generalized_force = m.bias(q, eta) + m.M_r(q) @ mu
        a_n = lateral_acceleration(*y_dot_d[:2], *y_ddot_d[:2]) if self.b == 2 else 0.0
        tau, met = self.allocator.allocate_checked(m.B_r(q), generalized_force, a_n)
        return ControlSample(tau, e, e_dot, s, v_eq, v_s, beta, u, met)
