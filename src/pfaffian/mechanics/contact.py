"""Wheel–ground contact as forces: the slip plant derived from a constrained system.

A wheeled :class:`~pfaffian.mechanics.system.ConstrainedSystem` states rolling without slip
as Pfaffian rows Â q̂̇ = 0 (eq. 1). A :class:`ContactDescription` says which rows those are
and, per wheel, which velocities of its contact point they make zero:

* the longitudinal slip velocity s_x = v·ĥ − R ψ̇ (velocity of the contact point along the
  wheel's heading ĥ minus the rolling speed R ψ̇), linear in q̂̇, m/s;
* the lateral slip velocity s_y = v·n̂ (across the heading), m/s, or none for a wheel that
  the model lets skid sideways without friction (the rover's rear wheels).

The *slip system* is the same description with the contact rows removed
(:func:`slip_system`); the remaining rows (a steering linkage) stay constraints and are
reduced by the usual machinery (:func:`slip_reduction`: holonomic restriction ι_Q, and the
identity null basis when nothing nonholonomic remains, so every wheel spin becomes an
independent state). The contact acts through generalized forces: with the slip Jacobian
W(q) = Ŝ(ι_Q(q)) J(q) N(q) of the stacked slip rows Ŝ (one s_x and one s_y per wheel, a zero
row for a wheel without lateral friction), s = W η and the reduced contact force is
Wᵀ f, so that the contact power is fᵀ s (negative for a dissipative tyre law).

:func:`contact_extension` compiles W, the rolling speeds R ψ̇ (n_w rows in η) and each
wheel's steering angle relative to the body with a model.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import JointKernel, Kernel
from pfaffian.mechanics.numeric import KernelExtension
from pfaffian.mechanics.reduction import ReducedSystem, reduce_system
from pfaffian.mechanics.system import ConstrainedSystem, fingerprint

if TYPE_CHECKING:
    from pfaffian.mechanics.uncertainty import ReducedUncertainty, Uncertainty


@dataclass(frozen=True)
class ContactWheel:
    """One wheel's contact with the ground.

    Parameters
    ----------
    name : str
        Name (the multibody description's wheel name).
    spin : sympy.Symbol
        Full coordinate of its spin angle ψ, rad.
    steer : sympy.Symbol or None
        Full coordinate of its steering angle relative to the body, rad (``None``: fixed).
    longitudinal : sympy.Expr
        s_x = v·ĥ − R ψ̇, linear in the full velocities, m/s.
    lateral : sympy.Expr or None
        s_y = v·n̂, m/s, or ``None`` for a wheel that skids sideways without friction.
    radius : float
        Rolling radius R, m.
    position : tuple of float
        (forward, left) position of the contact point in the body frame, m.
    """

    name: str
    spin: sp.Symbol
    steer: sp.Symbol | None
    longitudinal: sp.Expr
    lateral: sp.Expr | None
    radius: float
    position: tuple[float, float]


@dataclass(frozen=True)
class ContactDescription:
    """Which Pfaffian rows are rolling contact, the wheels, and the load geometry.

    Parameters
    ----------
    wheels : tuple of ContactWheel
        The wheels.
    rows : tuple of int
        Indices of the rows of Â that the contact forces replace.
    holonomic : tuple of sympy.Expr
        Integrals φ(q̂) = 0 of the remaining rows (e.g. the Ackermann linkage), given to the
        reduction of the slip system.
    eliminate : tuple of sympy.Symbol
        Coordinates the reduction solves from ``holonomic``.
    mass : float
        Total mass carried by the wheels, kg.
    centre : tuple of float
        (forward, left, height above ground) of the centre of mass in the body frame, m.
    """

    wheels: tuple[ContactWheel, ...]
    rows: tuple[int, ...]
    holonomic: tuple[sp.Expr, ...] = ()
    eliminate: tuple[sp.Symbol, ...] = ()
    mass: float = 1.0
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not self.wheels:
            raise ValidationError("contact.wheels", "is empty", "at least one wheel")
        if self.mass <= 0:
            raise ValidationError("contact.mass", f"is {self.mass}", "> 0 kg")
        for wheel in self.wheels:
            if wheel.radius <= 0:
                raise ValidationError(f"contact.{wheel.name}.radius", f"is {wheel.radius}", "> 0 m")

    @property
    def slip_rows(self) -> list[sp.Expr]:
        """s_x of every wheel, then s_y of every wheel (0 without lateral friction), m/s."""
        return [w.longitudinal for w in self.wheels] + [
            w.lateral if w.lateral is not None else sp.S.Zero for w in self.wheels
        ]

    @property
    def rolling_speeds(self) -> list[sp.Expr]:
        """R ψ̇ of every wheel as the spin part of its s_x (so that s_x + R ψ̇ = v·ĥ), m/s."""
        return [w.longitudinal.subs(_rate(w), 0) - w.longitudinal for w in self.wheels]

    @property
    def has_lateral(self) -> tuple[bool, ...]:
        """Whether each wheel has lateral friction."""
        return tuple(w.lateral is not None for w in self.wheels)

    def key(self) -> str:
        """Hash of the description (cache key of the compiled contact kernels)."""
        return fingerprint(
            sp.Matrix(self.slip_rows), sp.Matrix(self.rolling_speeds), self.rows,
            tuple(w.steer for w in self.wheels),
        )  # fmt: skip


def _rate(wheel: ContactWheel) -> sp.Symbol:
    """The velocity symbol of a wheel's spin in its slip expression."""
    name = f"{wheel.spin.name}_dot"
    for symbol in wheel.longitudinal.free_symbols:
        if isinstance(symbol, sp.Symbol) and symbol.name == name:
            return symbol
    raise ValidationError(f"contact.{wheel.name}.longitudinal", f"has no term in {name}")


class _SlipSystem(ConstrainedSystem):
    """A constrained system without its contact rows: a plant only (fewer inputs than
    admissible directions are allowed, :class:`~pfaffian.mechanics.system.ConstrainedSystem`).
    """

    plant_only = True


def slip_system(system: ConstrainedSystem, contact: ContactDescription) -> ConstrainedSystem:
    """The system without its contact rows: the remaining rows stay constraints.

    Parameters
    ----------
    system : ConstrainedSystem
        The rolling description.
    contact : ContactDescription
        Which rows are contact.

    Returns
    -------
    ConstrainedSystem
        Same coordinates, energy, inputs and parameters; r − len(rows) constraint rows.
    """
    r = system.constraints.rows
    bad = [k for k in contact.rows if not 0 <= k < r]
    if bad or len(set(contact.rows)) != len(contact.rows):
        raise ValidationError("contact.rows", f"is {list(contact.rows)}", f"distinct in 0…{r - 1}")
    keep = [k for k in range(r) if k not in contact.rows]
    n = len(system.coordinates)
    rows = system.constraints.extract(keep, list(range(n))) if keep else sp.zeros(0, n)
    return _SlipSystem(
        system.coordinates,
        velocities=system.velocities,
        mass_matrix=system.mass_matrix,
        **(
            {"potential": system.potential}
            if system.potential is not None
            else {"potential_forces": system.potential_forces}
        ),
        constraints=rows,
        inputs=system.inputs,
        parameters=system.parameters,
        name=f"{system.name} (slip contact)",
        input_names=system.input_names,
        coordinate_ranges=system.coordinate_ranges,
    )


def slip_reduction(system: ConstrainedSystem, contact: ContactDescription) -> ReducedSystem:
    """Reduce the slip system: holonomic restriction of the remaining rows, η = q̇.

    Parameters
    ----------
    system : ConstrainedSystem
        The rolling description.
    contact : ContactDescription
        The contact.

    Returns
    -------
    ReducedSystem
        Without an output; with no nonholonomic row left, N = I and η are the velocities
        of the restricted coordinates (every wheel spin an independent state).
    """
    slip = slip_system(system, contact)
    options: dict[str, Any] = {"holonomic": list(contact.holonomic), "detect": False}
    if contact.eliminate:
        options["eliminate"] = list(contact.eliminate)
    return reduce_system(slip, **options)


def contact_extension(contact: ContactDescription) -> KernelExtension:
    """The contact kernels of a slip reduction, as a compile extension.

    Kernels (q, η of the slip reduction): ``contact_jacobian(q)`` W (2 n_w × b), the rows
    s_x of every wheel then s_y of every wheel; ``rolling_rows(q)`` (n_w × b), R ψ̇ =
    rolling_rows · η; ``wheel_steer(q)`` (n_w), each wheel's steering angle relative to the
    body, rad.

    Parameters
    ----------
    contact : ContactDescription
        The contact.

    Returns
    -------
    KernelExtension
        For :func:`~pfaffian.mechanics.numeric.compile_reduced_system`.
    """

    def build(
        reduced: ReducedSystem,
        uncertainty: Uncertainty | None,
        terms: ReducedUncertainty | None,
    ) -> tuple[list[Kernel | JointKernel], dict[str, Any], str]:
        system = reduced.system
        velocities = sp.Matrix(system.velocities)
        JN = reduced.J * reduced.N

        def in_eta(expressions: Sequence[sp.Expr]) -> sp.Matrix:
            rows = sp.Matrix(list(expressions)).jacobian(velocities)
            return reduced.on_Q(rows) * JN

        q = ("q", reduced.coordinates)
        wheels = contact.wheels
        on_Q = dict(zip(system.coordinates, reduced.inclusion, strict=True))
        steer = sp.Matrix(
            [w.steer.xreplace(on_Q) if w.steer is not None else sp.S.Zero for w in wheels]
        )
        kernels: list[Kernel | JointKernel] = [
            Kernel("contact_jacobian", (q,), in_eta(contact.slip_rows)),
            Kernel("rolling_rows", (q,), in_eta(contact.rolling_speeds)),
            Kernel("wheel_steer", (q,), steer),
        ]
        return kernels, {"contact_wheels": [w.name for w in wheels]}, ""

    return KernelExtension(("contact", contact.key()), build)
