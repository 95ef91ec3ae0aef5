"""The slip plant: wheels that slip, contact forces from a tyre law (``[contact] model = "slip"``).

The plant integrates the slip reduction of a vehicle (:mod:`pfaffian.mechanics.contact`:
the same :class:`~pfaffian.mechanics.system.ConstrainedSystem` without its contact rows, every
wheel spin an independent state) with the contact forces of :mod:`pfaffian.sim.tyre`
entering as generalized forces Wᵀf (eq. S1):

    (M_s + ΔM_s) η̇_s = B_s τ − (C_s + ΔC_s) η_s − g_s − Δg_s + ϖ_s + W(q_s)ᵀ f(s, N),
    s = W(q_s) η_s,  q̇_s = N_s η_s,

with the true plant's uncertain terms (eq. 35) reduced on the slip reduction.

Integration (eq. S2), one step of length dt with τ held. The tyre force is written with its
secant stiffness, f = −K(s) s with K = g(S) diag(C_x, C_y)/v_r ≥ 0 per wheel
(:func:`pfaffian.sim.tyre.dugoff`), and taken implicitly in the slip velocity with K frozen
(a Picard-linearized implicit Euler step); everything else is explicit:

    q_{k+1} = q_k + dt N(q_k) η_k,
    (M + dt Wᵀ K W) Δη = dt (B τ − bias − Wᵀ K W η_k),  η_{k+1} = η_k + Δη,

with M, bias, B at (q_k, η_k), and W, v_r at (q_{k+1}, η_k). The matrix is symmetric
positive definite for any K ≥ 0 and the step's contact power −s_{k+1}ᵀ K s_{k+1} is never
positive, so the step is stable for any stiffness: a stiff contact (K → ∞) projects the
velocity onto the no-slip directions at the new configuration, W(q_{k+1}) η_{k+1} → 0,
and as stiffness and μ grow the step tends to the constrained plant's explicit Euler step.
In the linear range (g = 1) the secant is the tangent and the step is the linearly
implicit (Rosenbrock) Euler step; saturated (g < 1), the secant keeps the force through
zero at zero slip, which a tangent linearized far out on the curve would not.

The step solves :data:`PASSES` = 3 times. The first pass takes K at s = W(q_{k+1}) η_k and
the static loads. Load transfer (eq. T5) needs the body's acceleration, which the forces
cause: each further pass takes the body-frame acceleration of the centre of mass as the sum
of the previous pass's contact forces over the total mass, and K at the loads that
acceleration transfers and at the previous pass's end slip W η_{k+1} (Picard iterations).
The plant holds no hidden state.

What the controller sees (:meth:`SlipPlant.measure`) is the rolling model's state nearest to
the slip plant's, as for an external engine: q minimises ‖W_q (ι_Q(q) − q̂)‖ and η minimises
‖W_q (J N η − q̂̇)‖ with the wheel spins weighted by 10⁻³, so the pose decides and the
wheel-rate quasi-velocity is the rate the wheel would have rolling with the body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pfaffian.control.loads import transferred_centre
from pfaffian.errors import ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.mechanics.solver import solve
from pfaffian.sim.rolling_map import RollingMap
from pfaffian.sim.tyre import (
    LATERAL_STIFFNESS,
    LONGITUDINAL_STIFFNESS,
    SPEED_FLOOR_MPS,
    dugoff,
    plane_loads,
    reference_speed,
)

if TYPE_CHECKING:  # symbolic (sympy): a warm run never imports it
    from pfaffian.mechanics.contact import ContactDescription

#: Linearizations per step (eq. S2): static loads at the start slip, then Newton passes.
PASSES = 3
#: Weight of the wheel spin angles and rates in the measurement (per rad, against m and rad).
SPIN_WEIGHT = 1e-3
#: Step of the forward differences of ι_Q in the measurement.
DIFFERENCE_STEP = 1e-7


@dataclass(frozen=True)
class TyreParameters:
    """The numbers of the contact law.

    Parameters
    ----------
    friction_coefficient : float
        μ (> 0).
    gravity_mps2 : float
        g, m/s².
    stiffness_scale : float
        k, multiplies both slip stiffnesses (> 0).
    longitudinal_stiffness : float
        c_x, per N of static load per unit slip ratio.
    lateral_stiffness : float
        c_y, per N of static load per rad.
    speed_floor_mps : float
        v_ε of eq. (T1), m/s.
    """

    friction_coefficient: float = 1.0
    gravity_mps2: float = 9.80665
    stiffness_scale: float = 1.0
    longitudinal_stiffness: float = LONGITUDINAL_STIFFNESS
    lateral_stiffness: float = LATERAL_STIFFNESS
    speed_floor_mps: float = SPEED_FLOOR_MPS

    def __post_init__(self) -> None:
        for name in (
            "friction_coefficient", "gravity_mps2", "stiffness_scale",
            "longitudinal_stiffness", "lateral_stiffness", "speed_floor_mps",
        ):  # fmt: skip
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValidationError(f"contact.{name}", f"is {value!r}", "a number > 0")


@dataclass(frozen=True)
class ContactSample:
    """The contact at one state (per wheel, in the wheel's order).

    Parameters
    ----------
    force : numpy.ndarray
        (n_w, 2) forces (longitudinal, lateral) on the vehicle, N.
    load : numpy.ndarray
        Normal loads N, N.
    slip_ratio : numpy.ndarray
        κ = −s_x / v_r (eq. T2).
    slip_angle : numpy.ndarray
        α = atan(s_y / v_r), rad (0 for a wheel without lateral friction).
    utilisation : numpy.ndarray
        |F| / (μ N) (0 for a lifted wheel).
    dissipation : float
        −Σ F·s ≥ 0, W.
    """

    force: np.ndarray
    load: np.ndarray
    slip_ratio: np.ndarray
    slip_angle: np.ndarray
    utilisation: np.ndarray
    dissipation: float


class SlipPlant:
    """The slip plant of a vehicle (module docstring).

    Parameters
    ----------
    model : NumericModel
        The slip reduction compiled with the contact extension (and an uncertainty for a
        true plant).
    rolling : NumericModel
        The vehicle's rolling reduction (the controller's model; for :meth:`measure` and
        :meth:`initial_state`).
    contact : ContactDescription
        Wheels, load geometry.
    tyre : TyreParameters
        μ, g, stiffnesses.
    theta : numpy.ndarray, optional
        Uncertainty parameters of ``model`` (default: its defaults).
    """

    def __init__(
        self,
        model: NumericModel,
        rolling: NumericModel,
        contact: ContactDescription,
        tyre: TyreParameters,
        theta: np.ndarray | None = None,
    ) -> None:
        self.model = model
        self.rolling = rolling
        self.contact = contact
        self.tyre = tyre
        if model.has_uncertainty:
            self.theta = model.uncertainty_defaults if theta is None else np.asarray(theta, float)
        else:
            self.theta = np.zeros(0)
        full = model.full_coordinate_names
        if full != rolling.full_coordinate_names:
            raise ValidationError("contact", "the slip and rolling models differ", "one vehicle")
        self.n_wheels = len(contact.wheels)
        self.positions = np.array([w.position for w in contact.wheels], dtype=float)
        self.lateral = np.array(contact.has_lateral)
        weight = contact.mass * tyre.gravity_mps2
        self.weight = weight
        self.static_loads = plane_loads(self.positions, weight, contact.centre[:2])
        k = tyre.stiffness_scale
        self.C_x = k * tyre.longitudinal_stiffness * self.static_loads
        self.C_y = k * tyre.lateral_stiffness * self.static_loads * self.lateral
        self._slip_index = np.array([full.index(n) for n in model.coordinate_names])
        spins = {w.spin.name for w in contact.wheels}
        self._weights = np.array([SPIN_WEIGHT if n in spins else 1.0 for n in full])
        self._unit_eta = np.eye(rolling.n_eta)
        self._map = RollingMap(rolling, self._weights, DIFFERENCE_STEP, iterations=1)
        velocities = [f"{n}_dot" for n in model.coordinate_names]
        if model.quasi_velocity_names != velocities:
            raise ValidationError(
                "contact", "the slip reduction's η are not its coordinates' rates", "N = I"
            )

    # ------------------------------------------------------------------ states
    @property
    def weights(self) -> np.ndarray:
        """Weight of each full coordinate in :meth:`measure` (wheel spins :data:`SPIN_WEIGHT`)."""
        return self._weights

    @property
    def n(self) -> int:
        """Number of slip coordinates."""
        return self.model.n

    @property
    def n_eta(self) -> int:
        """Number of slip quasi-velocities."""
        return self.model.n_eta

    def initial_state(self, q: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The slip state of a rolling state (on the constraints: no slip).

        Parameters
        ----------
        q : numpy.ndarray
            Rolling restricted coordinates.
        eta : numpy.ndarray
            Rolling quasi-velocities.

        Returns
        -------
        tuple of numpy.ndarray
            (q_s, η_s).
        """
        q_full = self.rolling.full_coordinates(q)
        q_dot = self.rolling.full_velocities(q, eta)
        return q_full[self._slip_index], q_dot[self._slip_index]

    def full_state(self, q_s: np.ndarray, eta_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q̂, q̂̇) of a slip state.

        Parameters
        ----------
        q_s, eta_s : numpy.ndarray
            Slip state.

        Returns
        -------
        tuple of numpy.ndarray
            Full coordinates and velocities.
        """
        return self.model.full_coordinates(q_s), self.model.full_velocities(q_s, eta_s)

    def measure(self, q_s: np.ndarray, eta_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The rolling state the controller sees (module docstring).

        Parameters
        ----------
        q_s, eta_s : numpy.ndarray
            Slip state.

        Returns
        -------
        tuple of numpy.ndarray
            (q, η) of the rolling model.
        """
        q_full, q_dot = self.full_state(q_s, eta_s)
        if not self._map.update(q_full, q_dot):  # a non-finite slip state: the run diverged
            return np.full(self.rolling.n, math.nan), np.full(self.rolling.n_eta, math.nan)
        return self._map.q.copy(), self._map.eta.copy()

    def rolling_columns(self, q: np.ndarray, q_s: np.ndarray) -> np.ndarray:
        """η_s per unit of each rolling quasi-velocity at a rolling q (for the monitors).

        Parameters
        ----------
        q : numpy.ndarray
            Rolling coordinates.
        q_s : numpy.ndarray
            Slip coordinates (unused: η_s are the rates of q_s, N_s = I).

        Returns
        -------
        numpy.ndarray
            Shape (n_eta_s, b).
        """
        q_dot = np.array([self.rolling.full_velocities(q, e) for e in self._unit_eta]).T
        result: np.ndarray = q_dot[self._slip_index]
        return result

    # ------------------------------------------------------------------ dynamics
    def mass_and_bias(
        self, t: float, q_s: np.ndarray, eta_s: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """True mass matrix and bias of the slip reduction (eq. S1 without contact).

        Parameters
        ----------
        t : float
            Time, s.
        q_s, eta_s : numpy.ndarray
            Slip state.

        Returns
        -------
        tuple of numpy.ndarray
            (M_s + ΔM_s, (C_s + ΔC_s)η_s + g_s + Δg_s − ϖ_s).
        """
        m = self.model
        mass, bias = m.M_r(q_s), m.bias(q_s, eta_s)
        if m.has_uncertainty:
            mass = mass + m.delta_M_r(q_s, t, self.theta)
            bias = bias + m.delta_bias(q_s, eta_s, t, self.theta)
        return mass, bias

    def _kinematics(
        self, q_s: np.ndarray, eta_s: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """W, the slip velocities s = W η (2 n_w) and the reference speeds v_r (eq. T1)."""
        m, nw = self.model, self.n_wheels
        W = m.contact_jacobian(q_s)
        slip = W @ eta_s
        rolling = m.rolling_rows(q_s) @ eta_s
        forward = slip[:nw] + rolling
        floor = self.tyre.speed_floor_mps
        v_r = reference_speed(forward, rolling, floor)
        return W, slip, v_r

    def _secant(self, slip: np.ndarray, v_r: np.ndarray, loads: np.ndarray) -> np.ndarray:
        """Secant stiffnesses K (2 n_w: K_x of every wheel, then K_y) with f = −K s, N·s/m."""
        mu, nw = self.tyre.friction_coefficient, self.n_wheels
        _, _, g = dugoff(slip[:nw], slip[nw:], v_r, self.C_x, self.C_y, mu * loads)
        return np.concatenate([g * self.C_x / v_r, g * self.C_y / v_r])

    def sample(
        self, f: np.ndarray, slip: np.ndarray, v_r: np.ndarray, loads: np.ndarray
    ) -> ContactSample:
        """The contact sample of stacked forces, slips, reference speeds and loads.

        Parameters
        ----------
        f : numpy.ndarray
            Stacked forces (F_x of every wheel, then F_y), N.
        slip : numpy.ndarray
            Stacked slip velocities, m/s.
        v_r : numpy.ndarray
            Reference speeds, m/s.
        loads : numpy.ndarray
            Normal loads, N.

        Returns
        -------
        ContactSample
            Per-wheel forces, slips, utilisation and the dissipation −fᵀs.
        """
        nw = self.n_wheels
        force = np.stack([f[:nw], f[nw:]], axis=1)
        capacity = self.tyre.friction_coefficient * loads
        magnitude = np.hypot(force[:, 0], force[:, 1])
        utilisation = np.divide(
            magnitude, capacity, out=np.zeros(nw), where=capacity > 1e-12 * self.weight
        )
        return ContactSample(
            force=force,
            load=loads,
            slip_ratio=-slip[:nw] / v_r,
            slip_angle=np.arctan(slip[nw:] / v_r) * self.lateral,
            utilisation=utilisation,
            dissipation=float(-(f @ slip)),
        )

    def contact_forces(
        self, q_s: np.ndarray, eta_s: np.ndarray
    ) -> tuple[np.ndarray, ContactSample]:
        """The continuous-time contact force at a state (loads by one fixed-point pass).

        Parameters
        ----------
        q_s, eta_s : numpy.ndarray
            Slip state.

        Returns
        -------
        tuple
            f (2 n_w: F_x of every wheel, then F_y), N, and the :class:`ContactSample`.
        """
        _, slip, v_r = self._kinematics(q_s, eta_s)
        f = -self._secant(slip, v_r, self.static_loads) * slip
        loads = self.transferred_loads(f, self.model.wheel_steer(q_s))
        f = -self._secant(slip, v_r, loads) * slip
        return f, self.sample(f, slip, v_r, loads)

    def transferred_loads(self, f: np.ndarray, steer: np.ndarray) -> np.ndarray:
        """Loads of eq. (T5) under the acceleration that the given forces cause.

        Parameters
        ----------
        f : numpy.ndarray
            Stacked wheel-frame forces (F_x of every wheel, then F_y), N.
        steer : numpy.ndarray
            Steering angle of each wheel relative to the body, rad.

        Returns
        -------
        numpy.ndarray
            N per wheel, N.
        """
        nw = self.n_wheels
        f_x, f_y = f[:nw], f[nw:]
        c, s = np.cos(steer), np.sin(steer)
        a_x = float(np.sum(f_x * c - f_y * s)) / self.contact.mass
        a_y = float(np.sum(f_x * s + f_y * c)) / self.contact.mass
        centre = transferred_centre(self.contact.centre, a_x, a_y, self.tyre.gravity_mps2)
        return plane_loads(self.positions, self.weight, centre)

    def step(
        self, t: float, q_s: np.ndarray, eta_s: np.ndarray, tau: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray, ContactSample]:
        """One step of eq. (S2) with τ held.

        Parameters
        ----------
        t : float
            Time, s.
        q_s, eta_s : numpy.ndarray
            Slip state.
        tau : numpy.ndarray
            Inputs.
        dt : float
            Step, s.

        Returns
        -------
        tuple
            (q_s, η_s) after the step and the contact sample of the step (at q_{k+1}, η_k).

        Raises
        ------
        SingularityError
            If the step's matrix is singular.
        """
        mass, bias = self.mass_and_bias(t, q_s, eta_s)
        q_next = q_s + dt * (self.model.N(q_s) @ eta_s)
        W, slip, v_r = self._kinematics(q_next, eta_s)
        drive = self.model.B_r(q_s) @ tau - bias
        steer = self.model.wheel_steer(q_next)
        loads, point = self.static_loads, slip
        for _ in range(PASSES):
            used = loads
            K = self._secant(point, v_r, used)
            matrix = mass + dt * (W.T * K) @ W
            rhs = dt * (drive - W.T @ (K * slip))
            delta = solve(matrix, rhs, "slip step matrix", f"at t = {t:.4f} s")
            point = W @ (eta_s + delta)
            applied = -K * point  # the implicit force f = −K s_{k+1} (eq. S2)
            # next pass: the loads this force transfers, K at this pass's end slip
            loads = self.transferred_loads(applied, steer)
        eta_next = eta_s + delta
        return q_next, eta_next, self.sample(applied, point, v_r, used)

    def power(self, q_s: np.ndarray, eta_s: np.ndarray, tau: np.ndarray) -> tuple[float, float]:
        """Input power and contact power at a state (the energy balance of eq. S1).

        Parameters
        ----------
        q_s, eta_s : numpy.ndarray
            Slip state.
        tau : numpy.ndarray
            Inputs.

        Returns
        -------
        tuple of float
            (τᵀ B_sᵀ η_s, fᵀ W η_s = −dissipation), W.
        """
        _, sample = self.contact_forces(q_s, eta_s)
        return float(tau @ (self.model.B_r(q_s).T @ eta_s)), -sample.dissipation
