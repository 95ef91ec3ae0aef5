"""The paper's experiment (Sec. V-A): the figure-eight reference of the lunar rover."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from pfaffian.errors import ValidationError
from pfaffian.sim.reference import FigureEightCommand


def figure_eight_steering(
    wheel_base_m: float,
    half_track_m: float,
    acceleration_mps2: float = 0.18,
    first_steer_time_s: float = 10.0,
    second_steer_time_s: float = 40.0,
    acceleration_time_s: float = 100.0,
    circling_speed_mps: float = 17.5,
    ramp_s: float = 2.0,
) -> tuple[float, float]:
    """Steering angles that make the paper's path a figure-eight, from its own statements.

    The first circle must close – the heading turns by exactly 2π – by the second command;
    after the acceleration phase the xy-frame origin circles at ``circling_speed_mps``. With
    θ̇ = (R_w/L) sin δ_p ψ̇_p and |v| = (R_w/L)(L cos δ_p + c sin δ_p) ψ̇_p (eq. 86):

        ∫₀^{t₂} (a t / L) sin δ_p(t) dt = 2π,   a T (cos δ₂ + (c/L) sin δ₂) = v_circle.

    The second root is taken with δ₂ < 0 (the second circle turns the other way); the paper
    says it has the larger steering angle, which the result satisfies for its numbers.

    Parameters
    ----------
    wheel_base_m : float
        L, m.
    half_track_m : float
        c, m.
    acceleration_mps2 : float, optional
        Forward acceleration, m/s².
    first_steer_time_s : float, optional
        Start of the first maneuver, s.
    second_steer_time_s : float, optional
        Start of the second maneuver, s.
    acceleration_time_s : float, optional
        End of the acceleration, s.
    circling_speed_mps : float, optional
        Speed of the xy-frame origin while circling after the acceleration, m/s.
    ramp_s : float, optional
        Duration of each steering transition, s.

    Returns
    -------
    tuple of float
        (δ₁, δ₂) in rad.
    """
    L, c, a = wheel_base_m, half_track_m, acceleration_mps2
    top = a * acceleration_time_s
    if not 0 < circling_speed_mps < top * math.hypot(1, c / L):
        raise ValidationError(
            "reference.circling_speed_mps",
            f"is {circling_speed_mps}",
            f"0 < v < {top * math.hypot(1, c / L):.3f} m/s",
        )
    times = np.linspace(0.0, second_steer_time_s, 40001)

    def heading_at_second_command(delta1: float) -> float:
        command = FigureEightCommand(
            1.0, a, acceleration_time_s, first_steer_time_s, delta1, second_steer_time_s,
            delta1, ramp_s,
        )  # fmt: skip
        angle, _, _ = command.steering(times)
        rate = a * np.minimum(times, acceleration_time_s) / L * np.sin(angle)
        return float(np.trapezoid(rate, times)) - 2 * math.pi

    delta1 = brentq(heading_at_second_command, 1e-6, 1.5)
    ratio = circling_speed_mps / top
    # cos δ + k sin δ = ratio  ⇔  √(1+k²) cos(δ − φ) = ratio with φ = atan(k)
    k = c / L
    phi = math.atan(k)
    delta2 = phi - math.acos(ratio / math.hypot(1, k))
    return float(delta1), float(delta2)
