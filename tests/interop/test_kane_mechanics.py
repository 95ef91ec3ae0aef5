"""Models prepared for sympy's KanesMethod, reduced by the core (interop.kane_mechanics).

Three constructions from sympy's own test suite, each against an independent value:
the Whipple bicycle of test_kane3.py against Meijaard et al. (2007) Table 2 and against the
linear model sympy's test prints; the rolling disc of test_kane2.py (dependent coordinate,
dependent and auxiliary speeds) against the closed-form eigenvalues of upright rolling; and
Kane & Levinson's cart against the book's generalized inertia forces.
"""

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import (
    KanesMethod,
    Point,
    ReferenceFrame,
    RigidBody,
    cross,
    dot,
    dynamicsymbols,
    inertia,
)

from pfaffian.analysis.linearization import linearize
from pfaffian.benchmarks.kane_cart import cart_agreement, cart_model
from pfaffian.benchmarks.rolling_disk import closed_form_eigenvalues
from pfaffian.benchmarks.sympy_bicycle import REAR_RADIUS, kane_bicycle
from pfaffian.benchmarks.whipple import TABLE_2, match_eigenvalues
from pfaffian.errors import ValidationError
from pfaffian.interop.kane_mechanics import from_kane


@pytest.fixture(scope="module")
def bicycle():
    return from_kane(**kane_bicycle())


def _upright(model, speed):
    x0 = np.zeros(len(model.state))
    x0[model.n + 1] = (
        speed / REAR_RADIUS
    )  # u3, the rear wheel rate (state [q1, q2, q5, u2, u3, u5])
    return x0


def test_sympy_bicycle_reproduces_table_2(bicycle):
    assert [str(s) for s in bicycle.state] == ["q1", "q2", "q5", "u2", "u3", "u5"]
    assert bicycle.kane_form  # a KaneSystem, or its record when restored from the cache
    assert bicycle.system.n_speeds == 6 and bicycle.system.n_coordinates == 4
    for speed, published in TABLE_2.items():
        lin = linearize(bicycle, _upright(bicycle, speed), keep=["q2", "q5", "u2", "u5"])
        assert match_eigenvalues(lin.eigenvalues(), np.array(published)) < 1e-10, speed


def test_sympy_bicycle_matches_the_linear_model_printed_in_sympys_test(bicycle):
    # test_kane3.py's "Res": the linearized state matrix over [q2, q5, u2, u5] at speed v
    def printed(v):
        return np.array([
            [0, 0, 1.0, 0],
            [0, 0, 0, 1.0],
            [9.48977444677355, -0.891197738059089 * v**2 - 0.571523173729245,
             -0.105522449805691 * v, -0.330515398992311 * v],
            [11.7194768719633, -1.97171508499972 * v**2 + 30.9087533932407,
             3.67680523332152 * v, -3.08486552743311 * v],
        ])  # fmt: skip

    for speed in (0.0, 2.0, 5.0):
        lin = linearize(bicycle, _upright(bicycle, speed), keep=["q2", "q5", "u2", "u5"])
        assert np.max(np.abs(lin.A - printed(speed))) < 1e-11, speed


def test_sympy_bicycle_keeps_the_front_wheel_on_the_ground(bicycle):
    q_hat = bicycle.full_coordinates(np.array([0.3, 0.2, -0.4]))
    assert abs(bicycle._phi(q_hat)[0, 0]) < 1e-13
    closure = bicycle.verify_classification(samples=2)
    assert closure.dimensions == (3, 3)


def _kane_disc(parameters):
    """sympy's test_kane2.py rolling disc: q3 and u3…u5 dependent, ua auxiliary."""
    t = dynamicsymbols._t
    r, m, g, I, J = sp.symbols("r m g I J")
    Fx, Fy, Fz = sp.symbols("Fx Fy Fz")
    q = dynamicsymbols("q:4")
    qd = [qi.diff(t) for qi in q]
    u = dynamicsymbols("u:6")
    ua = dynamicsymbols("ua:3")
    N = ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q[0], N.z])
    B = A.orientnew("B", "Axis", [q[1], A.x])
    C = B.orientnew("C", "Axis", [q[2], B.y])
    C.set_ang_vel(N, u[0] * B.x + u[1] * B.y + u[2] * B.z)
    C.set_ang_acc(N, C.ang_vel_in(N).diff(t, B) + cross(B.ang_vel_in(N), C.ang_vel_in(N)))
    P = Point("P")
    P.set_vel(N, ua[0] * A.x + ua[1] * A.y + ua[2] * A.z)
    O = P.locatenew("O", q[3] * A.z + r * sp.sin(q[1]) * A.y)
    O.set_vel(N, u[3] * A.x + u[4] * A.y + u[5] * A.z)
    O.set_acc(N, O.vel(N).diff(t, A) + cross(A.ang_vel_in(N), O.vel(N)))
    w_c_n_qd = qd[0] * A.z + qd[1] * B.x + qd[2] * B.y
    v_o_n_qd = O.pos_from(P).diff(t, A) + cross(A.ang_vel_in(N), O.pos_from(P))
    kindiffs = [dot(w_c_n_qd - C.ang_vel_in(N), uv) for uv in B] + [dot(v_o_n_qd - O.vel(N), A.z)]
    f_c = [dot(-r * B.z, A.z) - q[3]]
    f_v = [
        dot(O.vel(N) - (P.vel(N) + cross(C.ang_vel_in(N), O.pos_from(P))), ai).expand() for ai in A
    ]
    disc = RigidBody("disc", O, C, m, (inertia(B, I, J, I), O))
    values = {r: parameters["R"], m: parameters["m"], g: parameters["g"],
              I: parameters["I_1"], J: parameters["I_3"], Fx: 0.0, Fy: 0.0, Fz: 0.0}  # fmt: skip
    return {
        "frame": N,
        "bodies": [disc],
        "loads": [(O, m * g * A.z), (P, Fx * A.x + Fy * A.y + Fz * A.z)],
        "q_ind": q[:3],
        "u_ind": u[:3],
        "kd_eqs": kindiffs,
        "q_dependent": q[3:],
        "configuration_constraints": f_c,
        "u_dependent": u[3:],
        "velocity_constraints": f_v,
        "u_auxiliary": ua,
        "parameters": values,
    }


def test_kane_form_rolling_disc_matches_the_closed_form():
    from pfaffian.benchmarks.rolling_disk import PARAMETERS

    disc = from_kane(**_kane_disc({str(k): v for k, v in PARAMETERS.items()}))
    assert [str(s) for s in disc.state] == ["q0", "q1", "q2", "u0", "u1", "u2"]
    # the dependent q3 = −r cos(lean) is solved by Newton's method
    q_hat = disc.full_coordinates(np.array([0.3, 0.25, 1.0]))
    assert q_hat[3] == pytest.approx(-0.4 * np.cos(0.25), abs=1e-14)
    for spin in (0.0, 3.0, 12.0):
        x0 = np.zeros(6)
        x0[4] = spin
        lin = linearize(disc, x0, keep=["q1", "u0", "u2"])
        assert match_eigenvalues(lin.eigenvalues(), closed_form_eigenvalues(spin)) < 1e-12


def test_kane_form_rolling_disc_conserves_energy():
    from pfaffian.benchmarks.rolling_disk import PARAMETERS

    p = {str(k): v for k, v in PARAMETERS.items()}
    disc = from_kane(**_kane_disc(p))

    def energy(x):
        q_hat = disc.full_coordinates(x[:3])
        M_r = disc.reduced_terms(q_hat, x[3:])[0]
        height = -q_hat[3]  # the centre is −q3 above the ground (A.z points down)
        return 0.5 * x[3:] @ M_r @ x[3:] + p["m"] * p["g"] * height

    x = np.array([0.0, 0.2, 0.0, 0.3, 6.0, -0.4])
    start, dt = energy(x), 1e-3
    for _ in range(500):  # RK4, 0.5 s
        k1 = disc.rates(x)
        k2 = disc.rates(x + dt / 2 * k1)
        k3 = disc.rates(x + dt / 2 * k2)
        k4 = disc.rates(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert abs(energy(x) - start) < 1e-9 * abs(start)


def test_cart_matches_kane_and_levinson():
    errors = cart_agreement(points=8)
    assert errors["M_r"] < 1e-13 and errors["C_r eta + g_r"] < 1e-12 and errors["B_r"] < 1e-14


def test_cart_agrees_with_sympys_kanes_method_with_dependent_speeds():
    # an independent route: sympy eliminates u4, u5 symbolically
    model = cart_model()
    values = model["parameters"]
    kane = KanesMethod(
        model["frame"], q_ind=model["q_ind"], u_ind=model["u_ind"], kd_eqs=model["kd_eqs"],
        u_dependent=model["u_dependent"], velocity_constraints=model["velocity_constraints"],
        u_auxiliary=model["u_auxiliary"],
    )  # fmt: skip
    kane.kanes_equations(model["bodies"], model["loads"])
    ours = from_kane(**model)
    q1, q2, q3 = model["q_ind"]
    u1, u2 = model["u_ind"]
    Q2, Q3 = model["inputs"]
    (u3,) = model["u_auxiliary"]
    point = {q1: 0.4, q2: -0.2, q3: 1.1, u1: 0.7, u2: -1.3, Q2: 0.5, Q3: -2.0, u3: 0}
    point = {u3.diff(): 0, **point}
    M = np.array(kane.mass_matrix.xreplace(point).xreplace(values), dtype=float)
    forcing = np.array(kane.forcing.xreplace(point).xreplace(values), dtype=float)[:, 0]
    accelerations = np.linalg.solve(M, forcing)[:2]  # u̇1, u̇2 (then u̇4, u̇5)
    x = np.array([0.4, -0.2, 1.1, 0.7, -1.3])
    assert ours.rates(x, np.array([0.5, -2.0]))[3:] == pytest.approx(accelerations, abs=1e-12)


def _small(**changes):
    th, w_z, v, w = dynamicsymbols("theta omega v w")
    m, I_c, c, F = sp.symbols("m I_c c F")
    N = ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (th, N.z))
    B.set_ang_vel(N, w_z * N.z)
    P = Point("P")
    P.set_vel(N, v * B.x + w * B.y)
    body = RigidBody("body", P, B, m, (inertia(B, 0, 0, I_c), P))
    options = {
        "frame": N, "bodies": [body], "loads": [(P, F * B.x)], "q_ind": [th],
        "u_ind": [w_z, v], "kd_eqs": [th.diff() - w_z], "u_dependent": [w],
        "velocity_constraints": [P.vel(N).dot(B.y)], "inputs": [F],
        "parameters": {m: 2.0, I_c: 0.3, c: 0.1},
    }  # fmt: skip
    options.update(changes)
    return options, (th, w_z, v, w, m, I_c, c, F, N, B, P)


def test_knife_edge_is_a_speed_without_coordinate():
    options, _ = _small(inputs=[], loads=[])
    model = from_kane(**options)
    assert model.n == 1 and model.n_eta == 2 and model.n_inputs == 0
    # free motion of a knife edge with its mass centre on the blade: ω and v constant
    assert model.rates(np.array([0.3, 0.5, 1.2])) == pytest.approx([0.5, 0.0, 0.0], abs=1e-15)


@pytest.mark.parametrize(
    ("field", "change"),
    [
        ("velocity_constraints", lambda s: {"velocity_constraints": []}),
        ("velocity_constraints[0]", lambda s: {"velocity_constraints": [s[3] ** 2 - s[2] * s[3]]}),
        ("kd_eqs", lambda s: {"kd_eqs": []}),
        ("kd_eqs[0]", lambda s: {"kd_eqs": [s[0].diff() - s[1] - 1]}),
        ("configuration_constraints", lambda s: {"configuration_constraints": [s[0]]}),
        ("velocity_forces", lambda s: {"loads": [(s[10], -s[6] * s[2] * s[9].x)], "inputs": []}),
        ("parameters", lambda s: {"parameters": {sp.Symbol("theta", real=True): 1.0}}),
        ("mass_matrix", lambda s: {"parameters": {s[4]: 2.0}}),
        ("u_ind", lambda s: {"u_ind": [s[1], s[1]]}),
        ("frame", lambda s: {"frame": "N"}),
    ],
)
def test_errors_name_the_argument(field, change):
    options, symbols = _small()
    options.update(change(symbols))
    with pytest.raises(ValidationError) as error:
        from_kane(**options)
    assert error.value.field == field


def test_from_mechanics_points_kane_style_speeds_to_from_kane():
    from pfaffian.interop.sympy_mechanics import from_mechanics

    options, symbols = _small()
    th, w_z, v, w, N = symbols[0], symbols[1], symbols[2], symbols[3], symbols[8]
    with pytest.raises(ValidationError) as error:
        from_mechanics(
            [th], N, options["bodies"], speeds=[w_z, v, w], kinematic_equations=[th.diff() - w_z],
            input_directions=sp.zeros(1, 0), parameters=options["parameters"],
        )  # fmt: skip
    assert error.value.field == "speeds" and "from_kane" in str(error.value)


def test_a_configuration_constraint_the_velocities_do_not_keep_is_named():
    from pfaffian.benchmarks.rolling_disk import PARAMETERS

    options = _kane_disc({str(k): v for k, v in PARAMETERS.items()})
    (f_c,) = options["configuration_constraints"]
    q3 = options["q_dependent"][0]
    options["configuration_constraints"] = [f_c + 2 * q3]  # q3 = +r cos(lean): wrong side
    with pytest.raises(ValidationError) as error:
        from_kane(**options)
    assert error.value.field == "configuration_constraints"
    assert "admissible velocities" in str(error.value)
