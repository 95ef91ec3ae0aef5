"""The six-wheel type (1,1) lunar rover of the paper (Sec. V, Table I, Appendix II).

Built only from the public core: the kinetic energy of the main body and the six wheels, the
Pfaffian rows from the kinematics of each wheel's contact (rolling and no lateral slip), the
Ackermann relation between the steering angles, the inputs (eight joint torques) and the
look-ahead output. The core derives M̂, Ĉ, the involutive closure (dimension 7), the
holonomic constraints (Ackermann and eq. 83), J, E, A, N, M_r, C_r, B_r, F and w.

Coordinates (eq. 74): q̂ = [x_b, y_b, θ, ψ_s, δ_s, ψ_1, ψ_2, ψ_3, ψ_4, ψ_p, δ_p]; restricted
q = [x_b, y_b, ψ_s, ψ_1, ψ_2, ψ_p, δ_p] and η = [ψ̇_p, δ̇_p] (eqs 84–86). Inputs
τ = [τ_ψs, τ_δs, τ_1, τ_2, τ_3, τ_4, τ_ψp, τ_δp] (N·m), eq. (77).

Wheel positions in the body frame (x forward, y to port): front (L, ±c), center (0, ±c),
rear (−L0, ±c). ψ_p/ψ_s spin the port/starboard front wheels, ψ_1/ψ_2 the port/starboard
center wheels and ψ_3/ψ_4 the port/starboard rear wheels. The rear wheels skid sideways
(no lateral constraint there), as in the paper.
"""

from __future__ import annotations

import sympy as sp

from pfaffian.mechanics import ConstrainedSystem, ReducedSystem, reduce_system
from pfaffian.models.planar import PlanarBody, heading_vector, rotation
from pfaffian.models.rover_data import (  # noqa: F401  (the numbers, re-exported)
    PAPER_PARAMETERS,
    RoverParameters,
    outline,
)

x_b, y_b, theta, psi_s, delta_s = sp.symbols("x_b y_b theta psi_s delta_s", real=True)
psi_1, psi_2, psi_3, psi_4, psi_p, delta_p = sp.symbols(
    "psi_1 psi_2 psi_3 psi_4 psi_p delta_p", real=True
)
#: q̂ of eq. (74).
FULL_COORDINATES = (x_b, y_b, theta, psi_s, delta_s, psi_1, psi_2, psi_3, psi_4, psi_p, delta_p)
FULL_VELOCITIES = tuple(sp.Symbol(f"{q.name}_dot", real=True) for q in FULL_COORDINATES)
_VELOCITY = dict(zip(FULL_COORDINATES, FULL_VELOCITIES, strict=True))
#: q of eq. (84).
RESTRICTED_COORDINATES = (x_b, y_b, psi_s, psi_1, psi_2, psi_p, delta_p)

L, L0, c, R_w, l = sp.symbols("L L_0 c R_w l", positive=True)
x_cm, y_cm = sp.symbols("x_cm y_cm", real=True)
m_r, m_w, J_r, J_wy, J_wz = sp.symbols("m_r m_w J_r J_wy J_wz", positive=True)

#: Names of the torques, in the order of τ (eq. 77).
TORQUE_NAMES = (
    "tau_psi_s",
    "tau_delta_s",
    "tau_1",
    "tau_2",
    "tau_3",
    "tau_4",
    "tau_psi_p",
    "tau_delta_p",
)


#: Parameter name → symbol (:meth:`RoverParameters.symbol_values`).
PARAMETER_SYMBOLS = {
    "L": L, "L0": L0, "c": c, "R_w": R_w, "l": l, "x_cm": x_cm, "y_cm": y_cm,
    "m_r": m_r, "m_w": m_w, "J_r": J_r, "J_wy": J_wy, "J_wz": J_wz,
}  # fmt: skip


def ackermann(delta: sp.Expr) -> sp.Expr:
    """Ackermann map δ_s = f_A(δ_p) of eq. (76).

    Parameters
    ----------
    delta : sympy.Expr
        Port front steering angle δ_p, rad.

    Returns
    -------
    sympy.Expr
        Starboard front steering angle, rad: atan(tan δ_p / (1 + 2c tan δ_p / L)).
    """
    return sp.atan(sp.tan(delta) / (1 + 2 * c * sp.tan(delta) / L))


#: The main body: pose of the center-axle midpoint and the velocity symbols of q̂.
BODY = PlanarBody(x_b, y_b, theta, FULL_COORDINATES, FULL_VELOCITIES)


def body_point_velocity(a: sp.Expr, b: sp.Expr) -> sp.Matrix:
    """Inertial velocity of the body-frame point (a, b) (m/s), linear in q̂̇.

    Parameters
    ----------
    a, b : sympy.Expr
        Body-frame coordinates of the point, m.

    Returns
    -------
    sympy.Matrix
        2-vector v_b + θ̇ ẑ × R(θ)(a, b).
    """
    return BODY.point_velocity(a, b)


#: Wheels: (body x, body y, spin coordinate, steering angle or None).
WHEELS = (
    (L, c, psi_p, delta_p),
    (L, -c, psi_s, delta_s),
    (0, c, psi_1, None),
    (0, -c, psi_2, None),
    (-L0, c, psi_3, None),
    (-L0, -c, psi_4, None),
)


def constraint_rows() -> sp.Matrix:
    """Pfaffian rows Â (r = 9) derived from the contact kinematics, in the order of eq. (75).

    Row 1: Ackermann, d(δ_s − f_A(δ_p)). Row 2: no lateral slip at the port front wheel.
    Row 3: no lateral slip at the center axle (both center wheels give the same row,
    Remark 11). Rows 4–9: rolling without longitudinal slip of the port front, starboard
    front, and center and rear wheels (ψ_1 … ψ_4).

    Returns
    -------
    sympy.Matrix
        9×11 matrix Â(q̂).
    """
    ackermann_row = [0] * 11
    ackermann_row[FULL_COORDINATES.index(delta_s)] = 1
    ackermann_row[FULL_COORDINATES.index(delta_p)] = -sp.diff(ackermann(delta_p), delta_p)
    lateral = [BODY.wheel_slip(WHEELS[k], R_w)[1] for k in (0, 2)]
    rolling = [BODY.wheel_slip(wheel, R_w)[0] for wheel in WHEELS]
    return sp.Matrix([ackermann_row, *(BODY.row(e) for e in lateral + rolling)])


def kinetic_energy() -> sp.Expr:
    """Kinetic energy of the main body and the six wheels (J).

    Body: ½m_r|v_cm|² + ½J_r θ̇². Each wheel: ½m_w|v|² + ½J_wy ψ̇² + ½J_wz (θ̇ + δ̇)², with
    δ the wheel's steering angle (zero for the center and rear wheels).

    Returns
    -------
    sympy.Expr
        T(q̂, q̂̇).
    """
    return BODY.kinetic_energy(m_r, J_r, (x_cm, y_cm), WHEELS, (m_w, J_wy, J_wz))


def input_matrix() -> sp.Matrix:
    """B̂ = [0₈ₓ₃ I₈]ᵀ (eq. 77): a torque on each spin and steering joint.

    Returns
    -------
    sympy.Matrix
        11×8 matrix.
    """
    B = sp.zeros(11, 8)
    B[3:, :] = sp.eye(8)
    return B


def look_ahead_output() -> sp.Matrix:
    """Output y: the point l ahead of the port front wheel along its heading (eq. 87), m.

    Returns
    -------
    sympy.Matrix
        2-vector over q̂.
    """
    center = sp.Matrix([x_b, y_b]) + rotation(theta) * sp.Matrix([L, c])
    return center + l * heading_vector(theta + delta_p)


def rover_system(params: RoverParameters | None = None) -> ConstrainedSystem:
    """The unrestricted rover, eq. (2) with eqs (74)–(77).

    Parameters
    ----------
    params : RoverParameters, optional
        Parameters (default: Table I).

    Returns
    -------
    ConstrainedSystem
        n̂ = 11, r = 9, s = 8.
    """
    params = PAPER_PARAMETERS if params is None else params
    return ConstrainedSystem(
        FULL_COORDINATES,
        velocities=FULL_VELOCITIES,
        kinetic_energy=kinetic_energy(),
        constraints=constraint_rows(),
        inputs=input_matrix(),
        parameters=params.symbol_values(),
        name="six-wheel lunar rover",
        input_names=TORQUE_NAMES,
    )


def inclusion_map() -> sp.Matrix:
    """ι_Q(q) of eq. (84): θ = R_w(ψ_2 − ψ_1)/(2c), δ_s = f_A(δ_p), ψ_3 = ψ_1, ψ_4 = ψ_2.

    Returns
    -------
    sympy.Matrix
        11 expressions in the restricted coordinates.
    """
    return sp.Matrix(
        [x_b, y_b, R_w / (2 * c) * (psi_2 - psi_1), psi_s, ackermann(delta_p),
         psi_1, psi_2, psi_1, psi_2, psi_p, delta_p]
    )  # fmt: skip


def quasi_velocity_basis() -> sp.Matrix:
    """N(q) of eq. (86) with η = [ψ̇_p, δ̇_p] and θ, δ_s from ι_Q.

    Returns
    -------
    sympy.Matrix
        7×2 matrix; verified by the core (A N ≡ 0).
    """
    th = R_w / (2 * c) * (psi_2 - psi_1)
    ds = ackermann(delta_p)
    forward = R_w / L * (L * sp.cos(delta_p) + c * sp.sin(delta_p))
    N41 = sp.sin(delta_p) * (2 * c / L * sp.cos(ds) + sp.sin(ds)) + sp.cos(delta_p) * sp.cos(ds)
    return sp.Matrix(
        [
            [forward * sp.cos(th), 0],
            [forward * sp.sin(th), 0],
            [N41, 0],
            [sp.cos(delta_p), 0],
            [2 * c / L * sp.sin(delta_p) + sp.cos(delta_p), 0],
            [1, 0],
            [0, 1],
        ]
    )


def lunar_rover(params: RoverParameters | None = None) -> ReducedSystem:
    """The reduced lunar rover with the look-ahead output (Sec. V).

    The Ackermann relation is given as a holonomic constraint (sympy finds no real closed
    form of the integral of its row); the three constraints of eq. (83) are detected from
    the rows of Â. ι_Q (eq. 84) and N (eq. 86) are given as in the paper and verified.

    Parameters
    ----------
    params : RoverParameters, optional
        Parameters (default: Table I).

    Returns
    -------
    ReducedSystem
        ``lunar_rover().numeric()`` compiles it.
    """
    return reduce_system(
        rover_system(params),
        holonomic=[delta_s - ackermann(delta_p)],
        inclusion=(RESTRICTED_COORDINATES, inclusion_map()),
        quasi_velocities=[_VELOCITY[psi_p], _VELOCITY[delta_p]],
        null_basis=quasi_velocity_basis(),
        output=list(look_ahead_output()),
    )
