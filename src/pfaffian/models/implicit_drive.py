"""The differential drive with its heading kept implicit: a test vehicle for an implicit ι_Q.

The differential drive's holonomic constraint θ = R(φ_R − φ_L)/(2c) has a closed form, so
the shipped vehicle (:mod:`pfaffian.models.differential_drive`) eliminates θ. Written as
the implicit equation

    φ(q̂) = f(θ) − f(R(φ_R − φ_L)/(2c)) = 0,   f(a) = a + sin(a)/2,

(f is increasing, f' ≥ 1/2, so θ is the only root) and reduced with θ dependent
(:class:`~pfaffian.mechanics.implicit_reduced.ImplicitReducedSystem`), every term of the
reduction is over q = [x, y, φ_L, φ_R] and θ, with θ solved by Newton's method and J from
the implicit function theorem; the numbers must equal those of the explicit reduction. Not
in the shipped list: a scenario names it ``"pfaffian.models.implicit_drive:vehicle"``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import sympy as sp

from pfaffian.mechanics.implicit_reduced import ImplicitReducedSystem, reduce_implicit
from pfaffian.models import differential_drive as dd
from pfaffian.models.vehicle import Vehicle, vehicle_by_name

#: The name a scenario gives in its ``[vehicle]`` table.
NAME = "pfaffian.models.implicit_drive:vehicle"


def heading_constraint() -> sp.Expr:
    """φ(q̂) = f(θ) − f(R(φ_R − φ_L)/(2c)), f(a) = a + sin(a)/2 (rad).

    Returns
    -------
    sympy.Expr
        Zero exactly where θ = R(φ_R − φ_L)/(2c).
    """
    heading = dd.R * (dd.phi_R - dd.phi_L) / (2 * dd.c)
    return dd.theta + sp.sin(dd.theta) / 2 - heading - sp.sin(heading) / 2


def implicit_differential_drive(
    parameters: Mapping[str, float] | None = None,
) -> ImplicitReducedSystem:
    """The differential drive reduced with θ dependent, η = [φ̇_L, φ̇_R].

    Parameters
    ----------
    parameters : Mapping[str, float], optional
        See :func:`pfaffian.models.differential_drive.differential_drive_system`.

    Returns
    -------
    ImplicitReducedSystem
        q = [x, y, φ_L, φ_R], θ solved from :func:`heading_constraint`.
    """
    system = dd.differential_drive_system(parameters)
    velocity = dict(zip(system.coordinates, system.velocities, strict=True))
    return reduce_implicit(
        system,
        holonomic=[heading_constraint()],
        dependent=[dd.theta],
        quasi_velocities=[velocity[dd.phi_L], velocity[dd.phi_R]],
        output=list(dd.look_ahead_output()),
    )


def vehicle() -> Vehicle:
    """The shipped differential drive with :func:`implicit_differential_drive` as its reduction.

    Returns
    -------
    Vehicle
        Named :data:`NAME`; parameters, uncertainty and metrics as the differential drive.
    """
    return replace(
        vehicle_by_name("differential-drive"),
        name=NAME,
        description="differential drive with its heading given implicitly (test vehicle)",
        reduce=implicit_differential_drive,
    )
