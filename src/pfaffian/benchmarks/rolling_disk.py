"""Rolling disk: the upright rolling motion's eigenvalues against their closed form.

A thin disk (mass m, radius R, diametral and axial moments I₁, I₃ about its centre) rolls
without slipping on flat ground. Coordinates q̂ = [x, y, ψ, θ, φ]: the contact point (m),
heading, lean from the vertical and spin angle (rad); two Pfaffian rows (the horizontal
velocity of the disk's material point at the contact vanishes; its vertical velocity is
identically zero). No inputs: a passive system. Quasi-velocities η = [θ̇, ψ̇, φ̇].

Linearized about upright rolling at spin rate Ω (θ = 0, ψ̇ = 0, φ̇ = Ω), lean and yaw
rate obey (I₁ + mR²) θ̈ = mgR θ − (I₃ + mR²) Ω ψ̇ and I₁ ψ̈ = I₃ Ω θ̇ (e.g. Neĭmark &
Fufaev 1972, Ch. II), so the eigenvalues of (θ, θ̇, ψ̇) are 0 and ±√Λ with

    Λ = (m g R − I₃ (I₃ + m R²) Ω² / I₁) / (I₁ + m R²),

stable (purely imaginary) above Ω² = m g R I₁ / (I₃ (I₃ + m R²)), which is g / (3R) for a
uniform disk.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy as sp
from sympy.physics.mechanics import Point, ReferenceFrame, RigidBody, dynamicsymbols, inertia

from pfaffian.analysis.linearization import linearize
from pfaffian.benchmarks.whipple import match_eigenvalues
from pfaffian.mechanics import ConstrainedSystem
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.models.rigid_bodies import partial_velocity_mass_matrix, plain

NAMES = ("x", "y", "psi", "theta", "phi")
m, R, g, I1, I3 = sp.symbols("m R g I_1 I_3", positive=True)
#: A uniform disk: kg, m, m/s², kg·m².
PARAMETERS = {m: 2.0, R: 0.4, g: 9.81, I1: 2.0 * 0.4**2 / 4, I3: 2.0 * 0.4**2 / 2}


def rolling_disk_system() -> ConstrainedSystem:
    """The unrestricted rolling disk (5 coordinates, 2 rows, no inputs)."""
    q = dynamicsymbols(" ".join(NAMES))
    x, y, psi, theta, phi = q
    N = ReferenceFrame("N")
    yaw = N.orientnew("Yaw", "Axis", (psi, N.z))
    lean = yaw.orientnew("Lean", "Axis", (theta, yaw.x))
    disk = lean.orientnew("Disk", "Axis", (phi, lean.y))
    origin = Point("O")
    origin.set_vel(N, 0)
    centre = origin.locatenew("C", x * N.x + y * N.y + R * lean.z)
    centre.set_vel(N, centre.pos_from(origin).dt(N))
    touch = centre.locatenew("P", -R * lean.z)
    touch.v2pt_theory(centre, N, disk)
    body = RigidBody("disk", centre, disk, m, (inertia(lean, I1, I3, I1), centre))
    rows = sp.Matrix([plain(touch.vel(N).dot(yaw.x), q, NAMES),
                      plain(touch.vel(N).dot(yaw.y), q, NAMES)])  # fmt: skip
    velocities = [sp.Symbol(f"{n}_dot", real=True) for n in NAMES]
    coordinates = [sp.Symbol(n, real=True) for n in NAMES]
    return ConstrainedSystem(
        coordinates,
        mass_matrix=plain(partial_velocity_mass_matrix(N, [body], q), q, NAMES),
        potential=plain(m * g * centre.pos_from(origin).dot(N.z), q, NAMES),
        constraints=rows.jacobian(velocities),
        inputs=sp.zeros(len(NAMES), 0),
        parameters=PARAMETERS,
        velocities=velocities,
        name="rolling disk",
    )


def closed_form_eigenvalues(spin: float) -> np.ndarray:
    """0 and ±√Λ of the upright disk, 1/s.

    Parameters
    ----------
    spin : float
        Spin rate Ω, rad/s.

    Returns
    -------
    numpy.ndarray
        The three eigenvalues (complex).
    """
    p = {str(k): v for k, v in PARAMETERS.items()}
    mass, radius = p["m"], p["R"]
    lam = (
        mass * p["g"] * radius - p["I_3"] * (p["I_3"] + mass * radius**2) * spin**2 / p["I_1"]
    ) / (p["I_1"] + mass * radius**2)
    root = np.sqrt(complex(lam))
    return np.array([0.0, root, -root])


def rolling_disk_agreement(spins: tuple[float, ...] = (0.0, 3.0, 12.0)) -> dict[str, Any]:
    """Largest eigenvalue error (1/s) of the reduced, linearized disk at each spin rate.

    Parameters
    ----------
    spins : tuple of float
        Spin rates Ω, rad/s.

    Returns
    -------
    dict
        ``{"errors": {Ω: error}, "max_error": float}``.
    """
    system = rolling_disk_system()
    v = {str(s): s for s in system.velocities}
    model = ImplicitReduction(
        system,
        holonomic=[],
        dependent=[],
        quasi_velocities=[v["theta_dot"], v["psi_dot"], v["phi_dot"]],
    )
    errors = {}
    for spin in spins:
        x0 = np.zeros(len(model.state))
        x0[-1] = spin
        lin = linearize(model, x0, keep=("theta", "theta_dot", "psi_dot"))
        errors[spin] = match_eigenvalues(lin.eigenvalues(), closed_form_eigenvalues(spin))
    return {"errors": errors, "max_error": max(errors.values())}
