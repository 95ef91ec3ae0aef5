"""Uncertain inertia, potential and disturbance terms (paper eqs 34–40).

An :class:`Uncertainty` adds to a :class:`~pfaffian.mechanics.system.ConstrainedSystem`

* ΔM̂(q̂, t), ΔĈ(q̂, q̂̇, t) and Δĝ(q̂, t) — either **derived** from an extra kinetic energy
  T_Δ(q̂, q̂̇, t) and potential V_Δ(q̂, t) (added masses on prescribed time-varying paths), or
  given **explicitly** (for reproducing a printed model);
* disturbance forces ϖ̂ = Σ Ĵ_di ϖ_i (eq. 34) with directions Ĵ_di(q̂) and magnitudes
  ϖ_i(q̂, q̂̇, t).

Derived terms. Write T_Δ = ½ q̂̇ᵀΔM̂ q̂̇ + aᵀq̂̇ + T₀ (the added masses move relative to the
body, so T_Δ has parts linear in and free of q̂̇). Lagrange's equations give

    d/dt ∂T_Δ/∂q̂̇ − ∂T_Δ/∂q̂ = ΔM̂ q̂̈ + ΔĈ q̂̇ + (∂a/∂t − ∂T₀/∂q̂)

with ΔĈ = Christoffel(ΔM̂) + ∂ΔM̂/∂t + (∂a/∂q̂ − (∂a/∂q̂)ᵀ), and so
Δĝ = ∂V_Δ/∂q̂ + ∂a/∂t − ∂T₀/∂q̂. For this Lagrangian case the energy function
h = T₂ − T₀ + V of the whole system obeys dh/dt = −∂L/∂t + (B̂τ + ϖ̂)·q̂̇ along motions (the
ideal, scleronomic constraints do no work), which the tests use as the invariant.

Reduced terms (eqs 38–40): ΔM_r = NᵀJᵀΔM̂JN, ΔC_r = NᵀJᵀΔM̂JṄ + NᵀJᵀΔM̂J̇N + NᵀJᵀΔĈJN,
Δg_r = NᵀJᵀΔĝ and ϖ_r = NᵀJᵀϖ̂. The uncertain plant (eq. 35) is
(M_r + ΔM_r)η̇ + (C_r + ΔC_r)η + g_r + Δg_r − ϖ_r = B_r τ.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import Kernel
from pfaffian.mechanics.system import ConstrainedSystem, as_matrix, christoffel_matrix, fingerprint

if TYPE_CHECKING:
    from pfaffian.mechanics.reduction import ReducedSystem


class Uncertainty:
    """Uncertain terms of a constrained system (eqs 34–40).

    Parameters
    ----------
    system : ConstrainedSystem
        The nominal system the terms are added to.
    time : sympy.Symbol
        The time symbol t (s) of the time laws.
    parameters : Mapping[sympy.Symbol, float], optional
        Runtime parameters of the uncertainty (masses, amplitudes, frequencies ...) with
        their default values; compiled kernels take them as a vector ``theta`` in this
        order, so sweeps change them without recompiling.
    kinetic_energy : sympy.Expr, optional
        Extra kinetic energy T_Δ(q̂, q̂̇, t) — the derived, Lagrangian form.
    potential : sympy.Expr, optional
        Extra potential V_Δ(q̂, t), J.
    mass_matrix : matrix-like, optional
        Explicit ΔM̂(q̂, t) (instead of ``kinetic_energy``).
    coriolis_matrix : matrix-like, optional
        Explicit ΔĈ(q̂, q̂̇, t); only with ``mass_matrix`` (default: Christoffel(ΔM̂) + ∂ΔM̂/∂t).
    potential_forces : matrix-like, optional
        Explicit Δĝ(q̂, t) (instead of ``potential``).
    disturbances : sequence of (matrix-like, sympy.Expr), optional
        Pairs (Ĵ_di(q̂), ϖ_i(q̂, q̂̇, t)) of direction (n̂ entries) and magnitude (N or N·m).
    name : str, optional
        Human-readable name (e.g. ``"paper"`` or ``"derived"``).
    payload_position : matrix-like, optional
        Position (x_l(t), y_l(t)) of a moving payload in the body frame (x forward, y to the
        left) relative to the vehicle's reference point, m, in t and the runtime parameters.
        Not used by the dynamics: it is compiled to a kernel ``payload_position(t, theta)``
        so that results can log where the payload was (for drawings of the vehicle).

    Raises
    ------
    ValidationError
        On conflicting or missing fields, wrong shapes or unknown symbols.
    """

    def __init__(
        self,
        system: ConstrainedSystem,
        *,
        time: sp.Symbol,
        parameters: Mapping[sp.Symbol, float] | None = None,
        kinetic_energy: sp.Expr | None = None,
        potential: sp.Expr | None = None,
        mass_matrix: object | None = None,
        coriolis_matrix: object | None = None,
        potential_forces: object | None = None,
        disturbances: Sequence[tuple[object, sp.Expr]] = (),
        name: str = "uncertainty",
        payload_position: object | None = None,
    ) -> None:
        self.system = system
        self.time = time
        self.name = name
        self.parameters = {k: float(v) for k, v in (parameters or {}).items()}
        n = system.n_coordinates
        if kinetic_energy is not None and mass_matrix is not None:
            raise ValidationError(
                "uncertainty.kinetic_energy", "give kinetic_energy or mass_matrix, not both"
            )
        if coriolis_matrix is not None and mass_matrix is None:
            raise ValidationError(
                "uncertainty.coriolis_matrix", "an explicit ΔĈ needs an explicit ΔM̂"
            )
        if potential is not None and potential_forces is not None:
            raise ValidationError(
                "uncertainty.potential", "give potential or potential_forces, not both"
            )
        self._kinetic_energy = None if kinetic_energy is None else sp.sympify(kinetic_energy)
        self._potential = sp.S.Zero if potential is None else sp.sympify(potential)
        self._mass_matrix = (
            None
            if mass_matrix is None
            else as_matrix(mass_matrix, "uncertainty.mass_matrix", (n, n))
        )
        self._coriolis_matrix = (
            None
            if coriolis_matrix is None
            else as_matrix(coriolis_matrix, "uncertainty.coriolis_matrix", (n, n))
        )
        self._potential_forces = (
            None
            if potential_forces is None
            else as_matrix(potential_forces, "uncertainty.potential_forces", (n, 1))
        )
        self.disturbances = [
            (as_matrix(d, f"uncertainty.disturbances[{k}]", (n, 1)), sp.sympify(mag))
            for k, (d, mag) in enumerate(disturbances)
        ]
        self.payload_position = (
            None
            if payload_position is None
            else as_matrix(payload_position, "uncertainty.payload_position", (2, 1))
        )
        self._check_symbols()

    def _check_symbols(self) -> None:
        system = self.system
        known = (
            set(system.coordinates)
            | set(system.velocities)
            | set(system.parameters)
            | set(self.parameters)
            | {self.time}
        )
        parts = {
            "uncertainty.kinetic_energy": self._kinetic_energy,
            "uncertainty.potential": self._potential,
            "uncertainty.mass_matrix": self._mass_matrix,
            "uncertainty.coriolis_matrix": self._coriolis_matrix,
            "uncertainty.potential_forces": self._potential_forces,
        }
        for k, (d, mag) in enumerate(self.disturbances):
            parts[f"uncertainty.disturbances[{k}]"] = sp.Matrix([*d, mag])
        if self.payload_position is not None:
            runtime = set(self.parameters) | {self.time}
            unknown = self.payload_position.free_symbols - runtime
            if unknown:
                names = ", ".join(sorted(str(s) for s in unknown))
                raise ValidationError(
                    "uncertainty.payload_position",
                    f"uses symbols other than t and the runtime parameters: {names}",
                    "an expression in t and `parameters` only",
                )
        for field, value in parts.items():
            if value is None:
                continue
            unknown = value.free_symbols - known
            if unknown:
                names = ", ".join(sorted(str(s) for s in unknown))
                raise ValidationError(
                    field, f"uses symbols without a value: {names}", "list them in `parameters`"
                )

    # ------------------------------------------------------------------ derived terms
    @property
    def is_lagrangian(self) -> bool:
        """Whether the terms come from an extra kinetic energy (energy identity available)."""
        return self._kinetic_energy is not None or self._mass_matrix is None

    @cached_property
    def _energy_parts(self) -> tuple[sp.Matrix, sp.Matrix, sp.Expr]:
        """(ΔM̂, a, T₀) of the extra kinetic energy."""
        v = self.system.velocities
        T = self._kinetic_energy if self._kinetic_energy is not None else sp.S.Zero
        zero = {s: 0 for s in v}
        M = sp.hessian(T, v)
        a = sp.Matrix([T.diff(s).xreplace(zero) for s in v])
        T0 = T.xreplace(zero)
        qd = sp.Matrix(v)
        rest = T - (qd.T * M * qd)[0, 0] / 2 - (a.T * qd)[0, 0] - T0
        if sp.expand(rest) != 0:
            raise ValidationError(
                "uncertainty.kinetic_energy", "is not a polynomial of degree 2 in the velocities"
            )
        return M, a, T0

    @cached_property
    def delta_mass_matrix(self) -> sp.Matrix:
        """ΔM̂(q̂, t)."""
        if self._mass_matrix is not None:
            return self._mass_matrix
        return self._energy_parts[0]

    @cached_property
    def delta_coriolis_matrix(self) -> sp.Matrix:
        """ΔĈ(q̂, q̂̇, t): Christoffel(ΔM̂) + ∂ΔM̂/∂t (+ gyroscopic terms of T_Δ)."""
        if self._coriolis_matrix is not None:
            return self._coriolis_matrix
        system = self.system
        M = self.delta_mass_matrix
        C = christoffel_matrix(M, system.coordinates, system.velocities) + M.diff(self.time)
        if self._kinetic_energy is not None:
            a = self._energy_parts[1]
            da = a.jacobian(sp.Matrix(system.coordinates))
            C = C + da - da.T
        return C

    @cached_property
    def delta_potential_forces(self) -> sp.Matrix:
        """Δĝ(q̂, t): ∂V_Δ/∂q̂ (+ ∂a/∂t − ∂T₀/∂q̂ of T_Δ), or the explicit vector."""
        if self._potential_forces is not None:
            return self._potential_forces
        coords = self.system.coordinates
        g = sp.Matrix([self._potential.diff(q) for q in coords])
        if self._kinetic_energy is not None:
            _, a, T0 = self._energy_parts
            g = g + a.diff(self.time) - sp.Matrix([T0.diff(q) for q in coords])
        return g

    @cached_property
    def disturbance_force(self) -> sp.Matrix:
        """ϖ̂ = Σ Ĵ_di ϖ_i (eq. 34), generalized force over q̂."""
        total = sp.zeros(self.system.n_coordinates, 1)
        for direction, magnitude in self.disturbances:
            total += direction * magnitude
        return total

    @cached_property
    def energy_function(self) -> sp.Expr:
        """h_Δ = T₂ − T₀ + V_Δ, the uncertainty's share of the energy function (J).

        Raises
        ------
        ValidationError
            For explicitly given (non-Lagrangian) terms.
        """
        if not self.is_lagrangian:
            raise ValidationError(
                "uncertainty", "explicitly given terms have no energy function (not Lagrangian)"
            )
        M, _, T0 = self._energy_parts
        v = sp.Matrix(self.system.velocities)
        return (v.T * M * v)[0, 0] / 2 - T0 + self._potential

    @cached_property
    def explicit_time_power(self) -> sp.Expr:
        """−∂L_Δ/∂t, the power that the prescribed time laws feed in (W)."""
        if not self.is_lagrangian:
            raise ValidationError(
                "uncertainty", "explicitly given terms have no Lagrangian time derivative"
            )
        T = self._kinetic_energy if self._kinetic_energy is not None else sp.S.Zero
        return -(T - self._potential).diff(self.time)

    @property
    def metadata(self) -> dict[str, object]:
        """What a compiled model records of the uncertainty (JSON-compatible)."""
        return {
            "uncertainty": self.name,
            "uncertainty_parameters": [str(p) for p in self.parameters],
            "uncertainty_defaults": list(self.parameters.values()),
            "lagrangian_uncertainty": self.is_lagrangian,
        }

    @cached_property
    def fingerprint(self) -> str:
        """Hash of the description (part of the compiled model's cache key)."""
        return fingerprint(
            self.system.fingerprint,
            self.time,
            sorted((str(k), v) for k, v in self.parameters.items()),
            self._kinetic_energy,
            self._potential,
            self._mass_matrix,
            self._coriolis_matrix,
            self._potential_forces,
            [(d, m) for d, m in self.disturbances],
            self.name,
            self.payload_position,
        )


@dataclass
class ReducedUncertainty:
    """Reduced uncertain terms (eqs 38–40) over (q, η, t).

    Parameters
    ----------
    delta_M_r : sympy.Matrix
        ΔM_r(q, t).
    delta_C_r : sympy.Matrix
        ΔC_r(q, η, t).
    delta_g_r : sympy.Matrix
        Δg_r(q, t).
    varpi_r : sympy.Matrix
        ϖ_r(q, η, t), the reduced disturbance force.
    """

    delta_M_r: sp.Matrix
    delta_C_r: sp.Matrix
    delta_g_r: sp.Matrix
    varpi_r: sp.Matrix

    def delta_bias(self, eta: Sequence[sp.Symbol]) -> sp.Matrix:
        """ΔC_r η + Δg_r − ϖ_r: what the uncertainty adds to the bias of eq. (35).

        Parameters
        ----------
        eta : sequence of sympy.Symbol
            Quasi-velocity symbols.

        Returns
        -------
        sympy.Matrix
            Column vector.
        """
        return self.delta_C_r * sp.Matrix(eta) + self.delta_g_r - self.varpi_r


def reduce_uncertainty(reduced: ReducedSystem, uncertainty: Uncertainty) -> ReducedUncertainty:
    """Project the uncertain terms onto the reduced state space (eqs 38–40).

    Parameters
    ----------
    reduced : ReducedSystem
        The nominal reduction (provides ι_Q, J, N and the time derivative along q̇ = N η).
    uncertainty : Uncertainty
        Terms over q̂.

    Returns
    -------
    ReducedUncertainty
        ΔM_r, ΔC_r, Δg_r, ϖ_r.

    Raises
    ------
    ValidationError
        If the uncertainty was built for another system.
    """
    system = uncertainty.system
    if system is not reduced.system:
        raise ValidationError("uncertainty", "was built for a different system than the reduction")
    J, N = reduced.J, reduced.N
    to_velocities = dict(zip(system.velocities, reduced.full_velocities, strict=True))
    on_Q, derivative = reduced.on_Q, reduced.time_derivative
    dM = on_Q(uncertainty.delta_mass_matrix)
    dC = on_Q(uncertainty.delta_coriolis_matrix).xreplace(to_velocities)
    dg = on_Q(uncertainty.delta_potential_forces)
    force = on_Q(uncertainty.disturbance_force).xreplace(to_velocities)
    NT_JT = N.T * J.T
    return ReducedUncertainty(
        delta_M_r=NT_JT * dM * J * N,
        delta_C_r=NT_JT * dM * J * derivative(N)
        + NT_JT * dM * derivative(J) * N
        + NT_JT * dC * J * N,
        delta_g_r=NT_JT * dg,
        varpi_r=NT_JT * force,
    )


def uncertain_kernels(
    reduced: ReducedSystem, uncertainty: Uncertainty, terms: ReducedUncertainty
) -> list[Kernel]:
    """The uncertain kernels of a compiled model, for reduced terms.

    ``delta_M_r(q, t, theta)`` and ``delta_bias(q, eta, t, theta)`` and, for a Lagrangian
    uncertainty, ``total_energy(q, eta, t, theta)`` (J; the energy function of the nominal
    system plus h_Δ) and ``external_power(q, eta, t, theta)`` (W; −∂L_Δ/∂t plus the power
    of the disturbance forces), so that d/dt total_energy = τᵀB_rᵀη + external_power along
    motions of the uncertain plant.

    Parameters
    ----------
    reduced : ReducedSystem
        The nominal reduction.
    uncertainty : Uncertainty
        The uncertain terms over q̂.
    terms : ReducedUncertainty
        Their reduction, from :func:`reduce_uncertainty`.

    Returns
    -------
    list of Kernel
        The kernel descriptions: ``delta_M_r``, ``delta_bias``, ``payload_position`` if the
        uncertainty has one and, if Lagrangian, ``total_energy`` and ``external_power``.

    Raises
    ------
    ValidationError
        For a Lagrangian uncertainty on a system given without its potential V.
    """
    q = reduced.coordinate_arguments()
    eta_symbols = reduced.quasi_velocities
    eta = ("eta", eta_symbols)
    t = ("t", uncertainty.time)
    theta = ("theta", tuple(uncertainty.parameters))
    kernels = [
        Kernel("delta_M_r", (*q, t, theta), terms.delta_M_r),
        Kernel("delta_bias", (*q, eta, t, theta), terms.delta_bias(eta_symbols)),
    ]
    if uncertainty.payload_position is not None:
        kernels.append(Kernel("payload_position", (t, theta), uncertainty.payload_position))
    if uncertainty.is_lagrangian:
        system = uncertainty.system
        to_velocities = dict(zip(system.velocities, reduced.full_velocities, strict=True))
        on_Q = reduced.on_Q
        h = on_Q(sp.Matrix([uncertainty.energy_function])).xreplace(to_velocities)
        if system.potential is None:
            raise ValidationError(
                "potential_forces",
                "the energy identity needs the nominal potential V, not only ĝ",
                "give `potential=` to ConstrainedSystem",
            )
        nominal_V = on_Q(sp.Matrix([system.potential]))
        power = on_Q(
            sp.Matrix(
                [
                    uncertainty.explicit_time_power
                    + (uncertainty.disturbance_force.T * sp.Matrix(system.velocities))[0, 0]
                ]
            )
        ).xreplace(to_velocities)
        total = sp.Matrix([reduced.kinetic_energy]) + nominal_V + h
        kernels += [
            Kernel("total_energy", (*q, eta, t, theta), total, scalar=True),
            Kernel("external_power", (*q, eta, t, theta), power, scalar=True),
        ]
    return kernels
