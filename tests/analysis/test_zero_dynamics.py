"""Tracking-error zero dynamics (eqs 33, 94–97) and their local stability."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.analysis import (
    internal_velocity_matrix,
    observable_internal_coordinates,
    straight_reference,
    tracking_error_zero_dynamics,
    zero_dynamics_stability,
)
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.models.differential_drive import differential_drive
from pfaffian.models.differential_drive import theta as heading
from pfaffian.models.rover import (
    PAPER_PARAMETERS,
    L,
    R_w,
    ackermann,
    c,
    delta_p,
    psi_1,
    psi_2,
    psi_p,
    psi_s,
    theta,
    x_b,
    y_b,
)

Z_O = {"theta": theta, "delta_p": delta_p}


def test_rover_N_o_equals_eq_96(rover):
    N_o = internal_velocity_matrix(rover, Z_O)
    assert N_o == sp.Matrix([[R_w * sp.sin(delta_p) / L, 0], [0, 1]])


def printed_N_u():
    """N^u as printed in eq. (96)."""
    d_s = ackermann(delta_p)
    N41 = sp.sin(delta_p) * (2 * c / L * sp.cos(d_s) + sp.sin(d_s)) + sp.cos(delta_p) * sp.cos(d_s)
    return sp.Matrix([[N41, 0], [2 * c / L * sp.sin(delta_p) + 2 * sp.cos(delta_p), 0], [1, 0]])


def test_rover_N_u_of_eq_96_lists_psi_s_first(rover):
    """With z₁ᵘ = [ψ₂ + ψ₁, ψ_s, ψ_p] (the order stated above eq. 94) the derived N^u has the
    first two rows of the printed one swapped: the printed matrix belongs to [ψ_s, ψ₁ + ψ₂,
    ψ_p]. Its row 2, 2c/L sin δ_p + 2 cos δ_p, is the correct rate of ψ₁ + ψ₂ per ψ̇_p."""
    stated_order = internal_velocity_matrix(rover, [psi_2 + psi_1, psi_s, psi_p])
    printed_order = internal_velocity_matrix(rover, [psi_s, psi_1 + psi_2, psi_p])
    printed = printed_N_u()
    values = PAPER_PARAMETERS.symbol_values()
    for angle in np.linspace(-1.2, 1.2, 7):
        point = {**values, delta_p: angle}

        def numeric(matrix, point=point):
            return np.array(matrix.xreplace(point).evalf(), dtype=float)

        np.testing.assert_allclose(numeric(printed_order), numeric(printed), atol=1e-12)
        np.testing.assert_allclose(numeric(stated_order)[[1, 0, 2]], numeric(printed), atol=1e-12)
    assert sp.simplify(stated_order[0, 0] - printed[1, 0]) == 0


def test_rover_default_internal_coordinates_are_the_papers(rover, rover_analysis):
    assert list(rover_analysis.internal) == ["theta", "delta_p"]
    chosen = observable_internal_coordinates(
        rover, rover_analysis.observability_drift, rover_analysis.relative_degree
    )
    assert sp.simplify(chosen["theta"] - R_w * (psi_2 - psi_1) / (2 * c)) == 0


def closed_form(v, L_=1.0, l_=1.0):
    """A_z of the rover about straight motion at speed v, in (θ, δ_p) (module docstring)."""
    return np.array([[0.0, v / L_], [-v / l_, -v * (L_ + l_) / (l_ * L_)]])


def test_rover_zero_dynamics_forward_stable_backward_unstable(rover_analysis):
    forward = rover_analysis.zero_dynamics["forward"]
    backward = rover_analysis.zero_dynamics["backward"]
    assert forward.stability == "stable"
    assert backward.stability == "unstable"
    np.testing.assert_allclose(forward.jacobian, closed_form(1.0), atol=1e-12)
    np.testing.assert_allclose(backward.jacobian, closed_form(-1.0), atol=1e-12)
    # L = l = 1 m: λ² + 2vλ + v² = 0, a double eigenvalue −v (defective, so ±1e-8 splitting)
    np.testing.assert_allclose(forward.eigenvalues.real, [-1.0, -1.0], atol=1e-7)
    np.testing.assert_allclose(backward.eigenvalues.real, [1.0, 1.0], atol=1e-7)
    np.testing.assert_allclose(forward.y_dot_ref, [1.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(forward.eta_ref, [1.0 / 0.3, 0.0], atol=1e-12)  # v / R_w
    assert forward.internal_rate < 1e-14 and forward.time_variation < 1e-9
    assert forward.closure_residual < 1e-12


def test_rover_zero_dynamics_scale_with_speed(rover):
    _, y_dot = straight_reference(rover, Z_O, np.zeros(7), 0.4)
    result = tracking_error_zero_dynamics(rover, Z_O, np.zeros(7), y_dot)
    np.testing.assert_allclose(result.jacobian, closed_form(0.4), atol=1e-12)
    assert np.trace(result.jacobian) == pytest.approx(-0.8)
    assert np.linalg.det(result.jacobian) == pytest.approx(0.16)


def test_eigenvalues_do_not_depend_on_the_internal_coordinates(rover):
    """(x_b, y_b) with the same straight reference: A_z is conjugate, same eigenvalues."""
    result = tracking_error_zero_dynamics(rover, [x_b, y_b], np.zeros(7), [1.0, 0.0])
    assert result.time_variation < 1e-9
    assert np.trace(result.jacobian) == pytest.approx(-2.0)
    assert np.linalg.det(result.jacobian) == pytest.approx(1.0)
    assert result.stability == "stable"


def test_unobservable_coordinates_are_not_a_closed_subsystem(rover):
    with pytest.raises(ValidationError, match="not a closed observable subsystem") as info:
        tracking_error_zero_dynamics(rover, [psi_1, delta_p], np.zeros(7), [1.0, 0.0])
    assert info.value.field == "internal"


def test_coordinates_dependent_on_the_output_are_rejected(rover):
    output_x = (
        x_b + L * sp.cos(theta) - c * sp.sin(theta) + PAPER_PARAMETERS.l * sp.cos(theta + delta_p)
    )
    with pytest.raises(ValidationError, match="not independent of the output"):
        tracking_error_zero_dynamics(rover, [output_x], np.zeros(7), [1.0, 0.0])


def test_differential_drive_zero_dynamics(drive_analysis):
    forward = drive_analysis.zero_dynamics["forward"]
    backward = drive_analysis.zero_dynamics["backward"]
    assert drive_analysis.internal is not None and list(drive_analysis.internal) == ["theta"]
    # θ̇ = −(v/l) sin θ about a straight line: eigenvalue −v/l with l = 0.3 m
    np.testing.assert_allclose(forward.eigenvalues, [-1 / 0.3], atol=1e-12)
    np.testing.assert_allclose(backward.eigenvalues, [1 / 0.3], atol=1e-12)
    assert (forward.stability, backward.stability) == ("stable", "unstable")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"speed": 0.0}, "speed"), ({"speed": float("nan")}, "speed"), ({"q_ref": [0, 0]}, "q_ref")],
)
def test_straight_reference_validation(drive, kwargs, field):
    arguments = {"q_ref": np.zeros(4), "speed": 1.0, **kwargs}
    with pytest.raises(ValidationError) as info:
        straight_reference(drive, [heading], **arguments)
    assert info.value.field == field


def test_straight_reference_needs_a_unique_direction(rover):
    with pytest.raises(ValidationError, match="0-dimensional") as info:
        straight_reference(rover, [psi_1, delta_p], np.zeros(7), 1.0)
    assert info.value.field == "q_ref"


@pytest.mark.parametrize(
    ("internal", "q_ref", "y_dot", "field"),
    [
        ([], np.zeros(4), [1.0, 0.0], "internal"),
        ([sp.Symbol("nope")], np.zeros(4), [1.0, 0.0], "internal.nope"),
        ([heading], np.zeros(3), [1.0, 0.0], "q_ref"),
        ([heading], np.zeros(4), [1.0], "y_dot_ref"),
    ],
)
def test_zero_dynamics_validation(drive, internal, q_ref, y_dot, field):
    with pytest.raises(ValidationError) as info:
        tracking_error_zero_dynamics(drive, internal, q_ref, y_dot)
    assert info.value.field == field


def test_singular_F_at_the_reference():
    drive = differential_drive({"l": 1e-13})
    with pytest.raises(SingularityError, match="reference"):
        tracking_error_zero_dynamics(drive, [heading], np.zeros(4), [1.0, 0.0])


def test_missing_output(drive_without_output):
    with pytest.raises(ValidationError, match="no output") as info:
        zero_dynamics_stability(drive_without_output, [heading])
    assert info.value.field == "output"
