"""Uncertainty models of the lunar rover (Sec. V, eqs 98–101, Table I).

Two variants, selectable by name:

``"derived"``
    From first principles: the kinetic energy of a payload of mass m_l on a prescribed path
    (x_l(t), y_l(t)) in the body frame with yaw inertia I_zl(t), and of an unbalanced mass
    m_u(t) at radius R_u on the port center wheel (it turns with ψ_1 in the wheel's vertical
    plane), its weight m_u g_u, and a lateral friction force of magnitude ϖ_r at the rear
    axle opposing the rear axle's sideways slip. The core derives ΔM̂, ΔĈ (including the
    time-derivative and relative-velocity terms) and Δĝ.
``"paper"``
    Exactly as printed: ΔM̂ of eq. (98), ΔĈ of eq. (99) with the printed rates of Table I,
    Δĝ of eq. (100) and the friction force −ϖ_r sgn(θ̇) along Ĵ_d of eq. (101). The paper's
    results were produced with this model.

Every difference between the two is recorded, with evidence, in ``docs/errata.md``.

All time laws are those of Table I with their amplitudes and frequencies as runtime
parameters (the vector ``theta`` of the compiled kernels), so that sweeps vary them without
recompiling: x_l = −A_x cos(ω_x t), y_l = A_y sin(ω_y t), I_zl = I₀ − A_I cos(ω_I t),
m_u = m₀ − A_m cos(ω_m t).
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics import ConstrainedSystem
from pfaffian.mechanics.uncertainty import Uncertainty
from pfaffian.models import rover as rv
from pfaffian.models.multibody import payload_path
from pfaffian.models.rover_data import (  # noqa: F401  (the numbers, re-exported)
    PAPER_UNCERTAINTY,
    UNCERTAINTY_RANGES,
    VARIANTS,
    check_uncertainty_values,
)

t = sp.Symbol("t", real=True)

P = {name: sp.Symbol(name, real=True) for name in PAPER_UNCERTAINTY}


def time_laws() -> dict[str, sp.Expr]:
    """The uncertain parameters ρ(t) of Table I as expressions in t and the runtime parameters.

    Returns
    -------
    dict
        ``{"m_l", "x_l", "y_l", "I_zl", "m_u", "R_u", "friction", "g_u"}`` → expression.
    """
    x_l, y_l = payload_path(
        t, 0, P["x_l_amplitude"], P["x_l_frequency"], P["y_l_amplitude"], P["y_l_frequency"],
        lib=sp,
    )  # fmt: skip
    return {
        "m_l": P["m_l"],
        "x_l": x_l,
        "y_l": y_l,
        "I_zl": P["I_zl_mean"] - P["I_zl_amplitude"] * sp.cos(P["I_zl_frequency"] * t),
        "m_u": P["m_u_mean"] - P["m_u_amplitude"] * sp.cos(P["m_u_frequency"] * t),
        "R_u": P["R_u"],
        "friction": P["friction"],
        "g_u": P["g_u"],
    }


def _parameters(values: Mapping[str, float] | None) -> dict[sp.Symbol, float]:
    return {P[k]: v for k, v in check_uncertainty_values(values).items()}


def _rear_axle_lateral_direction() -> sp.Matrix:
    """Ĵ_d: generalized direction of a lateral force at the rear axle midpoint (eq. 101)."""
    lateral = sp.Matrix([-sp.sin(rv.theta), sp.cos(rv.theta)])
    velocity = (rv.body_point_velocity(-rv.L0, 0).T * lateral)[0, 0]
    return sp.Matrix([sp.expand(velocity).coeff(v) for v in rv.FULL_VELOCITIES])


def derived_uncertainty(
    system: ConstrainedSystem, values: Mapping[str, float] | None = None
) -> Uncertainty:
    """The first-principles uncertainty model (see the module docstring).

    Parameters
    ----------
    system : ConstrainedSystem
        The rover from :func:`pfaffian.models.rover.rover_system`.
    values : Mapping[str, float], optional
        Overrides of :data:`PAPER_UNCERTAINTY`.

    Returns
    -------
    Uncertainty
        Lagrangian uncertainty (energy identity available).
    """
    law = time_laws()
    v = dict(zip(rv.FULL_COORDINATES, rv.FULL_VELOCITIES, strict=True))
    rot = sp.Matrix([[sp.cos(rv.theta), -sp.sin(rv.theta)], [sp.sin(rv.theta), sp.cos(rv.theta)]])
    # payload: rigid-body velocity of the body point plus the relative velocity along its path
    r_l = sp.Matrix([law["x_l"], law["y_l"]])
    v_l = rv.body_point_velocity(law["x_l"], law["y_l"]) + rot * r_l.diff(t)
    T_payload = law["m_l"] * (v_l.T * v_l)[0, 0] / 2 + law["I_zl"] * v[rv.theta] ** 2 / 2
    # unbalanced mass on the port center wheel (body point (0, c)), turning with psi_1
    R_u, psi = law["R_u"], rv.psi_1
    offset = sp.Matrix([R_u * sp.cos(psi), rv.c])
    v_u = rv.body_point_velocity(offset[0], offset[1]) + rot * sp.Matrix(
        [-R_u * sp.sin(psi) * v[psi], 0]
    )
    vertical = -R_u * sp.cos(psi) * v[psi]  # height above the axle: -R_u sin(psi_1)
    T_unbalanced = law["m_u"] * ((v_u.T * v_u)[0, 0] + vertical**2) / 2
    V = law["m_u"] * law["g_u"] * (-R_u * sp.sin(psi))
    direction = _rear_axle_lateral_direction()
    slip = (direction.T * sp.Matrix(rv.FULL_VELOCITIES))[0, 0]
    return Uncertainty(
        system,
        time=t,
        parameters=_parameters(values),
        kinetic_energy=T_payload + T_unbalanced,
        potential=V,
        disturbances=[(direction, -law["friction"] * sp.sign(slip))],
        name="derived",
        payload_position=r_l,
    )


def paper_uncertainty(
    system: ConstrainedSystem, values: Mapping[str, float] | None = None
) -> Uncertainty:
    """The uncertainty model exactly as printed (eqs 98–101, Table I rates).

    Parameters
    ----------
    system : ConstrainedSystem
        The rover from :func:`pfaffian.models.rover.rover_system`.
    values : Mapping[str, float], optional
        Overrides of :data:`PAPER_UNCERTAINTY`.

    Returns
    -------
    Uncertainty
        Explicit (non-Lagrangian) uncertainty.
    """
    rho = sp.symbols("m_l x_l y_l I_zl m_u R_u varpi_r", real=True)
    m_l, x_l, y_l, I_zl, m_u, R_u, _ = rho
    th, psi = rv.theta, rv.psi_1
    c = rv.c
    dM = sp.zeros(11, 11)
    dM[0, 0] = dM[1, 1] = m_l + m_u
    dM[0, 2] = dM[2, 0] = -m_l * x_l * sp.sin(th) - (c * m_u + m_l * y_l) * sp.cos(th)
    dM[0, 5] = dM[5, 0] = -m_u * R_u * sp.sin(psi)
    dM[1, 2] = dM[2, 1] = m_l * x_l * sp.cos(th) - (c * m_u + m_l * y_l) * sp.sin(th)
    dM[2, 2] = I_zl + c**2 * m_u + m_l * (x_l**2 + y_l**2)
    dM[2, 5] = dM[5, 2] = c * m_u * R_u * sp.cos(th) * sp.sin(psi)
    dM[5, 5] = m_u * R_u**2
    law = time_laws()
    printed_rates = {
        x_l: P["x_l_rate_printed"] * sp.sin(P["x_l_frequency"] * t),
        y_l: P["y_l_rate_printed"] * sp.cos(P["y_l_frequency"] * t),
        I_zl: P["I_zl_rate_printed"] * sp.sin(P["I_zl_frequency"] * t),
        m_u: P["m_u_rate_printed"] * sp.sin(P["m_u_frequency"] * t),
    }
    qd = sp.Matrix(rv.FULL_VELOCITIES)
    v = dict(zip(rv.FULL_COORDINATES, rv.FULL_VELOCITIES, strict=True))
    dC = dM.diff(th) * v[th] + dM.diff(psi) * v[psi]
    for symbol, rate in printed_rates.items():
        dC += dM.diff(symbol) * rate
    dC[2, :] += qd.T * dM.diff(th)
    dC[5, :] += qd.T * dM.diff(psi)
    to_time = {
        m_l: law["m_l"], x_l: law["x_l"], y_l: law["y_l"], I_zl: law["I_zl"],
        m_u: law["m_u"], R_u: law["R_u"],
    }  # fmt: skip
    dg = sp.zeros(11, 1)
    dg[5] = -m_u * law["g_u"] * R_u * sp.cos(psi)
    direction = sp.Matrix([-sp.sin(th), sp.cos(th), -rv.L0, *([0] * 8)])
    return Uncertainty(
        system,
        time=t,
        parameters=_parameters(values),
        mass_matrix=dM.xreplace(to_time),
        coriolis_matrix=dC.xreplace(to_time),
        potential_forces=dg.xreplace(to_time),
        disturbances=[(direction, -law["friction"] * sp.sign(v[th]))],
        name="paper",
        payload_position=sp.Matrix([law["x_l"], law["y_l"]]),
    )


def rover_uncertainty(
    system: ConstrainedSystem,
    variant: str = "paper",
    values: Mapping[str, float] | None = None,
) -> Uncertainty:
    """The rover's uncertainty model by name.

    Parameters
    ----------
    system : ConstrainedSystem
        The rover from :func:`pfaffian.models.rover.rover_system`.
    variant : {"paper", "derived"}
        As printed, or from first principles.
    values : Mapping[str, float], optional
        Overrides of :data:`PAPER_UNCERTAINTY`.

    Returns
    -------
    Uncertainty
        The model.
    """
    if variant == "paper":
        return paper_uncertainty(system, values)
    if variant == "derived":
        return derived_uncertainty(system, values)
    raise ValidationError("uncertainty.variant", f"is {variant!r}", " or ".join(VARIANTS))
