"""The sleigh and the differential drive written with sympy.physics.mechanics (issue 8).

Each vehicle is built from frames, points, rigid bodies, velocity constraints of material
points and torques/forces, without writing T, Â or B̂ by hand; M̂, Â, B̂, the
classification and the reduction (M_r, C_r, B_r, F) must agree exactly (sympy simplifies
the differences to zero) with the hand-written models of pfaffian.models.
"""

import pytest
import sympy as sp
from sympy.physics.mechanics import (
    Force,
    Point,
    ReferenceFrame,
    RigidBody,
    Torque,
    dynamicsymbols,
    inertia,
)

from pfaffian.errors import ValidationError
from pfaffian.interop.sympy_mechanics import from_mechanics, plain_symbols
from pfaffian.mechanics import reduce_system
from pfaffian.models import chaplygin_sleigh as cs
from pfaffian.models import differential_drive as dd


def assert_same(ours, theirs):
    difference = (sp.Matrix(ours) - sp.Matrix(theirs)).applyfunc(sp.simplify)
    assert difference.is_zero_matrix, difference


class Sleigh:
    """Knife edge at P = (x, y), body frame B at heading θ, center of mass a ahead of P."""

    def __init__(self):
        self.q = dynamicsymbols("x y theta")
        x, y, th = self.q
        self.F, self.T = sp.symbols("F T")
        self.N = N = ReferenceFrame("N")
        self.B = B = N.orientnew("B", "Axis", (th, N.z))
        O = Point("O")
        O.set_vel(N, 0)
        self.P = P = O.locatenew("P", x * N.x + y * N.y)
        P.set_vel(N, P.pos_from(O).dt(N))
        self.G = G = P.locatenew("G", cs.a * B.x)
        G.v2pt_theory(P, N, B)
        self.body = RigidBody("sleigh", G, B, cs.m, (inertia(B, 0, 0, cs.I_c), G))

    def system(self, **changes):
        options = dict(
            velocity_constraints=[self.P.vel(self.N).dot(self.B.y)],  # no sideslip of P
            loads=[Force(self.P, self.F * self.B.x), Torque(self.B, self.T * self.N.z)],
            inputs=[self.F, self.T],
            parameters=cs.chaplygin_sleigh_system().parameters,
            name="Chaplygin sleigh",
            coordinate_ranges={self.q[2]: (-3.1, 3.1)},
        )
        options.update(changes)
        return from_mechanics(self.q, self.N, [self.body], **options)


def drive_from_mechanics():
    """Chassis + two massless wheels spinning about the axle B.y; motors between them.

    The rolling constraints say that the wheel's material contact point K (a radius R below
    the hub) has no forward velocity; the axle midpoint P has no lateral velocity.
    """
    x, y, th, phi_L, phi_R = q = dynamicsymbols("x y theta phi_L phi_R")
    tau_L, tau_R = sp.symbols("tau_L tau_R")
    N = ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (th, N.z))
    W_L = B.orientnew("W_L", "Axis", (phi_L, B.y))
    W_R = B.orientnew("W_R", "Axis", (phi_R, B.y))
    O = Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", x * N.x + y * N.y)
    P.set_vel(N, P.pos_from(O).dt(N))
    G = P.locatenew("G", dd.d * B.x)
    G.v2pt_theory(P, N, B)
    contacts = []
    wheels = []
    for side, W, offset in (("L", W_L, dd.c), ("R", W_R, -dd.c)):
        hub = P.locatenew(f"C_{side}", offset * B.y)
        hub.v2pt_theory(P, N, B)
        contact = hub.locatenew(f"K_{side}", -dd.R * B.z)
        contact.v2pt_theory(hub, N, W)
        contacts.append(contact)
        wheels.append(RigidBody(f"wheel_{side}", hub, W, 0, (inertia(W, 0, dd.I_w, 0), hub)))
    chassis = RigidBody("chassis", G, B, dd.m, (inertia(B, 0, 0, dd.I_z), G))
    system = from_mechanics(
        q,
        N,
        [chassis, *wheels],
        velocity_constraints=[
            P.vel(N).dot(B.y),
            contacts[0].vel(N).dot(B.x),
            contacts[1].vel(N).dot(B.x),
        ],
        loads=[
            Torque(W_L, tau_L * B.y),
            Torque(B, -tau_L * B.y),  # the motor's reaction on the chassis
            Torque(W_R, tau_R * B.y),
            Torque(B, -tau_R * B.y),
        ],
        inputs=[tau_L, tau_R],
        parameters=dd.differential_drive_system().parameters,
        name="differential drive",
    )
    look_ahead = plain_symbols([x + dd.l * sp.cos(th), y + dd.l * sp.sin(th)], q)
    return system, look_ahead


@pytest.fixture(scope="module")
def sleigh():
    return Sleigh()


def test_sleigh_description_agrees(sleigh):
    ours, hand = sleigh.system(), cs.chaplygin_sleigh_system()
    assert ours.coordinates == hand.coordinates and ours.velocities == hand.velocities
    assert_same(ours.mass_matrix, hand.mass_matrix)
    assert_same(ours.constraints, hand.constraints)
    assert_same(ours.inputs, hand.inputs)
    assert ours.input_names == ("F", "T")
    assert ours.potential_forces.is_zero_matrix


def test_sleigh_reduction_agrees(sleigh):
    th = cs.theta
    N = sp.Matrix([[sp.cos(th), 0], [sp.sin(th), 0], [0, 1]])
    ours = reduce_system(sleigh.system(), null_basis=N, output=list(cs.look_ahead_output()))
    hand = cs.chaplygin_sleigh()
    for name in ("M_r", "C_r", "g_r", "B_r", "F", "w"):
        assert_same(getattr(ours, name), getattr(hand, name))
    a, b = ours.verify(), hand.verify()
    assert (a.closure_dimension, a.p, a.m) == (b.closure_dimension, b.p, b.m) == (3, 0, 1)


def test_drive_description_and_reduction_agree(hand_drive):
    system, look_ahead = drive_from_mechanics()
    hand = dd.differential_drive_system()
    for name in ("mass_matrix", "constraints", "inputs"):
        assert_same(getattr(system, name), getattr(hand, name))
    velocity = dict(zip(system.coordinates, system.velocities, strict=True))
    ours = reduce_system(
        system,
        eliminate=[dd.theta],
        quasi_velocities=[velocity[dd.phi_L], velocity[dd.phi_R]],
        output=list(look_ahead),
    )
    reference = hand_drive
    for name in ("N", "M_r", "C_r", "B_r", "F", "w"):
        assert_same(getattr(ours, name), getattr(reference, name))
    a, b = ours.verify(), reference.verify()
    assert (a.closure_dimension, a.p, a.m) == (b.closure_dimension, b.p, b.m) == (4, 1, 2)
    assert a.restricted_coordinates == b.restricted_coordinates
    # the detected holonomic constraint is the same function (up to sign) of the angles
    ours_h, hand_h = a.holonomic[0].function, b.holonomic[0].function
    assert sp.simplify(ours_h - hand_h) == 0 or sp.simplify(ours_h + hand_h) == 0


def test_generalized_speeds_with_kinematic_equations(sleigh):
    """Velocities written in body-frame speeds u(t) (Kane's style) give the same system."""
    x, y, th = sleigh.q
    u1, u2, u3 = u = dynamicsymbols("u1 u2 u3")
    N, B = sleigh.N, sleigh.B
    frame = ReferenceFrame("B_u")
    frame.orient_axis(N, N.z, th)
    frame.set_ang_vel(N, u3 * N.z)
    O = Point("O_u")
    O.set_vel(N, 0)
    P = O.locatenew("P_u", x * N.x + y * N.y)
    P.set_vel(N, u1 * frame.x + u2 * frame.y)
    G = P.locatenew("G_u", cs.a * frame.x)
    G.v2pt_theory(P, N, frame)
    body = RigidBody("sleigh_u", G, frame, cs.m, (inertia(frame, 0, 0, cs.I_c), G))
    rates = [s.diff() for s in sleigh.q]
    kd = [
        u1 - (rates[0] * sp.cos(th) + rates[1] * sp.sin(th)),
        u2 - (-rates[0] * sp.sin(th) + rates[1] * sp.cos(th)),
        u3 - rates[2],
    ]
    ours = from_mechanics(
        sleigh.q,
        N,
        [body],
        velocity_constraints=[u2],
        loads=[Force(P, sleigh.F * frame.x), Torque(frame, sleigh.T * N.z)],
        inputs=[sleigh.F, sleigh.T],
        speeds=u,
        kinematic_equations=kd,
        parameters=cs.chaplygin_sleigh_system().parameters,
    )
    hand = cs.chaplygin_sleigh_system()
    for name in ("mass_matrix", "constraints", "inputs"):
        assert_same(getattr(ours, name), getattr(hand, name))
    del B


def test_position_loads_become_potential_forces(sleigh):
    """A constant in-plane pull −m g N.y on G (a sleigh on an incline) is ĝ = ∂V/∂q̂."""
    g = sp.Symbol("g", positive=True)
    parameters = {**cs.chaplygin_sleigh_system().parameters, g: 9.81}
    pull = Force(sleigh.G, -cs.m * g * sleigh.N.y)
    with_loads = sleigh.system(
        loads=[
            pull,
            Force(sleigh.P, sleigh.F * sleigh.B.x),
            Torque(sleigh.B, sleigh.T * sleigh.N.z),
        ],
        parameters=parameters,
    )
    _, y, th = sleigh.q
    with_potential = sleigh.system(
        potential=cs.m * g * (y + cs.a * sp.sin(th)), parameters=parameters
    )
    assert with_loads.potential is None
    assert_same(with_loads.potential_forces, with_potential.potential_forces)
    assert_same(with_potential.potential_forces, [0, cs.m * g, cs.m * g * cs.a * sp.cos(cs.theta)])


def test_disturbances_and_given_input_directions(sleigh):
    d = sp.Symbol("d")
    system = sleigh.system(
        loads=[
            Force(sleigh.P, sleigh.F * sleigh.B.x),
            Torque(sleigh.B, (sleigh.T + d) * sleigh.N.z),
        ],
        disturbances=[d],
    )
    assert_same(system.disturbance_directions, [0, 0, 1])
    th = sleigh.q[2]
    given = sleigh.system(
        loads=[],
        inputs=[],
        input_directions=[[sp.cos(th), 0], [sp.sin(th), 0], [0, 1]],
        input_names=("F", "T"),
    )
    assert_same(given.inputs, cs.chaplygin_sleigh_system().inputs)


def test_plain_symbols(sleigh):
    x, _, th = sleigh.q
    assert plain_symbols(x + th.diff(), sleigh.q) == cs.x + sp.Symbol("theta_dot", real=True)
    with pytest.raises(ValidationError) as info:
        plain_symbols(dynamicsymbols("z"), sleigh.q)
    assert info.value.field == "expression"


# ----------------------------------------------------------------------------- error paths
def _errors(sleigh):
    x, y, th = sleigh.q
    xd, yd = x.diff(), y.diff()
    k, z = sp.Symbol("k"), dynamicsymbols("z")
    t = dynamicsymbols._t
    lonely = Point("lonely")
    stray = Point("stray")  # no velocity defined in N
    body = RigidBody("stray_body", stray, sleigh.B, cs.m, (inertia(sleigh.B, 0, 0, 1), stray))
    F, T = sleigh.F, sleigh.T
    thrust = Force(sleigh.P, F * sleigh.B.x)
    return {
        "nonlinear": (dict(velocity_constraints=[xd**2 - yd**2]), "velocity_constraints[0]"),
        "affine": (dict(velocity_constraints=[xd + 1]), "velocity_constraints[0]"),
        "second": (
            dict(velocity_constraints=[xd, sp.sin(th) * xd * yd]),
            "velocity_constraints[1]",
        ),
        "unknown symbol": (dict(velocity_constraints=[k * xd]), "velocity_constraints[0]"),
        "unknown function": (dict(velocity_constraints=[z.diff()]), "velocity_constraints[0]"),
        "acceleration": (dict(velocity_constraints=[xd.diff()]), "velocity_constraints[0]"),
        "time": (dict(velocity_constraints=[t * xd]), "velocity_constraints[0]"),
        "no velocity": (dict(velocity_constraints=[sp.sin(th)]), "velocity_constraints[0]"),
        "not an expression": (dict(velocity_constraints=["x +"]), "velocity_constraints[0]"),
        "load not linear": (
            dict(loads=[Force(sleigh.P, F**2 * sleigh.B.x), Torque(sleigh.B, T * sleigh.N.z)]),
            "loads",
        ),
        "damping": (dict(loads=[thrust, Torque(sleigh.B, (T - th.diff()) * sleigh.N.z)]), "loads"),
        "velocity direction": (
            dict(loads=[thrust, Torque(sleigh.B, T * th.diff() * sleigh.N.z)]),
            "loads",
        ),
        "undefined velocity": (dict(loads=[Force(lonely, F * sleigh.N.x)]), "loads[0]"),
        "not a load": (dict(loads=[thrust, "push"]), "loads[1]"),
        "bad tuple": (dict(loads=[(sleigh.P, 3)]), "loads[0]"),
        "both inputs": (dict(input_directions=[[1], [0], [0]]), "inputs"),
        "no inputs": (dict(inputs=[]), "inputs"),
        "input is a parameter": (dict(inputs=[cs.m, T]), "inputs"),
        "input not a symbol": (dict(inputs=["F", T]), "inputs"),
        "clash": (dict(parameters={sp.Symbol("x_dot", real=True): 1.0}), "parameters"),
        "bad speeds": (dict(speeds=[x]), "speeds"),
        "kd without speeds": (dict(kinematic_equations=[xd]), "kinematic_equations"),
        "speeds without kd": (dict(speeds=dynamicsymbols("u1 u2 u3")), "kinematic_equations"),
        "singular kd": (
            dict(speeds=dynamicsymbols("u1 u2 u3"), kinematic_equations=[xd, yd, th.diff()]),
            "kinematic_equations",
        ),
        "explicit time": (dict(potential=t * x), "potential"),
        "core check": (dict(velocity_constraints=[xd, 2 * xd]), "constraints"),
        "bodies": (dict(bodies=[body]), "bodies"),
        "frame": (dict(frame="N"), "frame"),
        "coordinates": (dict(coordinates=[cs.x, cs.y, cs.theta]), "coordinates"),
    }


ERROR_CASES = sorted(_errors(Sleigh()))


@pytest.mark.parametrize("case", ERROR_CASES)
def test_errors_name_the_field(sleigh, case):
    changes, field = _errors(sleigh)[case]
    overrides = {k: changes.pop(k) for k in ("bodies", "frame", "coordinates") if k in changes}
    options = {
        "velocity_constraints": [sleigh.P.vel(sleigh.N).dot(sleigh.B.y)],
        "loads": [Force(sleigh.P, sleigh.F * sleigh.B.x), Torque(sleigh.B, sleigh.T * sleigh.N.z)],
        "inputs": [sleigh.F, sleigh.T],
        "parameters": cs.chaplygin_sleigh_system().parameters,
        **changes,
    }
    with pytest.raises(ValidationError) as info:
        from_mechanics(
            overrides.get("coordinates", sleigh.q),
            overrides.get("frame", sleigh.N),
            overrides.get("bodies", [sleigh.body]),
            **options,
        )
    assert info.value.field == field, str(info.value)
