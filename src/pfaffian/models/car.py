"""A car-like four-wheel vehicle, type (1,1): Ackermann steering in front, rear-wheel drive.

Built only from the public core, like the lunar rover (:mod:`pfaffian.models.rover`): the
kinetic energy of the body and the four wheels, the Pfaffian rows from the kinematics of each
wheel's contact (rolling without slip and no lateral slip), the Ackermann relation of the
steering linkage, the inputs (two rear-wheel and two steering torques) and a look-ahead
output.

Coordinates q̂ = [x, y, θ, δ_L, δ_R, ψ_RL, ψ_RR, ψ_FL, ψ_FR]: the rear-axle midpoint (m),
the heading (rad), the steering angles of the left and right front wheels (rad) and the spin
angles of the rear-left, rear-right, front-left and front-right wheels (rad). Body frame:
x forward, y to the left; the front axle is a wheelbase L ahead of the rear axle, the wheels
are a half track c either side of the center line.

Rows (r = 7, :func:`constraint_rows`): the Ackermann relation of the steering linkage, no
lateral slip of the rear axle (both rear wheels give the same row, as the rover's center
wheels, Remark 11), no lateral slip of the front-left wheel, rolling of the four wheels. The
front-right wheel's no-lateral-slip condition is not a row: on the Ackermann manifold it
follows from the other two lateral rows (that is what the Ackermann geometry is for), so as a
row it would make Â J rank deficient on Q.

The core finds (``car().classification``): the involutive closure has dimension 7, so p = 2
constraints are holonomic and m = 5 nonholonomic. Both holonomic constraints are *detected*
as closed combinations of the rows and integrated by sympy: the heading relation
θ − R_w(ψ_RR − ψ_RL)/(2c) = 0 from the rear rolling rows (as eq. 83 of the rover), and the
Ackermann relation φ_A = tan δ_R − tan δ_L + (2c/L) tan δ_L tan δ_R = 0, i.e.
cot δ_R − cot δ_L = 2c/L. The linkage's row is written as dφ_A, which sympy integrates; the
rover's form d(δ_s − f_A(δ_p)) it cannot, so the rover gives that function. Given as
``holonomic=[ackermann_function(), ...]`` it is verified instead. The restriction ι_Q (θ and
δ_R eliminated, :func:`inclusion_map`), N̂ (:func:`full_null_basis`) and N
(:func:`quasi_velocity_basis`) are given in closed form and verified by the core; the ones
the core solves are equal but much larger, with removable singularities.
q = [x, y, δ_L, ψ_RL, ψ_RR, ψ_FL, ψ_FR], η = [ψ̇_FL, δ̇_L], state dimension 9.

Inputs τ = [τ_RL, τ_RR, τ_δL, τ_δR] (N·m): the drive torques of the rear wheels and the
steering torques of the front wheels (the linkage passes τ_δR on to δ_L). The output is the
point a distance l ahead of the front-left wheel along its heading (the rover's eq. 87); its
decoupling matrix has the constant determinant det F = R_w l (0.3 m² with the defaults). A
point fixed to the body (say l ahead of the rear axle) would not do: the steering rate does
not reach its velocity, so that F is singular.

Analysis (``pfaffian.analysis.analysis_report(car())``, 8 samples, seed 0): reachability rank
9 = state dimension; not full-state feedback linearizable; relative degree (2, 2);
observability rank 6 moving, 4 at rest, unobservable directions ψ_FL, ψ_FR and ψ_RL + ψ_RR
(the wheel angles that do not set the heading); zero dynamics of the internal states
(θ, δ_R) about straight motion of the output point at v = 1 m/s: stable forward, with
eigenvalues −v/L and −v/l, unstable backward (+v/L, +v/l) — as for the rover.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from pfaffian.mechanics import ConstrainedSystem, ReducedSystem, reduce_system
from pfaffian.models.car_data import (  # noqa: F401  (the numbers, re-exported)
    DEFAULT_PARAMETERS,
    PAYLOAD_DEFAULTS,
    STEERING_RANGE,
    CarParameters,
    car_parameters,
    outline,
)
from pfaffian.models.planar import PlanarBody, heading_vector, rotation

x, y, theta = sp.symbols("x y theta", real=True)
#: The body pose (x, y, θ): rear-axle midpoint, m, and heading, rad.
POSE = (x, y, theta)
delta_L, delta_R = sp.symbols("delta_L delta_R", real=True)
psi_RL, psi_RR, psi_FL, psi_FR = sp.symbols("psi_RL psi_RR psi_FL psi_FR", real=True)
#: q̂, the unrestricted coordinates.
FULL_COORDINATES = (x, y, theta, delta_L, delta_R, psi_RL, psi_RR, psi_FL, psi_FR)
#: q̂̇, their velocity symbols (``<name>_dot``).
FULL_VELOCITIES = tuple(sp.Symbol(f"{q.name}_dot", real=True) for q in FULL_COORDINATES)
#: q, the restricted coordinates (θ and δ_R eliminated).
RESTRICTED_COORDINATES = (x, y, delta_L, psi_RL, psi_RR, psi_FL, psi_FR)

L, c, R_w, l = sp.symbols("L c R_w l", positive=True)
x_cm, y_cm = sp.symbols("x_cm y_cm", real=True)
m_b, m_w, J_b, J_wy, J_wz = sp.symbols("m_b m_w J_b J_wy J_wz", positive=True)

#: Names of the torques, in the order of τ (columns of B̂).
TORQUE_NAMES = ("tau_RL", "tau_RR", "tau_delta_L", "tau_delta_R")


#: Parameter name → symbol (:meth:`CarParameters.symbol_values`).
PARAMETER_SYMBOLS = {
    "L": L, "c": c, "R_w": R_w, "l": l, "x_cm": x_cm, "y_cm": y_cm,
    "m_b": m_b, "m_w": m_w, "J_b": J_b, "J_wy": J_wy, "J_wz": J_wz,
}  # fmt: skip


def ackermann(delta: sp.Expr) -> sp.Expr:
    """Ackermann map δ_R = f_A(δ_L): cot δ_R − cot δ_L = 2c/L.

    Parameters
    ----------
    delta : sympy.Expr
        Left front steering angle δ_L, rad (positive: turning left).

    Returns
    -------
    sympy.Expr
        Right front steering angle, rad: atan(tan δ_L / (1 + 2c tan δ_L / L)).
    """
    return sp.atan(sp.tan(delta) / (1 + 2 * c * sp.tan(delta) / L))


def ackermann_function() -> sp.Expr:
    """The holonomic Ackermann function φ_A(δ_L, δ_R), zero on the linkage's manifold.

    Returns
    -------
    sympy.Expr
        tan δ_R − tan δ_L + (2c/L) tan δ_L tan δ_R (zero iff cot δ_R − cot δ_L = 2c/L, or
        both angles zero).
    """
    return sp.tan(delta_R) - sp.tan(delta_L) + 2 * c / L * sp.tan(delta_L) * sp.tan(delta_R)


#: The body: pose of the rear-axle midpoint and the velocity symbols of q̂.
BODY = PlanarBody(x, y, theta, FULL_COORDINATES, FULL_VELOCITIES)


def body_point_velocity(a: sp.Expr, b: sp.Expr) -> sp.Matrix:
    """Inertial velocity of the body-frame point (a, b) (m/s), linear in q̂̇.

    Parameters
    ----------
    a, b : sympy.Expr
        Body-frame coordinates of the point (forward of the rear axle, to the left), m.

    Returns
    -------
    sympy.Matrix
        2-vector v + θ̇ ẑ × R(θ)(a, b), with v the velocity of the rear-axle midpoint.
    """
    return BODY.point_velocity(a, b)


#: Wheels: (body x, body y, spin coordinate, steering angle or None), in the order rear
#: left, rear right, front left, front right.
WHEELS = (
    (0, c, psi_RL, None),
    (0, -c, psi_RR, None),
    (L, c, psi_FL, delta_L),
    (L, -c, psi_FR, delta_R),
)


def wheel_slip(wheel: int) -> tuple[sp.Expr, sp.Expr]:
    """Longitudinal and lateral slip velocity of a wheel's contact point (m/s).

    Parameters
    ----------
    wheel : int
        Index into :data:`WHEELS` (0 rear left, 1 rear right, 2 front left, 3 front right).

    Returns
    -------
    tuple of sympy.Expr
        (velocity of the contact point along the wheel's heading minus R_w ψ̇, velocity
        across it), both linear in q̂̇; rolling without slip makes both zero.
    """
    return BODY.wheel_slip(WHEELS[wheel], R_w)


def constraint_rows() -> sp.Matrix:
    """Pfaffian rows Â (r = 7) from the steering linkage and the wheels' contact kinematics.

    Row 1: the Ackermann linkage, dφ_A (:func:`ackermann_function`). Row 2: no lateral slip
    of the rear axle (both rear wheels give this row). Row 3: no lateral slip of the
    front-left wheel. Rows 4–7: rolling without longitudinal slip of the rear-left,
    rear-right, front-left and front-right wheels.

    Returns
    -------
    sympy.Matrix
        7×9 matrix Â(q̂).
    """
    gradient = sp.Matrix([ackermann_function()]).jacobian(sp.Matrix(FULL_COORDINATES))
    rows = [list(gradient), BODY.row(wheel_slip(0)[1]), BODY.row(wheel_slip(2)[1])]
    rows += [BODY.row(wheel_slip(k)[0]) for k in range(4)]
    return sp.Matrix(rows)


def kinetic_energy() -> sp.Expr:
    """Kinetic energy of the body and the four wheels (J).

    Body: ½m_b|v_cm|² + ½J_b θ̇². Each wheel: ½m_w|v|² + ½J_wy ψ̇² + ½J_wz (θ̇ + δ̇)², with
    δ the wheel's steering angle (zero for the rear wheels).

    Returns
    -------
    sympy.Expr
        T(q̂, q̂̇).
    """
    return BODY.kinetic_energy(m_b, J_b, (x_cm, y_cm), WHEELS, (m_w, J_wy, J_wz))


def input_matrix() -> sp.Matrix:
    """B̂: the drive torques on ψ_RL, ψ_RR and the steering torques on δ_L, δ_R.

    Returns
    -------
    sympy.Matrix
        9×4 matrix, columns in the order of :data:`TORQUE_NAMES`.
    """
    B = sp.zeros(9, 4)
    for column, q in enumerate((psi_RL, psi_RR, delta_L, delta_R)):
        B[FULL_COORDINATES.index(q), column] = 1
    return B


def look_ahead_output() -> sp.Matrix:
    """Output y: the point l ahead of the front-left wheel along its heading, m.

    Returns
    -------
    sympy.Matrix
        2-vector over q̂: (x, y) + R(θ)(L, c) + l (cos(θ + δ_L), sin(θ + δ_L)).
    """
    wheel = sp.Matrix([x, y]) + rotation(theta) * sp.Matrix([L, c])
    return wheel + l * heading_vector(theta + delta_L)


def _front_left_speed_factors() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Per unit ψ̇_FL: rear-axle speed / R_w, yaw rate θ̇ and rear-right spin ψ̇_RR.

    With ψ̇_FL = s the front-left contact point moves at R_w s along θ + δ_L; in the body
    frame it moves at (v − θ̇ c, θ̇ L) (no lateral slip of the rear axle), so
    θ̇ = R_w s sin δ_L / L, v = R_w s (cos δ_L + (c/L) sin δ_L) and the rear wheels spin at
    (v ∓ θ̇ c)/R_w.
    """
    speed = sp.cos(delta_L) + c / L * sp.sin(delta_L)
    yaw = R_w * sp.sin(delta_L) / L
    rear_right = sp.cos(delta_L) + 2 * c / L * sp.sin(delta_L)
    return speed, yaw, rear_right


def _null_columns(heading: sp.Expr, front_right: sp.Expr, right_steer_rate: sp.Expr) -> sp.Matrix:
    """Columns (per unit ψ̇_FL, per unit δ̇_L) of q̂̇, given θ, ψ̇_FR/ψ̇_FL and δ̇_R/δ̇_L."""
    speed, yaw, rear_right = _front_left_speed_factors()
    return sp.Matrix(
        [
            [R_w * speed * sp.cos(heading), 0],
            [R_w * speed * sp.sin(heading), 0],
            [yaw, 0],
            [0, 1],
            [0, right_steer_rate],
            [sp.cos(delta_L), 0],
            [rear_right, 0],
            [1, 0],
            [front_right, 0],
        ]
    )


def full_null_basis() -> sp.Matrix:
    """N̂(q̂) with Â N̂ = 0: the admissible velocities per unit ψ̇_FL and per unit δ̇_L.

    The steering rate of the right wheel is δ̇_R = −(∂φ_A/∂δ_L)/(∂φ_A/∂δ_R) δ̇_L; the
    front-right wheel spins at its contact point's velocity along θ + δ_R over R_w.

    Returns
    -------
    sympy.Matrix
        9×2 matrix; verified by the core.
    """
    k = 2 * c / L
    rate = (sp.cos(delta_R) * (sp.cos(delta_R) - k * sp.sin(delta_R))) / (
        sp.cos(delta_L) * (sp.cos(delta_L) + k * sp.sin(delta_L))
    )
    _, _, rear_right = _front_left_speed_factors()
    front_right = rear_right * sp.cos(delta_R) + sp.sin(delta_L) * sp.sin(delta_R)
    return _null_columns(theta, front_right, rate)


def heading_of(rear_left: sp.Expr, rear_right: sp.Expr) -> sp.Expr:
    """Heading θ = R_w(ψ_RR − ψ_RL)/(2c) on Q, rad (the detected holonomic constraint).

    Parameters
    ----------
    rear_left, rear_right : sympy.Expr
        Spin angles ψ_RL and ψ_RR of the rear wheels, rad.

    Returns
    -------
    sympy.Expr
        The heading.
    """
    return R_w / (2 * c) * (rear_right - rear_left)


def inclusion_map() -> sp.Matrix:
    """ι_Q(q): θ = R_w(ψ_RR − ψ_RL)/(2c) and δ_R = f_A(δ_L), the other coordinates kept.

    Returns
    -------
    sympy.Matrix
        9 expressions in the restricted coordinates.
    """
    return sp.Matrix(
        [x, y, heading_of(psi_RL, psi_RR), delta_L, ackermann(delta_L),
         psi_RL, psi_RR, psi_FL, psi_FR]
    )  # fmt: skip


def quasi_velocity_basis() -> sp.Matrix:
    """N(q) with η = [ψ̇_FL, δ̇_L] (q̇ = N η over the restricted coordinates).

    The rows of :func:`full_null_basis` but δ_R's, on Q. There the front-right wheel does
    not slip sideways either, so it spins at the speed of its contact point over R_w:
    ψ̇_FR = ψ̇_FL √((cos δ_L + (2c/L) sin δ_L)² + sin² δ_L).

    Returns
    -------
    sympy.Matrix
        7×2 matrix; verified by the core (A N ≡ 0).
    """
    _, _, rear_right = _front_left_speed_factors()
    front_right = sp.sqrt(rear_right**2 + sp.sin(delta_L) ** 2)
    columns = _null_columns(heading_of(psi_RL, psi_RR), front_right, 0)
    return columns.extract([0, 1, 3, 5, 6, 7, 8], [0, 1])


def car_system(parameters: CarParameters | Mapping[str, float] | None = None) -> ConstrainedSystem:
    """The unrestricted car, Â q̂̇ = 0 with the rows of :func:`constraint_rows`.

    Parameters
    ----------
    parameters : CarParameters or Mapping[str, float], optional
        Parameters, or field names and values (default: :data:`DEFAULT_PARAMETERS`).

    Returns
    -------
    ConstrainedSystem
        n̂ = 9, r = 7, s = 4.
    """
    return ConstrainedSystem(
        FULL_COORDINATES,
        velocities=FULL_VELOCITIES,
        kinetic_energy=kinetic_energy(),
        constraints=constraint_rows(),
        inputs=input_matrix(),
        parameters=car_parameters(parameters).symbol_values(),
        name="car (Ackermann, rear-wheel drive)",
        input_names=TORQUE_NAMES,
        coordinate_ranges={delta_L: STEERING_RANGE, delta_R: STEERING_RANGE},
    )


def car(
    parameters: CarParameters | Mapping[str, float] | None = None, *, look_ahead: bool = True
) -> ReducedSystem:
    """The reduced car, η = [ψ̇_FL, δ̇_L], both holonomic constraints detected.

    Parameters
    ----------
    parameters : CarParameters or Mapping[str, float], optional
        Parameters, or field names and values (default: :data:`DEFAULT_PARAMETERS`).
    look_ahead : bool, optional
        Give the look-ahead output (:func:`look_ahead_output`); ``False`` reduces the
        system without an output.

    Returns
    -------
    ReducedSystem
        ``car().numeric()`` compiles it.
    """
    return reduce_system(
        car_system(parameters),
        full_null_basis=full_null_basis(),
        inclusion=(RESTRICTED_COORDINATES, inclusion_map()),
        null_basis=quasi_velocity_basis(),
        quasi_velocities=[BODY.velocity(psi_FL), BODY.velocity(delta_L)],
        output=list(look_ahead_output()) if look_ahead else None,
    )
