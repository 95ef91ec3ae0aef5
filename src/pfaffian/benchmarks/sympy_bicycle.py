"""The Whipple bicycle as sympy's own test suite builds it for ``KanesMethod``.

The construction of ``sympy/physics/mechanics/tests/test_kane3.py`` (sympy 1.14, BSD
licence; itself ported from Autolev), kept with its names so that it can be compared line by
line: four coordinates (yaw q1, roll q2, pitch q4, steer q5 — the contact positions and the
wheel angles are ignorable and not introduced), six generalized speeds (yaw, roll, rear wheel,
pitch, steer and front wheel rates u1 … u6, the two wheel rates without coordinates), the rear
wheel's rolling built into the kinematics (its contact point has zero velocity), the front
contact's three velocity constraints with u1, u4, u6 dependent, and the front contact's
height as the configuration constraint with q4 dependent. The numbers are sympy's conversion
of Table 1 of Meijaard et al. (2007) to this geometry.

:func:`kane_bicycle` returns the pieces as keyword arguments of
:func:`pfaffian.interop.kane_mechanics.from_kane`, the same arguments sympy's test gives
``KanesMethod``.
"""

from __future__ import annotations

from typing import Any

import sympy as sp
from sympy.physics.mechanics import Point, ReferenceFrame, RigidBody, dot, dynamicsymbols, inertia

#: Rear and front wheel radii of Table 1, m (the rear wheel rate at speed v is v / r_R).
REAR_RADIUS = 0.3
FRONT_RADIUS = 0.35


def _parameters(symbols: dict[str, sp.Symbol]) -> dict[sp.Symbol, float]:
    """sympy's ``val_dict`` of test_kane3.py: Table 1 in the test's geometry (SI units)."""
    rad_front, rad_rear = FRONT_RADIUS, REAR_RADIUS
    hta = sp.pi / 2 - sp.pi / 10
    trail = 0.08
    rake = -(trail * sp.sin(hta) - rad_front * sp.cos(hta))
    wheelbase = 1.02
    frame_cg_x, frame_cg_z = 0.3, 0.9
    fork_cg_x, fork_cg_z = 0.9, 0.7
    frame_length = wheelbase * sp.sin(hta) - (rake - (rad_front - rad_rear) * sp.cos(hta))
    frame_cg_norm = (frame_cg_z - rad_rear - (frame_cg_x / sp.sin(hta)) * sp.cos(hta)) * sp.sin(hta)
    frame_cg_par = frame_cg_x / sp.sin(hta) + (
        frame_cg_z - rad_rear - frame_cg_x / sp.sin(hta) * sp.cos(hta)
    ) * sp.cos(hta)
    tempa = fork_cg_z - rad_front
    tempb = wheelbase - fork_cg_x
    tempc = sp.sqrt(tempa**2 + tempb**2)
    fork_length = wheelbase * sp.cos(hta) - (rad_front - rad_rear) * sp.sin(hta)
    fork_cg_norm = rake + tempc * sp.sin(sp.pi / 2 - hta - sp.acos(tempa / tempc))
    fork_cg_par = tempc * sp.cos((sp.pi / 2 - hta) - sp.acos(tempa / tempc)) - fork_length
    values = {
        "WFrad": rad_front, "WRrad": rad_rear, "htangle": hta, "forkoffset": rake,
        "forklength": fork_length, "framelength": frame_length, "forkcg1": fork_cg_par,
        "forkcg3": fork_cg_norm, "framecg1": frame_cg_norm, "framecg3": frame_cg_par,
        "Iwr11": 0.0603, "Iwr22": 0.12, "Iwf11": 0.1405, "Iwf22": 0.28,
        "Ifork11": 0.05892, "Ifork22": 0.06, "Ifork33": 0.00708, "Ifork31": 0.00756,
        "Iframe11": 9.2, "Iframe22": 11, "Iframe33": 2.8, "Iframe31": -2.4,
        "mfork": 4, "mframe": 85, "mwf": 3, "mwr": 2, "g": 9.81,
    }  # fmt: skip
    return {symbols[k]: float(sp.N(v, 17)) for k, v in values.items()}


def kane_bicycle() -> dict[str, Any]:
    """The bicycle of sympy's test_kane3.py, as ``KanesMethod`` receives it.

    Returns
    -------
    dict
        ``frame``, ``bodies``, ``loads``, ``q_ind``, ``q_dependent``,
        ``configuration_constraints``, ``u_ind``, ``u_dependent``, ``velocity_constraints``,
        ``kd_eqs`` and ``parameters`` (symbol → value, SI units).
    """
    q1, q2, q4, q5 = dynamicsymbols("q1 q2 q4 q5")
    q1d, q2d, q4d, q5d = dynamicsymbols("q1 q2 q4 q5", 1)
    u1, u2, u3, u4, u5, u6 = dynamicsymbols("u1 u2 u3 u4 u5 u6")
    names = (
        "WFrad WRrad htangle forkoffset forklength framelength forkcg1 forkcg3 framecg1 "
        "framecg3 Iwr11 Iwr22 Iwf11 Iwf22 Iframe11 Iframe22 Iframe33 Iframe31 Ifork11 "
        "Ifork22 Ifork33 Ifork31 g mframe mfork mwf mwr"
    ).split()
    s = {name: sp.Symbol(name) for name in names}

    N = ReferenceFrame("N")
    Y = N.orientnew("Y", "Axis", [q1, N.z])
    R = Y.orientnew("R", "Axis", [q2, Y.x])
    Frame = R.orientnew("Frame", "Axis", [q4 + s["htangle"], R.y])
    WR = ReferenceFrame("WR")
    TempFrame = Frame.orientnew("TempFrame", "Axis", [-s["htangle"], Frame.y])
    Fork = Frame.orientnew("Fork", "Axis", [q5, Frame.x])
    TempFork = Fork.orientnew("TempFork", "Axis", [-s["htangle"], Fork.y])
    WF = ReferenceFrame("WF")

    WR_cont = Point("WR_cont")
    WR_mc = WR_cont.locatenew("WR_mc", s["WRrad"] * R.z)
    Steer = WR_mc.locatenew("Steer", s["framelength"] * Frame.z)
    Frame_mc = WR_mc.locatenew("Frame_mc", -s["framecg1"] * Frame.x + s["framecg3"] * Frame.z)
    Fork_mc = Steer.locatenew("Fork_mc", -s["forkcg1"] * Fork.x + s["forkcg3"] * Fork.z)
    WF_mc = Steer.locatenew("WF_mc", s["forklength"] * Fork.x + s["forkoffset"] * Fork.z)
    WF_cont = WF_mc.locatenew("WF_cont", s["WFrad"] * (dot(Fork.y, Y.z) * Fork.y - Y.z).normalize())

    Y.set_ang_vel(N, u1 * Y.z)
    R.set_ang_vel(Y, u2 * R.x)
    WR.set_ang_vel(Frame, u3 * Frame.y)
    Frame.set_ang_vel(R, u4 * Frame.y)
    Fork.set_ang_vel(Frame, u5 * Fork.x)
    WF.set_ang_vel(Fork, u6 * Fork.y)

    WR_cont.set_vel(N, 0)
    WR_mc.v2pt_theory(WR_cont, N, WR)
    Steer.v2pt_theory(WR_mc, N, Frame)
    Frame_mc.v2pt_theory(WR_mc, N, Frame)
    Fork_mc.v2pt_theory(Steer, N, Fork)
    WF_mc.v2pt_theory(Steer, N, Fork)
    WF_cont.v2pt_theory(WF_mc, N, WF)

    Frame_I = (inertia(TempFrame, s["Iframe11"], s["Iframe22"], s["Iframe33"], 0, 0,
                       s["Iframe31"]), Frame_mc)  # fmt: skip
    Fork_I = (inertia(TempFork, s["Ifork11"], s["Ifork22"], s["Ifork33"], 0, 0, s["Ifork31"]),
              Fork_mc)  # fmt: skip
    WR_I = (inertia(Frame, s["Iwr11"], s["Iwr22"], s["Iwr11"]), WR_mc)
    WF_I = (inertia(Fork, s["Iwf11"], s["Iwf22"], s["Iwf11"]), WF_mc)
    bodies = [
        RigidBody("BodyFrame", Frame_mc, Frame, s["mframe"], Frame_I),
        RigidBody("BodyFork", Fork_mc, Fork, s["mfork"], Fork_I),
        RigidBody("BodyWR", WR_mc, WR, s["mwr"], WR_I),
        RigidBody("BodyWF", WF_mc, WF, s["mwf"], WF_I),
    ]
    g = s["g"]
    loads = [
        (Frame_mc, -s["mframe"] * g * Y.z),
        (Fork_mc, -s["mfork"] * g * Y.z),
        (WF_mc, -s["mwf"] * g * Y.z),
        (WR_mc, -s["mwr"] * g * Y.z),
    ]
    return {
        "frame": N,
        "bodies": bodies,
        "loads": loads,
        "q_ind": [q1, q2, q5],
        "q_dependent": [q4],
        "configuration_constraints": [WF_cont.pos_from(WR_cont) & Y.z],
        "u_ind": [u2, u3, u5],
        "u_dependent": [u1, u4, u6],
        "velocity_constraints": [WF_cont.vel(N) & Y.x, WF_cont.vel(N) & Y.y, WF_cont.vel(N) & Y.z],
        "kd_eqs": [q1d - u1, q2d - u2, q4d - u4, q5d - u5],
        "parameters": _parameters(s),
    }
